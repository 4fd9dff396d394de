"""Passes over the solver IR. Each is a pure function `Program -> Program`.

They run in the order `pipeline.PASSES` lists. None of them edits its argument.
"""
from __future__ import annotations

import math
from typing import Dict, List

from .. import ir
from ..models import REGISTRY
from . import lattice, quantities

#: Softening of 1/r^2 in pair terms, as a fraction of h^2 (Monaghan 1992 uses 0.01 h^2).
ETA2_FRACTION = 0.01


def prune_unused_models(program: ir.Program) -> ir.Program:
    """Drop every model whose coefficient is zero, or replace it by what it then is: the scene
    gets no code for physics it lacks.

    Before: models = (kernel wendland_c2, density molteni2009[delta 0], eos tait,
                      viscosity artificial[alpha 0.01], viscosity laminar, ...)
    After:  models = (kernel wendland_c2, density continuity, eos tait,
                      viscosity artificial[alpha 0.01], viscosity laminar, ...)
    """
    kept: List[ir.ModelUse] = []
    runtime = set(program.runtime_names)
    for m in program.models:
        model = REGISTRY.get(m.family, m.name)
        if model.without_gravity is not None and not program.has_gravity:
            # A term that only corrects for gravity (fourtakas2019) is its plain form without it.
            m = _become(m, REGISTRY.get(m.family, model.without_gravity), f"{m.name} without gravity")
            model = REGISTRY.get(m.family, m.name)
        # A run-time coefficient (\runtime) is 0 only by default: the solver keeps the term.
        if (model.coefficient is None or m.param(model.coefficient) != 0.0
                or model.coefficient in runtime):
            kept.append(m)
        elif model.off is not None:
            kept.append(_become(m, REGISTRY.get(m.family, model.off),
                                f"{m.name} with {model.coefficient} = 0"))
    return program.replace(models=tuple(kept))


def _become(m: ir.ModelUse, other, why: str) -> ir.ModelUse:
    """`m` replaced by the model `other` of its family, keeping the parameters `other` has."""
    return ir.ModelUse(m.family, other.name, tuple((p.name, m.param(p.name)) for p in other.params),
                       ir.Origin(f"{why} is {other.name}", m.origin.line, m.origin.inputs,
                                 m.origin.span))


def _power(x: float, n: int) -> float:
    """x**n by multiplication: overflow gives inf (which quantities.check reports), not the
    OverflowError of float.__pow__."""
    out = 1.0
    for _ in range(n):
        out *= x
    return out


def support_radius(program: ir.Program) -> float:
    """The kernel's support radius: its multiple of h (models/kernels.py) times h."""
    return REGISTRY.get("kernel", program.model("kernel").name).support * program.smoothing_length


