"""The model registry: every part of the method a scene can choose, as data.

A `Model` is one entry: the name a scene uses (`\\model{density}{molteni2009}`), its family, the
paper it comes from, its parameters (units, defaults, valid ranges, checked with diagnostics like
every other number of a scene), the constants it derives, and its C++ pieces: the header named
after the paper (`include/mdsl/models/Family_AuthorYear.hpp`), the type, and the role each piece
plays in the generated solver. The front end checks choices and parameters against it, the
lowering records the choices in the IR, the passes fold each model's constants, and codegen
declares the chosen models and calls them; the templates only lay out the loops.

Adding a model is one header, one entry in the family's module (`kernels.py`, `density.py`, ...)
and its tests; `docs/language.md`'s model tables are checked against this registry by a test.
(OpenFOAM's run-time selection tables do the same at run time; here it happens when the solver
is generated, so a solver holds the chosen models only.)
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Dict, Mapping, Optional, Tuple

#: The families, in the order the generated code and the documentation list them.
FAMILIES = ("kernel", "density", "eos", "momentum", "viscosity", "wall", "integrator",
            "timestep", "shifting")

#: Families of which a scene may choose several models at once (joined by '+').
COMBINABLE = frozenset({"viscosity"})

#: Roles of a model's C++ pieces in the generated solver (see backend/codegen.py):
#:   fluid_density   pair term of fluid rows in the density sweep (adds to drho)
#:   wall_density    pair term of wall rows in the density sweep (the wall model's choice)
#:   fluid_force     pair term of fluid rows in the force sweep (adds to the acceleration)
#:   gather_density  a sweep of its own over the fluid rows, before the density sweep, that fills
#:                   the model's fields (e.g. a renormalised density gradient)
#:   gather_force    the same before the force sweep (e.g. a strain rate)
#:   after_step      a sweep of its own over the fluid rows after each step its `due(step)` names:
#:                   it fills the model's fields like a gather piece, then `apply(Particles&,
#:                   fields)` writes them into the state (a re-initialisation of the density)
#:   shift           a sweep of its own over the fluid rows once per step, after the integrator's
#:                   step, that fills the model's fields; then `apply(particles, dt, max_speed)`
#:                   moves the fluid particles (particle shifting) and the grid is sorted again
#:   wall_force      pair term of fluid rows in the force sweep with a wall neighbour, in place of
#:                   every other term (a wall model whose particles take no part in the SPH sums)
#:   object          declared only (a kernel, an equation of state, an integrator, ...)
#: A gather or shift piece's type has `template <int Dim> struct Gather` (the state of one row),
#: `gather(const Pair<Dim>&, Gather<Dim>&)` and `finish(const Gather<Dim>&, std::uint32_t i,
#: real* const* fields)`; its pair terms read the fields through the `fields` call argument.
ROLES = ("fluid_density", "wall_density", "fluid_force", "gather_density", "gather_force", "after_step",
         "shift", "wall_force", "object")

#: What a pair term may read of the pair context beyond what every pair fills: "W", the kernel
#: value, "L", its Laplacian (each filled only in a solver where a chosen model reads it).
PAIR_EXTRAS = ("W", "L")

#: The more arguments a pair call may take (`Piece.call_args`): the models' fields, and the
#: equation of state (for a model that converts a pressure into a density).
CALL_ARGS = ("fields", "eos")


@dataclass(frozen=True)
class Param:
    """A number a scene may set with `\\parameter{name}{value}` when the model is chosen."""
    name: str
    unit: str              # "" for a pure number
    default: Optional[float]   # None: the scene must give it (a fixed time step)
    rule: str              # a range rule of frontend/check.py: positive, nonnegative, courant, ...
    doc: str
    # A term the value switches on (a background pressure): at 0 the parameter leaves no trace,
    # no constant is emitted and the pieces' wrappers of it (Piece.wrap) are left out.
    optional: bool = False
    # Why the value must stay a compile-time constant, for the diagnostic of a scene that marks it
    # \runtime; "" where it may be a run-time parameter (the solver's --set): then every constant
    # derived from it has a C++ form (Derived.cpp) and the pieces built from it are objects the
    # generated code may build at run time (backend/codegen.py checks both).
    fixed: str = ""


#: Read-only view of the numbers a derived constant may use: the scene's (h, dx, rho0, c0, mu,
#: dim, g) and the chosen models' parameters, by name.
Env = Mapping[str, float]


@dataclass(frozen=True)
class Derived:
    """A constant a model adds to the generated code, computed from the scene's numbers."""
    name: str              # the C++ constexpr's name
    kind: str              # "real" | "int"
    text: str              # how it is derived, for the comment in the generated code
    inputs: Tuple[str, ...]   # the scene's values it comes from (their origins point at them)
    compute: Callable[[Env], float]
    # The same as a C++ expression of the constants by name, in the order `compute` takes the
    # operations (so that a double build gives the same bits): the generated code computes it
    # from a run-time parameter (\runtime) it comes from. "" for none: then no parameter it comes
    # from may be run-time.
    cpp: str = ""


