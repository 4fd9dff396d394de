"""Equations of state: the pressure of a density, and its inverse (for the hydrostatic start).

Either takes an optional background pressure p_b (`background_pressure`, Pa): a constant added to
every pressure, which the symmetric pressure gradient turns into a uniform repulsion that keeps
particles of an internal flow from clumping where the pressure would go negative (Morris, Fox &
Zhu 1997 write p = c^2 rho, the linear law with p_b = rho0 c0^2). At 0, its default, it leaves no
trace in the generated code.
"""
from __future__ import annotations

import math

from .registry import Derived, Hydrostatic, Model, Param, Piece, Runtime, ratio

#: Whole exponents up to this are computed by multiplication (include/mdsl/models/
#: EOS_Tait_Monaghan1994.hpp: repeated squaring, at most 2 log2(gamma) products); any other
#: exponent by std::pow.
MAX_INTEGER_GAMMA = 64


def integer_gamma(gamma: float) -> int:
    """The Tait exponent as the C++ template argument: itself when it is a whole number the
    solver computes by multiplication, else 0 (std::pow)."""
    return int(gamma) if gamma == math.floor(gamma) and 1 <= gamma <= MAX_INTEGER_GAMMA else 0


def _pow(x: float, y: float) -> float:
    """x**y that gives inf instead of raising OverflowError (extreme exponents are for
    ir/quantities.py to report)."""
    try:
        return x ** y
    except OverflowError:
        return math.inf


def _background(c) -> float:
    return c.get("background_pressure", 0.0)


def _tait_at_guard(c) -> float:
    """The Tait pressure at the density guard's limit rho = 2 rho0: (2^gamma - 1) B + p_b."""
    return (_pow(2.0, c["gamma"]) - 1.0) * c["tait_B"] + _background(c)


def _linear_at_guard(c) -> float:
    """The linear pressure at rho = 2 rho0: c0^2 rho0 + p_b."""
    return c["c0"] * c["c0"] * c["rho0"] + _background(c)


def p_rho2_at_guard(pressure: float, c) -> float:
    """p/rho^2 at rho = 2 rho0, in the order the rates compute it: p * (1/rho) * (1/rho)."""
    inv = ratio(1.0, 2.0 * c["rho0"])
    return pressure * inv * inv


_WRAP = (("background_pressure", "mdsl::BackgroundPressure<{type}>"),)
_BACKGROUND = Param("background_pressure", "Pa", 0.0, "nonnegative",
                    "background pressure p_b added to the pressure (0: none)", optional=True,
                    fixed="whether the equation of state has the term at all (0: none) is decided "
                          "when the solver is compiled")

MODELS = (
    Model(
        family="eos", name="tait",
        lanes=True,
        title="Tait: p = B((rho/rho0)^gamma - 1), B = rho0 c0^2/gamma",
        paper="J. J. Monaghan (1994), J. Comput. Phys. 110:399-406, after G. K. Batchelor (1967)",
        header="mdsl/models/EOS_Tait_Monaghan1994.hpp",
        pieces=(Piece("eos", "mdsl::TaitEOS<tait_power>", ("rho0", "c0", "gamma"), wrap=_WRAP),),
        params=(
            # gamma >= 1: below 1 the sound speed c0 (rho/rho0)^((gamma-1)/2) would fall as the
            # fluid is compressed (a liquid stiffens); gamma = 1 is the linear law.
            Param("gamma", "", 7.0, "at_least_one",
                  "Tait exponent (7 for water; a whole number up to 64 costs multiplications, "
                  "any other a pow)",
                  fixed="it chooses the equation of state's power code (a whole number is computed "
                        "by multiplications, any other by std::pow) when the solver is compiled"),
            _BACKGROUND,
        ),
        derives=(
            Derived("tait_B", "real", "Tait stiffness B = rho0*c0^2/gamma",
                    ("rho0", "sound_speed", "gamma"),
                    lambda e: ratio(e["rho0"] * e["c0"] * e["c0"], e["gamma"])),
            Derived("tait_power", "int",
                    "the exponent as a whole number, for powers by multiplication (0: std::pow)",
                    ("gamma",), lambda e: integer_gamma(e["gamma"])),
        ),
        runtime=(
            Runtime("the equation of state's B = rho0*c0*c0/gamma", ("rho0", "c0", "gamma"),
                    lambda c, d: ratio(c["rho0"] * c["c0"] * c["c0"], c["gamma"])),
        ),
        pressure_at_guard=_tait_at_guard,
        hydrostatic=Hydrostatic(
            ratio_at=lambda head, c0, p: _pow(1.0 + p["gamma"] * ratio(head, c0 * c0), 1.0 / p["gamma"]),
            sound_speed_for=lambda head, r, p: math.sqrt(ratio(p["gamma"] * head,
                                                               _pow(r, p["gamma"]) - 1.0)),
            text="Tait: p = B((rho/rho0)^gamma - 1) with B = rho0 c0^2/gamma, so the pressure "
                 "rho0 g H needs rho/rho0 = (1 + gamma g H/c0^2)^(1/gamma)"),
    ),
    Model(
        family="eos", name="linear",
        lanes=True,
        title="linear: p = c0^2 (rho - rho0), for internal low-Reynolds-number flows",
        paper="J. P. Morris, P. J. Fox & Y. Zhu (1997), J. Comput. Phys. 136:214-226",
        header="mdsl/models/EOS_Linear_Morris1997.hpp",
        pieces=(Piece("eos", "mdsl::LinearEOSMorris1997", ("rho0", "c0"), wrap=_WRAP),),
        params=(_BACKGROUND,),
        runtime=(
            Runtime("the equation of state's c0*c0", ("c0",), lambda c, d: c["c0"] * c["c0"]),
        ),
        pressure_at_guard=_linear_at_guard,
        hydrostatic=Hydrostatic(
            ratio_at=lambda head, c0, p: 1.0 + ratio(head, c0 * c0),
            sound_speed_for=lambda head, r, p: math.sqrt(ratio(head, r - 1.0)),
            text="linear: p = c0^2 (rho - rho0), so the pressure rho0 g H needs "
                 "rho/rho0 = 1 + g H/c0^2"),
    ),
)
