"""Equations of state: the pressure of a density."""
from __future__ import annotations

from .registry import Derived, Model, Piece, Runtime, ratio

TAIT_GAMMA = 7


def _tait_at_guard(c) -> float:
    """The Tait pressure at the density guard's limit rho = 2 rho0: (2^7 - 1) B."""
    return 127.0 * c["tait_B"]


def p_rho2_at_guard(pressure: float, c) -> float:
    """p/rho^2 at rho = 2 rho0, in the order the rates compute it: p * (1/rho) * (1/rho)."""
    inv = ratio(1.0, 2.0 * c["rho0"])
    return pressure * inv * inv


MODELS = (
    Model(
        family="eos", name="tait",
        title="Tait: p = B((rho/rho0)^7 - 1), B = rho0 c0^2/7",
        paper="J. J. Monaghan (1994), J. Comput. Phys. 110:399-406, after G. K. Batchelor (1967)",
        header="mdsl/models/EOS_Tait_Monaghan1994.hpp",
        pieces=(Piece("eos", "mdsl::TaitEOS", ("rho0", "c0")),),
        derives=(Derived("tait_B", "real", "Tait stiffness B = rho0*c0^2/7", ("rho0", "sound_speed"),
                         lambda e: e["rho0"] * e["c0"] * e["c0"] / TAIT_GAMMA),),
        runtime=(
            Runtime("the equation of state's B = rho0*c0*c0/7", ("rho0", "c0"),
                    lambda c, d: c["rho0"] * c["c0"] * c["c0"] / 7.0),
        ),
        pressure_at_guard=_tait_at_guard,
    ),
)
