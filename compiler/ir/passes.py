"""Passes over the solver IR. Each is a pure function `Program -> Program`.

They run in the order `pipeline.PASSES` lists. None of them edits its argument.
"""
from __future__ import annotations

import math
from typing import List

from .. import ir
from . import lattice

#: Softening of 1/r^2 in pair terms, as a fraction of h^2 (Monaghan 1992 uses 0.01 h^2).
ETA2_FRACTION = 0.01
#: Tait's exponent for water (Batchelor 1967; Monaghan 1994).
TAIT_GAMMA = 7


def prune_unused_terms(program: ir.Program) -> ir.Program:
    """Drop every term whose coefficient is zero: the scene gets no code for physics it lacks.

    Before: terms = (continuity, density_diffusion[0.1], pressure_gradient,
                     artificial_viscosity[0.01], laminar_viscosity[0.0], gravity[9.81])
    After:  terms = (continuity, density_diffusion[0.1], pressure_gradient,
                     artificial_viscosity[0.01], gravity[9.81])
    """
    kept = tuple(t for t in program.terms if t.coefficient is None or t.coefficient != 0.0)
    return program.replace(terms=kept)


def _power(x: float, n: int) -> float:
    """x**n by multiplication: overflow gives inf (which quantities.check reports), not the
    OverflowError of float.__pow__."""
    out = 1.0
    for _ in range(n):
        out *= x
    return out


def fold_constants(program: ir.Program) -> ir.Program:
    """Compute every number the solver needs once, here, so the C++ holds only `constexpr`s.

    Before: constants = ()
    After:  constants = (dim=2, h=0.02, dx=0.0154, support=0.04, mass=0.2367, rho0=1000, c0=44.29,
                         B=2.80e5, gravity=(0, -9.81), ...)
    Only the constants of the terms that remain are emitted (run after `prune_unused_terms`).
    Each derived constant lists the written numbers it comes from (its origin's inputs), so that
    `quantities.check`, which checks every constant, can say which command made it too large or
    too small. Nothing here raises on extreme numbers: inf and 0 are for that check to report.
    """
    p = program
    h, dx, d = p.smoothing_length, p.spacing, p.dim
    o = p.origin_of

    def derived(text: str, *fields: str) -> ir.Origin:
        return ir.Origin(text, 0, ir.merge_inputs(*(o(f) for f in fields)))

    constants: List[ir.Constant] = [
        ir.Constant("dim", d, "int", derived("number of axes given by the regions")),
        ir.Constant("h", h, "real", o("smoothing_length")),
        ir.Constant("dx", dx, "real", o("spacing")),
        ir.Constant("support", 2.0 * h, "real",
                    derived("kernel support radius 2h", "smoothing_length")),
        ir.Constant("mass", p.rho0 * _power(dx, d), "real",
                    derived(f"particle mass rho0*dx^{d}", "rho0", "spacing")),
        ir.Constant("rho0", p.rho0, "real", o("rho0")),
        ir.Constant("c0", p.sound_speed, "real", o("sound_speed")),
        ir.Constant("tait_B", p.rho0 * p.sound_speed * p.sound_speed / TAIT_GAMMA, "real",
                    derived("Tait stiffness B = rho0*c0^2/7", "rho0", "sound_speed")),
        ir.Constant("eta2", ETA2_FRACTION * h * h, "real",
                    derived("0.01 h^2, keeps 1/r^2 finite", "smoothing_length")),
        ir.Constant("cfl", p.cfl, "real", o("cfl")),
        ir.Constant("layers", p.layers, "int", o("layers")),
        ir.Constant("duplicate_tolerance", 0.5 * dx, "real",
                    derived("wall particles closer than dx/2 to another are merged", "spacing")),
        ir.Constant("fluid_top", p.fluid_top, "real", o("fluid_top")),
        ir.Constant("domain_lo", p.domain_lo, "vector", o("domain")),
        ir.Constant("domain_hi", p.domain_hi, "vector", o("domain")),
        ir.Constant("end_time", p.end_time, "real", o("end_time")),
        ir.Constant("output_every", p.output_every, "real", o("output_every")),
    ]
    if p.has_term("gravity"):
        constants.append(ir.Constant("gravity", p.gravity, "vector", o("gravity")))
    if p.has_term("artificial_viscosity"):
        constants.append(ir.Constant("alpha", p.alpha, "real", o("alpha")))
    if p.has_term("density_diffusion"):
        constants.append(ir.Constant("diffusion_coeff", 2.0 * p.delta * h * p.sound_speed, "real",
                                     derived(f"2*delta*h*c0 with delta = {p.delta:g}",
                                             "delta", "smoothing_length", "sound_speed")))
    if p.has_term("laminar_viscosity"):
        constants.append(ir.Constant("mu", p.viscosity, "real", o("viscosity")))
        constants.append(ir.Constant("dt_viscous", 0.125 * h * h * p.rho0 / p.viscosity, "real",
                                     derived("viscous time-step limit 0.125 h^2/nu (Morris et al. 1997)",
                                             "smoothing_length", "rho0", "viscosity")))
    return program.replace(constants=tuple(constants))


def _divide(a: float, b: float) -> float:
    try:
        return a / b
    except ZeroDivisionError:
        return math.inf


def count_particles(program: ir.Program) -> ir.Program:
    """What the solver will allocate and how long it will run, from the lattice rules.

    Before: sizes = None
    After:  sizes = (fluid 2112, walls (('walls', 441),), cells (54, 54), 51 snapshots,
                     at least 2877 steps)
    The step count is a lower bound: the first step's limit (cfl * min(sqrt(h/g), h/c0), and the
    viscous limit) only shrinks once the fluid moves.
    """
    p = program
    fluid = sum(lattice.count(s, p.spacing, p.layers) for s in p.sources if s.role == "fluid")
    walls = tuple((s.region, lattice.count(s, p.spacing, p.layers))
                  for s in p.sources if s.role == "wall")
    cells = lattice.cells(p.domain_lo, p.domain_hi, 2.0 * p.smoothing_length)
    snapshots = math.ceil(_divide(p.end_time, p.output_every) - 1e-9) + 1.0 \
        if math.isfinite(_divide(p.end_time, p.output_every)) else math.inf
    dt = p.cfl * _divide(p.smoothing_length, p.sound_speed)
    g = max(abs(x) for x in p.gravity)
    if g > 0:
        dt = min(dt, p.cfl * math.sqrt(_divide(p.smoothing_length, g)))
    if p.viscosity:
        dt = min(dt, _divide(0.125 * p.smoothing_length * p.smoothing_length * p.rho0,
                             p.viscosity))
    steps = _divide(p.end_time, dt)
    return program.replace(sizes=ir.Sizes(fluid, walls, cells, float(snapshots), steps))
