"""The IR and its passes: the scene's physics and numbers reach the program, nothing more."""
from __future__ import annotations

import json
import math

import pytest

from mdsl import ir, passes, pipeline

from conftest import EXAMPLES, SCENES, mdslc

SEED = (EXAMPLES / "seed_dam_break.mdsl").read_text()


def program_of(text: str, file: str = "scene.mdsl") -> ir.Program:
    return pipeline.compile_program(text, file).program


def test_seed_program_values():
    p = program_of(SEED)
    assert p.dim == 2 and p.name == "dam_break"
    assert p.smoothing_length == 0.02
    assert p.spacing == pytest.approx(0.02 / 1.3)
    assert p.rho0 == 1000 and p.viscosity == 0.001
    assert p.sound_speed == pytest.approx(10 * math.sqrt(2 * 9.81 * 1.0))
    assert p.gravity == (0.0, -9.81)
    # The seed's floor is a line under the column: its layers go down, away from the water.
    walls = [s for s in p.sources if s.role == "wall"]
    assert len(walls) == 1 and walls[0].generator == "wall_segment"
    assert dict(walls[0].args)["away"] == pytest.approx((0.0, -1.0))
    assert p.constant("mass").value == pytest.approx(1000 * (0.02 / 1.3) ** 2)
    assert p.constant("tait_B").value == pytest.approx(1000 * p.sound_speed ** 2 / 7)


def test_inviscid_scene_has_no_viscous_term():
    p = program_of(SEED.replace("\\viscosity{0.001}     # Pa.s\n", ""))
    assert not p.has_term("laminar_viscosity")
    assert "mu" not in {c.name for c in p.constants}
    assert p.has_term("artificial_viscosity") and p.has_term("gravity")


def test_zero_coefficients_prune_their_terms():
    text = SEED + "\\parameter{alpha}{0}\n\\parameter{delta}{0}\n"
    p = program_of(text)
    assert not p.has_term("artificial_viscosity") and not p.has_term("density_diffusion")
    assert {t.name for t in p.terms} == {"continuity", "pressure_gradient", "laminar_viscosity",
                                          "gravity"}


def test_prune_is_pure():
    compiled = pipeline.compile_program(SEED, "s.mdsl")
    lowered = compiled.program.replace(constants=())
    before = lowered.terms
    passes.prune_unused_terms(lowered)
    assert lowered.terms == before


def test_3d_scene_lowers_to_3d_program():
    p = program_of((SCENES / "column_3d.mdsl").read_text())
    assert p.dim == 3 and p.gravity == (0.0, 0.0, -9.81)
    flat = [s for s in p.sources if s.generator == "wall_flat_box"]
    assert len(flat) == 5
    aways = {s.region: dict(s.args)["away"] for s in flat}
    assert aways["floor"] == (0.0, 0.0, -1.0)   # below the water
    assert aways["east"] == (1.0, 0.0, 0.0)     # beyond the water in +x


def test_emit_ir_is_json_with_the_scene_values(tmp_path):
    result = mdslc(EXAMPLES / "seed_dam_break.mdsl", "--emit", "ir", check=True)
    data = json.loads(result.stdout)
    assert data["name"] == "dam_break" and data["dim"] == 2
    names = [c["name"] for c in data["constants"]]
    assert "h" in names and "mass" in names
    assert [t["name"] for t in data["terms"]] == ["continuity", "density_diffusion",
                                                  "pressure_gradient", "artificial_viscosity",
                                                  "laminar_viscosity", "gravity"]
