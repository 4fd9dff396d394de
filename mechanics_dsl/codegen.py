"""`CppGenerator`: an mdsl SPH solver (C++ source) for particles given as arrays.

mdsl's solvers make their particles from scene regions (`make_particles`,
templates/stages/particles.j2). For particles that come from Python instead, `generate_sph`
goes through the same compiler:

1. it writes a scene for the numbers: a fluid region that is the bounding box of the fluid
   particles widened by dx/2 (the cell-centred lattice's region, so the free surface of the
   hydrostatic start is where a scene with that box would have it), `\\smoothing`, `\\density`,
   `\\spacing`, `\\soundspeed`, gravity, the other parameters, and a `\\domain` around every
   particle;
2. it compiles the scene with the checker and the passes of mdslc (the same diagnostics, the
   same folded constants, the same limits);
3. it replaces the program's particle sources by two sources of explicit points
   (`mdsl.ir.ParticleSource` with generator `points`, which no scene can produce), the fluid and
   the walls, which the code generator writes as tables of doubles and a loop in
   `make_particles`; everything else of the solver is what mdslc writes for the scene.

The walls are dynamic boundary particles (the default wall model, Crespo et al. 2007), which
need nothing but their positions. Given particles carry no wall surface, so the solver's
wall-crossing count (`wall_penetrations` of --stats) has no wall to test, and the wall models
that mirror particles through a surface (mdbc, dummy) are not offered.

Each particle's mass is rho0 dx^dim, as in a scene: give `dx` (or `spacing`) where the particles
are not on a lattice whose spacing is their nearest-neighbour distance (the default, measured).
"""
from __future__ import annotations

import difflib
import math
import warnings
from pathlib import Path
from typing import Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

__all__ = ["CppGenerator", "PARAMETERS"]

#: The keys of `parameters`, with what each means.
PARAMETERS: Dict[str, str] = {
    "h": "smoothing length [m] (required): \\smoothing{h}",
    "rho0": "rest density [kg/m^3] (default 1000): \\density",
    "c_s": "speed of sound [m/s] (required without gravity): \\soundspeed",
    "dx": "particle spacing [m] (default: the fluid particles' median nearest-neighbour "
          "distance); particle mass rho0 dx^dim",
    "spacing": "the same as dx",
    "g": "gravity [m/s^2] along -y (2D) or -z (3D) (default 9.81, the seed's dam break; 0 for none)",
    "alpha": "artificial viscosity coefficient (default the model's, 0.01)",
    "viscosity": "dynamic viscosity mu [Pa s] (default: none)",
    "t_end": "end time [s] (default 1): \\endtime; the solver's --t-end changes it",
    "output": "output interval [s] (default t_end/50): \\output; the solver's --every changes it",
    "kernel": "a kernel of the registry (default wendland_c2): \\kernel",
    "domain": "((lo...), (hi...)) the box particles are kept in (default: around every particle, "
              "padded by the kernel support + dx, and by the fluid's height on top)",
    "name": "the solver's name (default sph_solver)",
}

_POSITIVE = ("h", "rho0", "c_s", "dx", "t_end", "output")
_NONNEGATIVE = ("g", "alpha", "viscosity")
#: Fluid particles sampled to measure the spacing (nearest neighbour against all).
_SPACING_SAMPLE = 400


def _did_you_mean(key: str) -> str:
    close = difflib.get_close_matches(key, list(PARAMETERS), n=1)
    return f"; did you mean '{close[0]}'?" if close else ""


def _points(array, what: str, dim: Optional[int] = None) -> np.ndarray:
    a = np.asarray(array, dtype=float)
    if a.ndim != 2 or a.shape[1] not in (2, 3):
        raise ValueError(f"{what} must be an (n, 2) or (n, 3) array of positions, got shape {a.shape}")
    if dim is not None and a.shape[1] != dim:
        raise ValueError(f"{what} are {a.shape[1]}D but the fluid particles are {dim}D")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{what} hold a value that is not finite")
    return a


def measured_spacing(points: np.ndarray) -> float:
    """The median nearest-neighbour distance of (a sample of) `points`."""
    n = len(points)
    if n < 2:
        raise ValueError("one fluid particle has no spacing to measure: give parameters['dx']")
    idx = np.unique(np.linspace(0, n - 1, min(n, _SPACING_SAMPLE)).astype(int))
    nearest = np.empty(len(idx))
    for k, i in enumerate(idx):
        d = np.sum((points - points[i]) ** 2, axis=1)
        d[i] = np.inf
        nearest[k] = math.sqrt(float(np.min(d)))
    dx = float(np.median(nearest))
    if not dx > 0:
        raise ValueError("the fluid particles coincide: give parameters['dx']")
    return dx


def _fmt(x: float) -> str:
    return repr(float(x))