def fold_constants(program: ir.Program) -> ir.Program:
    """Compute every number the solver needs once, here, so the C++ holds only `constexpr`s.

    Before: constants = ()
    After:  constants = (dim=2, h=0.02, dx=0.0154, support=0.04, mass=0.2367, rho0=1000, c0=44.29,
                         ..., then each model's parameters and derived constants: delta=0.1,
                         diffusion_coeff=0.177, alpha=0.01, tait_B=2.80e5, cfl=0.2, ...)
    Only the constants of the models that remain are emitted (run after `prune_unused_models`).
    Each derived constant lists the written numbers it comes from (its origin's inputs), so that
    `quantities.check`, which checks every constant, can say which command made it too large or
    too small. Nothing here raises on extreme numbers: inf and 0 are for that check to report.
    """
    p = program
    h, dx, d = p.smoothing_length, p.spacing, p.dim
    o = p.origin_of

    def derived(text: str, *fields: str) -> ir.Origin:
        return ir.Origin(text, 0, ir.merge_inputs(*(o(f) for f in fields)))

    kernel = REGISTRY.get("kernel", p.model("kernel").name)
    constants: List[ir.Constant] = [
        ir.Constant("dim", d, "int", derived("number of axes given by the regions")),
        ir.Constant("h", h, "real", o("smoothing_length")),
        ir.Constant("dx", dx, "real", o("spacing")),
        ir.Constant("support", support_radius(p), "real",
                    derived(f"kernel support radius {kernel.support:g}h ({kernel.name})",
                            "smoothing_length")),
        ir.Constant("mass", p.rho0 * _power(dx, d), "real",
                    derived(f"particle mass rho0*dx^{d}", "rho0", "spacing")),
        ir.Constant("rho0", p.rho0, "real", o("rho0")),
        ir.Constant("c0", p.sound_speed, "real", o("sound_speed")),
        ir.Constant("eta2", ETA2_FRACTION * h * h, "real",
                    derived("0.01 h^2, keeps 1/r^2 finite", "smoothing_length")),
        ir.Constant("layers", p.layers, "int", o("layers")),
        ir.Constant("duplicate_tolerance", 0.5 * dx, "real",
                    derived("wall particles closer than dx/2 to another are merged", "spacing")),
        ir.Constant("fluid_top", p.fluid_top, "real", o("fluid_top")),
        ir.Constant("domain_lo", p.domain_lo, "vector", o("domain")),
        ir.Constant("domain_hi", p.domain_hi, "vector", o("domain")),
        ir.Constant("end_time", p.end_time, "real", o("end_time")),
        ir.Constant("output_every", p.output_every, "real", o("output_every")),
    ]
    runtime = set(p.runtime_names)
    vertical = d - 1
    if p.has_gravity:
        if "g" in runtime:
            # g at run time (\runtime{g}): the vector is computed from it as lower.py does here.
            constants.append(ir.Constant("g", -p.gravity[vertical], "real", o("gravity"), runtime="g"))
            constants.append(ir.Constant(
                "gravity", p.gravity, "vector",
                derived(f"gravity, -g along {'yz'[d - 2]}, from the run-time g", "gravity"),
                runtime="{" + ", ".join("-g" if k == vertical else "real(0)" for k in range(d)) + "}"))
        else:
            constants.append(ir.Constant("gravity", p.gravity, "vector", o("gravity")))
    wall = REGISTRY.get("wall", p.model("wall").name)
    if "wall_acceleration" in wall.wall_update:
        # The body acceleration a wall model extrapolates the fluid's pressure with: gravity and
        # any body force.
        body = p.body_force or (0.0,) * d
        expr = ""
        if "g" in runtime:     # the same sum from the run-time gravity
            expr = "{" + ", ".join(f"gravity[{k}] + " + (f"body_force[{k}]" if p.has_body_force else "real(0)")
                                   + " + real(0)" for k in range(d)) + "}"
        constants.append(ir.Constant("wall_acceleration",
                                     tuple(g + b + 0.0 for g, b in zip(p.gravity, body)), "vector",
                                     derived("gravity + body force, for the wall pressure"
                                             + (", from the run-time g" if expr else ""), "gravity",
                                             "body_force"), runtime=expr))
    if p.has_body_force:
        constants.append(ir.Constant("body_force", p.body_force, "vector", o("body_force")))
    # The models' numbers: each parameter as written (or its default), then what each derives.
    env: Dict[str, float] = {"h": h, "dx": dx, "rho0": p.rho0, "c0": p.sound_speed, "dim": d,
                             "mu": p.viscosity if p.viscosity is not None else 0.0,
                             "g": max((abs(x) for x in p.gravity), default=0.0)}
    for m in p.models:
        env.update(m.params)
    names = {c.name for c in constants}
    for m in p.models:
        model = REGISTRY.get(m.family, m.name)
        for name, value in m.params:
            if model.param(name).optional and value == 0.0:
                continue    # a term switched off leaves no trace (Param.optional)
            if name not in names:
                # A whole-number parameter (a count of steps) is an int in the C++.
                kind = "int" if model.param(name).rule == "count" else "real"
                constants.append(ir.Constant(name, int(value) if kind == "int" else value, kind, o(name),
                                             runtime=name if name in runtime else ""))
                names.add(name)
        for dc in model.derives:
            if dc.name in names:
                continue
            value = dc.compute(env)
            expr = ""
            if any(("g" if i == "gravity" else i) in runtime for i in dc.inputs):
                if not dc.cpp:
                    raise ValueError(f"{dc.name} comes from a run-time parameter but has no C++ "
                                     "form (Derived.cpp); check.py should have refused it")
                expr = dc.cpp
            text = _with_values(dc.text, model, m)
            if expr:
                text = f"{dc.text}, from the run-time " + ", ".join(
                    i for i in dc.inputs if i in runtime)
            constants.append(ir.Constant(dc.name, int(value) if dc.kind == "int" else value, dc.kind,
                                         derived(text, *dc.inputs), runtime=expr))
            names.add(dc.name)
    return program.replace(constants=tuple(constants))


def _with_values(text: str, model, m: ir.ModelUse) -> str:
    """A derived constant's comment, with the values of the model's parameters it comes from."""
    named = [f"{name} = {value:g}" for name, value in m.params
             if any(dc.text == text and name in dc.inputs for dc in model.derives)]
    return f"{text} with {', '.join(named)}" if named else text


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
    viscous limit: quantities.cfl_estimate) only shrinks once the fluid moves; with a fixed time
    step it is exact.
    """
    p = program
    fluid = sum(lattice.count(s, p.spacing, p.layers) for s in p.sources if s.role == "fluid")
    walls = tuple((s.region, lattice.count(s, p.spacing, p.layers))
                  for s in p.sources if s.role == "wall")
    cells = lattice.cells(p.domain_lo, p.domain_hi, support_radius(p))
    snapshots = math.ceil(_divide(p.end_time, p.output_every) - 1e-9) + 1.0 \
        if math.isfinite(_divide(p.end_time, p.output_every)) else math.inf
    fixed = quantities.fixed_step(p)
    dt = fixed if fixed is not None else quantities.cfl_estimate(p).dt
    steps = _divide(p.end_time, dt)
    return program.replace(sizes=ir.Sizes(fluid, walls, cells, float(snapshots), steps))
