"""Integrators where methods fail: a still tank with every damping switched off.

With no artificial viscosity and no density diffusion nothing damps the acoustic modes of the
tank, so an integrator that is not neutral lets them grow until the run blows up (mdsl's first
scheme did, from t = 2.3 s at CFL 0.2, measured for issue 7). Every integrator the registry calls
neutral must keep the tank at rest for 5 s; every other one must be seen to fail it, so that the
test shows it can tell them apart.
"""
from __future__ import annotations

import math

import pytest

from mdsl.models import REGISTRY

from conftest import SCENES

G, H = 9.81, 1.0
STILL_TANK = (SCENES / "still_tank.mdsl").read_text()
INTEGRATORS = REGISTRY.family("integrator")


def undamped(integrator: str) -> str:
    return STILL_TANK + (f"\\model{{integrator}}{{{integrator}}}\n"
                         "\\parameter{alpha}{0}\n\\parameter{delta}{0}\n")


@pytest.mark.parametrize("model", INTEGRATORS, ids=lambda m: m.name)
def test_an_undamped_still_tank_stays_at_rest_with_a_neutral_integrator(model, build_scene, tmp_path):
    solver = build_scene(undamped(model.name), f"still_{model.name}")
    result, stats = solver.run_with_stats(tmp_path, "--out", "", expect=None)
    scale = math.sqrt(G * H)
    calm = stats["status"] == "ok" and stats["max_speed"] < 0.1 * scale
    if model.neutral:
        # Measured (dx = H/20, CFL 0.2, 5 s): 0.066 sqrt(gH) with position_verlet, 0.058 with
        # leapfrog; the start-up transient of the walls, not growth.
        assert calm, (f"{model.name} is registered as neutral, but the undamped tank reached "
                      f"{stats['max_speed'] / scale:.3g} sqrt(gH) ({stats['status']})")
    else:
        assert not calm, f"{model.name} kept the undamped tank at rest: register it as neutral"