class CppGenerator:
    """C++ source of an mdsl solver for given particles.

    `enable_openmp`: the source is the same either way (every OpenMP pragma of the runtime goes
    through include/mdsl/config.hpp, which turns them into nothing without OpenMP); the flag
    decides whether `build` and the build command in the source's header comment use
    -fopenmp. Without it the solver runs on one thread.

    `enable_simd`: the pair loop. True (the default) gives the SIMD lanes in float where every
    chosen model has a lane form (`mdslc --pairs float`, include/mdsl/lanes.hpp); False the scalar
    loop (`--pairs scalar`). The source's `// Pair loop:` line says which the solver got."""

    def __init__(self, enable_openmp: bool = True, enable_simd: bool = True):
        self.enable_openmp = bool(enable_openmp)
        self.enable_simd = bool(enable_simd)

    # -- the scene and the program ---------------------------------------------------------------
    def _parameters(self, parameters: Optional[Mapping[str, object]]) -> Dict[str, object]:
        params = dict(parameters or {})
        for key in params:
            if key not in PARAMETERS:
                raise ValueError(f"unknown parameter {key!r}{_did_you_mean(str(key))} "
                                 f"(parameters: {', '.join(PARAMETERS)})")
        if "dx" in params and "spacing" in params:
            raise ValueError("give 'dx' or 'spacing', not both")
        if "spacing" in params:
            params["dx"] = params.pop("spacing")
        if "h" not in params:
            raise ValueError("parameters must give the smoothing length 'h'")
        for key in _POSITIVE + _NONNEGATIVE:
            if key in params:
                v = params[key]
                if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
                    raise ValueError(f"parameter {key!r} must be a number, got {v!r}")
                v = float(v)
                if not math.isfinite(v) or (v <= 0 if key in _POSITIVE else v < 0):
                    raise ValueError(f"parameter {key!r} must be "
                                     f"{'> 0' if key in _POSITIVE else '>= 0'}, got {params[key]!r}")
                params[key] = v
        params.setdefault("rho0", 1000.0)
        params.setdefault("g", 9.81)
        if params["g"] == 0 and "c_s" not in params:
            raise ValueError("without gravity there is no default speed of sound: give 'c_s'")
        return params

    def scene(self, particles, boundaries=None, parameters=None) -> str:
        """The scene `generate_sph` compiles (its regions stand for the given particles)."""
        return self._scene(*self._inputs(particles, boundaries, parameters))[0]

    def _inputs(self, particles, boundaries, parameters):
        fluid = _points(particles, "particles")
        if len(fluid) == 0:
            raise ValueError("no fluid particles given")
        walls = (np.zeros((0, fluid.shape[1])) if boundaries is None or len(boundaries) == 0
                 else _points(boundaries, "boundaries", fluid.shape[1]))
        params = self._parameters(parameters)
        if "dx" not in params:
            params["dx"] = measured_spacing(fluid)
        return fluid, walls, params

    def _scene(self, fluid: np.ndarray, walls: np.ndarray, params: Dict[str, object]):
        from mdsl.models import REGISTRY
        dim = fluid.shape[1]
        dx, h = params["dx"], params["h"]
        lo = fluid.min(axis=0) - 0.5 * dx
        hi = fluid.max(axis=0) + 0.5 * dx
        axes = "xyz"[:dim]
        kernel = str(params.get("kernel", "wendland_c2"))
        model = REGISTRY.get("kernel", kernel)
        if model is None:
            close = difflib.get_close_matches(kernel, REGISTRY.names("kernel"), n=1)
            raise ValueError(f"unknown kernel {kernel!r}" + (f"; did you mean '{close[0]}'?" if close else "")
                             + f" (kernels: {', '.join(REGISTRY.names('kernel'))})")
        if "domain" in params:
            try:
                d_lo, d_hi = (tuple(float(x) for x in v) for v in params["domain"])
            except (TypeError, ValueError):
                raise ValueError("parameter 'domain' must be ((lo...), (hi...))") from None
            if len(d_lo) != dim or len(d_hi) != dim:
                raise ValueError(f"parameter 'domain' needs {dim} numbers per corner")
        else:
            every = np.concatenate([fluid, walls]) if len(walls) else fluid
            pad = model.support * h + dx
            d_lo = tuple(every.min(axis=0) - pad)
            top = every.max(axis=0) + pad
            top[dim - 1] += hi[dim - 1] - lo[dim - 1]    # room for splashes, as the default domain
            d_hi = tuple(top)
        name = str(params.get("name", "sph_solver"))
        lines = [f"\\system{{{name}}}", "\\region{fluid}{" + ("box" if dim == 3 else "rectangle") + "}"]
        lines += [f"\\constraint{{{a}}}{{{_fmt(l)}, {_fmt(u)}}}" for a, l, u in zip(axes, lo, hi)]
        lines += ["\\region{domain}{" + ("box" if dim == 3 else "rectangle") + "}"]
        lines += [f"\\constraint{{{a}}}{{{_fmt(l)}, {_fmt(u)}}}" for a, l, u in zip(axes, d_lo, d_hi)]
        lines += ["\\domain{domain}", "\\fluid{water}{fluid}", f"\\density{{{_fmt(params['rho0'])}}}",
                  f"\\smoothing{{{_fmt(h)}}}", f"\\spacing{{{_fmt(dx)}}}",
                  f"\\parameter{{g}}{{{_fmt(params['g'])}}}"]
        if "c_s" in params:
            lines.append(f"\\soundspeed{{{_fmt(params['c_s'])}}}")
        if "viscosity" in params:
            lines.append(f"\\viscosity{{{_fmt(params['viscosity'])}}}")
        if "alpha" in params:
            lines.append(f"\\parameter{{alpha}}{{{_fmt(params['alpha'])}}}")
        if "t_end" in params:
            lines.append(f"\\endtime{{{_fmt(params['t_end'])}}}")
        if "output" in params:
            lines.append(f"\\output{{{_fmt(params['output'])}}}")
        if kernel != "wendland_c2":
            lines.append(f"\\kernel{{{kernel}}}")
        return "\n".join(lines) + "\n", fluid, walls

    def program(self, particles, boundaries=None, parameters=None):
        """The folded `mdsl.ir.Program` of the solver `generate_sph` writes."""
        from mdsl import ir
        from mdsl.diagnostics import DiagnosticSink, UserError, render_all
        from mdsl.ir import passes, quantities
        from mdsl.limits import Limits
        from mdsl.pipeline import compile_program

        text, fluid, walls = self._scene(*self._inputs(particles, boundaries, parameters))
        file = "<CppGenerator scene>"
        limits = Limits()
        try:
            compiled = compile_program(text, file, limits=limits)
            for w in compiled.warnings:
                warnings.warn(f"mdsl: {w.message}", stacklevel=3)
            origin = ir.Origin(f"{len(fluid)} fluid particles given to CppGenerator.generate_sph")
            sources = [ir.ParticleSource("fluid", "fluid", "points",
                                         (("points", tuple(map(tuple, fluid.tolist()))),), origin)]
            if len(walls):
                sources.append(ir.ParticleSource(
                    "boundaries", "wall", "points", (("points", tuple(map(tuple, walls.tolist()))),),
                    ir.Origin(f"{len(walls)} wall particles given to CppGenerator.generate_sph")))
            program = compiled.program.replace(sources=tuple(sources), wall_checks=(),
                                               wall_surfaces=())
            program = passes.count_particles(program)
            sink = DiagnosticSink()
            quantities.check(program, limits, sink)
            sink.raise_if_errors()
        except UserError as e:
            raise ValueError("mdsl refuses these particles and parameters:\n"
                             + render_all(e.diagnostics, {file: text}) + "\nthe scene:\n" + text) from None
        return program

    # -- the source ------------------------------------------------------------------------------
    def generate_sph(self, particles, boundaries=None, parameters=None) -> str:
        """C++ source of the solver: `particles` (n, dim) the fluid, `boundaries` (m, dim) the
        wall particles (or None), `parameters` as PARAMETERS lists. Build it with `build`, or
        with the command in its header comment."""
        from mdsl.backend import codegen
        program = self.program(particles, boundaries, parameters)
        cpp = codegen.render(program, pairs_requested="float" if self.enable_simd else "scalar")
        header = ["// Generated by mechanics_dsl.codegen.CppGenerator(enable_openmp="
                  f"{self.enable_openmp}, enable_simd={self.enable_simd}) from "
                  f"{int(program.sizes.fluid_particles)} fluid and "
                  f"{int(sum(n for _, n in program.sizes.wall_particles))} wall particles.",
                  "// Build (as CppGenerator.build and mdslc do, on the machine that generated it):",
                  "//   " + self._build_command(),
                  "// OpenMP " + ("on: build with -fopenmp." if self.enable_openmp else
                                  "off: build without -fopenmp; the solver runs on one thread "
                                  "(include/mdsl/config.hpp makes every pragma empty)."),
                  "// enable_simd: " + ("the SIMD pair loop where the models have one (see 'Pair loop' "
                                        "below)." if self.enable_simd else "off: the scalar pair loop."), ""]
        return "\n".join(header) + cpp

    def _toolchain(self):
        from mdsl.backend import build
        return build.find_toolchain(openmp=self.enable_openmp)

    def _build_command(self) -> str:
        import shlex
        from mdsl.backend import build
        try:
            t = self._toolchain()
        except build.BuildError:
            return ("g++ -std=c++17 -O3 -march=native -DNDEBUG -I<mdsl>/include <HDF5 and Eigen "
                    "flags> sph_solver.cpp -o sph_solver" + (" -fopenmp" if self.enable_openmp else "")
                    + " -lhdf5")
        return " ".join(shlex.quote(c) for c in (*build.split_words(t.cxx, "CXX"), *t.compile_flags,
                                                  "sph_solver.cpp", "-o", "sph_solver", *t.link_flags))

    def build(self, cpp: Union[str, Path], exe: Union[str, Path]) -> Path:
        """Compile a source written by `generate_sph` (the file, or its text) into `exe`, with
        the flags mdslc uses (`mdsl.backend.build`); -fopenmp only with enable_openmp."""
        from mdsl.backend import build
        exe = Path(exe)
        path = Path(cpp) if isinstance(cpp, Path) or (isinstance(cpp, str) and "\n" not in cpp) \
            else None
        if path is None:
            path = exe.with_suffix(".cpp")
            path.write_text(cpp)
        build.build_executable(path, exe, self._toolchain())
        return exe