@dataclass(frozen=True)
class Runtime:
    """A value a model's C++ type computes from its constants when the solver is compiled (in
    constexpr): `ir/quantities.py` checks it is finite and normal, as it checks the constants."""
    what: str
    uses: Tuple[str, ...]  # the constants it is computed from
    compute: Callable[[Mapping[str, object], int], float]   # (constants by name, dim)


@dataclass(frozen=True)
class Field:
    """A per-particle array a model fills in its gather sweep and reads in its pair terms:
    `components` arrays (1, or per axis, or per tensor entry), starting at the generated constant
    `field_<name>` (pass it to the constructor as the argument "field_<name>")."""
    name: str
    components: str        # "1" | "dim" | "dim*dim"


@dataclass(frozen=True)
class Hydrostatic:
    """An equation of state's inverse, for the hydrostatic start (ir/quantities.py checks that
    the deepest fluid starts within the density guard): the fluid starts at rho0 at its surface
    and at the density whose pressure is ratio_at's head above the rest pressure below it."""
    # rho/rho0 at a pressure rho0*head above the pressure of rho0 (head = g*depth, m^2/s^2), from
    # the speed of sound and the model's parameters (by name).
    ratio_at: Callable[[float, float, Mapping[str, float]], float]
    # The least speed of sound for which ratio_at(head) stays at or below `ratio`:
    # (head, ratio, parameters) -> c0.
    sound_speed_for: Callable[[float, float, Mapping[str, float]], float]
    text: str              # the inverse as a formula, for the diagnostic's note


@dataclass(frozen=True)
class Piece:
    """One C++ object of a model in the generated solver: `constexpr <cpp_type> <instance>{args};`
    where each argument names a constant, a field ("field_<name>") or a piece declared before it
    (the kernel: "kernel"); a name ending in '?' may be missing: then it is `mdsl::no_limit`. And
    the role it plays (ROLES)."""
    instance: str
    cpp_type: str          # may use {dim} and {integrate_density}
    args: Tuple[str, ...] = ()
    role: str = "object"
    call_args: Tuple[str, ...] = ()   # more arguments of its pair calls (CALL_ARGS)
    # Optional terms as wrappers, (constant, C++ template of `{type}`): where the program has the
    # constant (an optional parameter that is not 0), the object becomes the template around the
    # inner one, initialised from the inner object and the constant:
    #   ("background_pressure", "mdsl::BackgroundPressure<{type}>") gives
    #   constexpr mdsl::BackgroundPressure<mdsl::LinearEOSMorris1997> eos{{rho0, c0}, background_pressure};
    wrap: Tuple[Tuple[str, str], ...] = ()


@dataclass(frozen=True)
class Model:
    family: str
    name: str              # as the scene writes it
    title: str             # one line: what it does
    paper: str             # the reference
    header: str            # the C++ header (include path), named Family_AuthorYear.hpp
    pieces: Tuple[Piece, ...]
    params: Tuple[Param, ...] = ()
    derives: Tuple[Derived, ...] = ()
    runtime: Tuple[Runtime, ...] = ()
    aliases: Tuple[str, ...] = ()
    # The parameter whose value 0 switches the model off, and what it then becomes (a model of the
    # same family; None: nothing, the model is dropped).
    coefficient: Optional[str] = None
    off: Optional[str] = None
    requires_viscosity: bool = False   # needs the fluid's \viscosity{mu}
    # Models of the same (combinable) family it cannot be chosen with: it holds their term
    # already (laminar_sps holds the laminar viscosity).
    conflicts: Tuple[str, ...] = ()
    fields: Tuple[Field, ...] = ()
    pair_reads: Tuple[str, ...] = ()   # PAIR_EXTRAS its pair terms read
    # The model it is when the scene has no gravity (a term that only corrects for gravity).
    without_gravity: Optional[str] = None
    extra_headers: Tuple[str, ...] = ()
    # The values of the pair context (include/mdsl/pair.hpp) its pair terms read beyond those
    # every pair has: "W" (the kernel value), "L" (the kernel Laplacian). Codegen computes them
    # only when a chosen model reads them.
    pair_reads: Tuple[str, ...] = ()
    # Kernels: the support radius in units of h, and the largest |F| = |W'(r)/r| for a given h and
    # dimension (what a pair's acceleration scales with: the check multiplies it by r = h). For a
    # kernel whose F grows without bound as r -> 0 (the Spiky gradient, whose W' stays finite),
    # max |W'| / h, so that the product is the largest |grad W|.
    support: float = 0.0
    peak_gradient: Optional[Callable[[float, int], float]] = None
    # Equations of state: the pressure at the density guard's upper limit 2 rho0, from the
    # constants (by name), and the hydrostatic start (Hydrostatic).
    pressure_at_guard: Optional[Callable[[Mapping[str, object]], float]] = None
    hydrostatic: Optional["Hydrostatic"] = None
    # Wall models: the instances the wall rows of the density sweep call (pieces of other models).
    wall_terms: Tuple[str, ...] = ()
    # Wall models that set the wall particles' state from the fluid before every evaluation of the
    # forces: the arguments of `walls.update(...)` (names of the generated code: grid, particles,
    # kernel, eos, mass, support2, and constants such as wall_acceleration); () for none.
    wall_update: Tuple[str, ...] = ()
    # Wall models whose particles show the viscous terms another velocity than their own (no-slip
    # mirrored, or none for free slip): the force sweep calls `walls.viscous_velocity(p, fields,
    # pair_approach)` for fluid-wall pairs.
    viscous_velocity: bool = False
    # Wall models whose particles sample the fluid at their mirror image through the wall surface
    # (the solver works out the images at the start: include/mdsl/wall_mirror.hpp).
    wall_images: bool = False
    # Dynamic boundary particles start balanced against the water (`walls.balance`).
    balances: bool = False
    # False for wall particles that take no part in the SPH sums (density, pressure, viscosity,
    # the models' gathers): their only term is the model's `wall_force` piece.
    walls_in_sums: bool = True
    # The wall layers when the scene gives no \parameter{layers} (None: cover the kernel support).
    default_layers: Optional[int] = None
    # Density models: False when the density is computed from positions, not integrated: the
    # density sweep then writes rho itself, and the integrators leave it alone.
    integrates_density: bool = True
    # Density models that do not integrate the density: the terms the wall rows of the density
    # sweep take instead of the wall model's `wall_terms` (so dynamic boundary particles get
    # their density the way the fluid does).
    wall_terms_instead: Tuple[str, ...] = ()
    # Whether its pair terms (a kernel: W, F and L) are written in the lane arithmetic of
    # include/mdsl/lane_math.hpp, each term with F, W, L or mu as a factor (the SIMD sweep masks a
    # pair by zeroing them), with no fields and no gathers; a model without pair terms (an
    # integrator, a time-step rule) has nothing to write and says True. mdslc puts a scene's pairs
    # in SIMD lanes only where every chosen model says True (backend/codegen.py, _pair_loop).
    lanes: bool = False
    # False for a model whose lane form should not run in float: the density summation's sum is
    # rho itself, and float's 1e-7 of it is a pressure noise of 1e-7 rho0 c0^2 (a float sum of
    # drho/dt is a rate, integrated in double). Such a scene gets double lanes for --pairs float.
    lanes_float: bool = True
    # Integrators: whether the scheme keeps the amplitude of undamped acoustic modes (measured by
    # tests/python/test_integrators.py on a still tank without viscosity or diffusion).
    neutral: bool = False
    # Time-step rules: True when the step is the scene's, not the CFL condition's; the solver then
    # compares every step with the CFL limit it measures, and mdslc with the scene's estimate.
    fixed_step: bool = False

    @property
    def key(self) -> Tuple[str, str]:
        return (self.family, self.name)

    def param(self, name: str) -> Param:
        for p in self.params:
            if p.name == name:
                return p
        raise KeyError(name)


def ratio(a: float, b: float) -> float:
    """a/b that gives inf or nan for b = 0 instead of raising: extreme scenes are for
    ir/quantities.py to report, not for the registry to crash on."""
    try:
        return a / b
    except ZeroDivisionError:
        return math.inf if a != 0 else math.nan


class Registry:
    """All models, by family and name (aliases included). Built once from the family modules;
    never changed afterwards."""

    def __init__(self, models: Tuple[Model, ...], defaults: Dict[str, str]):
        self.models = models
        self._by_key: Dict[Tuple[str, str], Model] = {}
        for m in models:
            assert m.family in FAMILIES, m
            assert all(p.role in ROLES for p in m.pieces), m
            assert all(a in CALL_ARGS for p in m.pieces for a in p.call_args), m
            assert set(m.pair_reads) <= set(PAIR_EXTRAS), m
            for name in (m.name,) + m.aliases:
                assert (m.family, name) not in self._by_key, f"two models named {name}"
                self._by_key[(m.family, name)] = m
        for m in models:
            assert m.conflicts == () or m.family in COMBINABLE, m
            assert all((m.family, c) in self._by_key for c in m.conflicts), m
        assert set(defaults) <= set(FAMILIES)
        self.defaults = dict(defaults)

    def family(self, family: str) -> Tuple[Model, ...]:
        return tuple(m for m in self.models if m.family == family)

    def names(self, family: str) -> Tuple[str, ...]:
        """The names a scene may write for `family` (aliases included)."""
        return tuple(n for (f, n) in self._by_key if f == family)

    def get(self, family: str, name: str) -> Optional[Model]:
        return self._by_key.get((family, name))

    def models_with_param(self, name: str) -> Tuple[Model, ...]:
        return tuple(m for m in self.models if any(p.name == name for p in m.params))

    def all_params(self) -> Tuple[str, ...]:
        seen = []
        for m in self.models:
            for p in m.params:
                if p.name not in seen:
                    seen.append(p.name)
        return tuple(seen)
