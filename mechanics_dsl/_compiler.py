"""`PhysicsCompiler`: the seed page's entry point, on mdsl's compiler and an in-process solver.

    compiler = PhysicsCompiler()
    result = compiler.compile_dsl(source)   # parse, check, lower, fold: mdsl.pipeline
    if result['success']:
        solution = compiler.simulate_sph(t_span=(0, 2.0), dt=0.0001)
        compiler.export_particles('dam_break.csv')

`compile_dsl` never raises for a bad scene: like the page, it answers with a dict whose
'success' is False, with the diagnostics as data ('diagnostics') and as the text mdslc prints
('message'). Everything after it raises `MechanicsDSLError` (carrying the same diagnostics) when
there is nothing good to work on.
"""
from __future__ import annotations

import math
import os
import warnings
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple

from mdsl import pipeline
from mdsl.diagnostics import Diagnostic, Note, UserError, render_all

#: A documented way to keep the page's snippets as written but short (tests, quick looks): when
#: set, `simulate_sph` ends at min(t_span[1], this many seconds) and says so in a warning.
T_END_CAP_ENV = "MECHANICS_DSL_MAX_T_END"


class MechanicsDSLError(Exception):
    """A scene that does not compile, or a run that cannot be done. `diagnostics` holds the
    compiler's diagnostics as dicts (as `compile_dsl` returns them), `message` the text mdslc
    prints; `exit_status` is the solver's, for a run that failed."""

    def __init__(self, message: str, diagnostics: Sequence[Dict[str, Any]] = (), exit_status: Optional[int] = None):
        super().__init__(message)
        self.message = message
        self.diagnostics = list(diagnostics)
        self.exit_status = exit_status


def _span(span) -> Dict[str, Any]:
    if span is None:
        return {"file": None, "line": None, "col": None, "end_col": None}
    return {"file": span.file, "line": span.line or None, "col": span.col if span.line else None,
            "end_col": span.end_col if span.line else None}


def diagnostic_dict(d: Diagnostic) -> Dict[str, Any]:
    """One compiler diagnostic as plain data: severity, message, where (file, line, col,
    end_col; None for the whole file), notes (each with its own place where it has one), helps."""
    notes: List[Dict[str, Any]] = []
    for n in d.notes:
        if isinstance(n, Note):
            notes.append({"message": n.message, **_span(n.span)})
        else:
            notes.append({"message": str(n), "file": None, "line": None, "col": None, "end_col": None})
    return {"severity": d.severity, "message": d.message, **_span(d.span), "notes": notes,
            "helps": list(d.helps)}


class PhysicsCompiler:
    """Compiles a MechanicsDSL scene with mdsl and runs its SPH solver in this process.

    `cache_dir`: where the solver modules are built (default `$MECHANICS_DSL_CACHE` or
    `~/.cache/mechanics_dsl`); `threads`: OpenMP threads of the runs (default as the
    standalone solver: OMP_NUM_THREADS, Slurm's SLURM_CPUS_PER_TASK, the cores)."""

    def __init__(self, *, cache_dir: Optional[str] = None, threads: Optional[int] = None):
        self.cache_dir = cache_dir
        self.threads = threads
        self._source: Optional[str] = None
        self._file = "<dsl>"
        self._cpp: Optional[str] = None
        self._compiled = None
        self._module = None
        self._solution = None
        self._diagnostics: List[Dict[str, Any]] = []

    # --- compile ------------------------------------------------------------------------------
    def compile_dsl(self, source: str, *, name: str = "<dsl>") -> Dict[str, Any]:
        """Compiles a scene given as text (`name` is the file name its diagnostics show).

        Returns {'success': True, 'system', 'dim', 'n_fluid', 'n_boundary', 'warnings', 'cpp'}
        or {'success': False, 'diagnostics': [...], 'message': the text mdslc would print}."""
        if not isinstance(source, str):
            raise TypeError(f"compile_dsl expects the scene as a str, got {type(source).__name__}")
        self._source, self._file = source, name
        self._cpp = self._compiled = self._module = self._solution = None
        try:
            cpp, compiled = pipeline.compile_to_cpp(source, name)
        except UserError as e:
            self._diagnostics = [diagnostic_dict(d) for d in e.diagnostics]
            sources = {name: source, **e.sources}
            return {"success": False, "diagnostics": self._diagnostics,
                    "message": render_all(e.diagnostics, sources)}
        self._cpp, self._compiled = cpp, compiled
        self._diagnostics = [diagnostic_dict(d) for d in compiled.warnings]
        program = compiled.program
        sizes = program.sizes
        return {
            "success": True,
            "system": program.name,
            "dim": program.dim,
            "n_fluid": int(sizes.fluid_particles) if sizes else None,
            "n_boundary": int(sum(n for _, n in sizes.wall_particles)) if sizes else None,
            "warnings": self._diagnostics,
            "message": render_all(compiled.warnings, {name: source}) if compiled.warnings else "",
            "cpp": cpp,
        }

    @property
    def cpp_source(self) -> str:
        """The generated C++ solver of the last successful compile_dsl."""
        self._need_compiled("cpp_source")
        return self._cpp

    def _need_compiled(self, what: str) -> None:
        if self._cpp is not None:
            return
        if self._source is None:
            raise MechanicsDSLError(f"{what}: no scene yet; call compile_dsl(source) first")
        raise MechanicsDSLError(f"{what}: the scene did not compile:\n" +
                                "\n".join(d["message"] for d in self._diagnostics),
                                self._diagnostics)

    def _solver_module(self):
        """The scene's solver as a pybind11 module, built on first use and cached on disk."""
        self._need_compiled("simulate_sph")
        if self._module is None:
            from . import _inprocess
            try:
                self._module = _inprocess.build_module(self._cpp, self._compiled.program.name,
                                                       cache_dir=self.cache_dir)
            except _inprocess.BuildError as e:
                raise MechanicsDSLError(f"the solver module could not be built: {e}") from e
        return self._module

    # --- particles ----------------------------------------------------------------------------
    @property
    def fluid_particles(self):
        """The fluid particles the solver starts from, as an (n, dim) array (built by the solver
        itself, so exactly its lattice)."""
        from . import _inprocess
        return _inprocess.initial_particles(self._solver_module())[0]

    @property
    def boundary_particles(self):
        """The wall particles the solver starts from, as an (m, dim) array."""
        from . import _inprocess
        return _inprocess.initial_particles(self._solver_module())[1]

    # --- run ----------------------------------------------------------------------------------
    def simulate_sph(self, t_span: Tuple[float, float] = (0.0, 2.0), dt: Optional[float] = None, *,
                     every: Optional[float] = None, progress: bool = True, **run_options):
        """Runs the compiled scene from t_span[0] = 0 to t_span[1] in this process and returns the
        Solution (`.times`, `.frames`, `.final`, `.stats`; docs/python.md). `dt` is an upper
        bound on the time step (see `mechanics_dsl._inprocess.simulate`); `every` the output
        interval (default: the scene's \\output). Raises MechanicsDSLError for a scene that did
        not compile, ValueError for a bad t_span, and MechanicsDSLError with the solver's
        message and exit status for a run that failed (e.g. became unstable)."""
        self._need_compiled("simulate_sph")
        from ._inprocess import check_t_span
        t0, t1 = check_t_span(t_span)
        cap = os.environ.get(T_END_CAP_ENV)
        if cap:
            try:
                limit = float(cap)
            except ValueError:
                raise ValueError(f"{T_END_CAP_ENV}={cap!r} is not a number of seconds") from None
            if t1 > limit:
                warnings.warn(f"simulate_sph: t_span ends at {t1:g} s; {T_END_CAP_ENV}={cap} ends the run at "
                              f"{limit:g} s", stacklevel=2)
                t1 = limit
        module = self._solver_module()
        from . import _inprocess
        if self.threads is not None and "threads" not in run_options:
            run_options["threads"] = self.threads
        try:
            self._solution = _inprocess.simulate(module, (t0, t1), dt, every=every, progress=progress,
                                                 **run_options)
        except _inprocess.SolverError as e:
            raise MechanicsDSLError(e.message, self._diagnostics, e.exit_status) from e
        return self._solution

    @property
    def solution(self):
        """The Solution of the last simulate_sph."""
        if self._solution is None:
            raise MechanicsDSLError("no run yet; call simulate_sph(t_span=...) first")
        return self._solution

    # --- export -------------------------------------------------------------------------------
    def export_particles(self, path: str, *, fields: Sequence[str] = ()) -> str:
        """Writes the fluid particles of every output time of the last run as the page's CSV:
        header `t,id,x,y,rho` (3D: `t,id,x,y,z,rho`), then `fields` (any of vx, vy, vz, p,
        speed, kind), one block per time sorted by id; the same text the standalone solver's
        --csv writes. Returns the path."""
        solution = self.solution
        return write_seed_csv(solution, path, fields)


def _shortest(v: float) -> str:
    """The text C++'s std::to_chars(double) writes: the shortest digits that read back as the
    same double, in fixed or scientific notation, whichever is shorter (fixed when equal)."""
    v = float(v)
    if v == 0:
        return "-0" if math.copysign(1, v) < 0 else "0"
    sign = "-" if v < 0 else ""
    digits, exponent = _digits(abs(v))   # v = 0.d1d2... x 10^exponent
    n = len(digits)
    if exponent >= n:
        fixed = digits + "0" * (exponent - n)
    elif exponent > 0:
        fixed = digits[:exponent] + "." + digits[exponent:]
    else:
        fixed = "0." + "0" * (-exponent) + digits
    e = exponent - 1
    sci = digits[0] + ("." + digits[1:] if n > 1 else "") + ("e-" if e < 0 else "e+") + f"{abs(e):02d}"
    return sign + (fixed if len(fixed) <= len(sci) else sci)


def _digits(v: float) -> Tuple[str, int]:
    """The shortest round-trip digits of v > 0 (Python's repr finds them) and the exponent with
    v = 0.digits x 10^exponent."""
    mantissa, _, exp = ("%r" % v).partition("e")
    whole, _, frac = mantissa.partition(".")
    raw = (whole + frac).lstrip("0")
    lead = len(whole.lstrip("0")) if whole.strip("0") else -(len(frac) - len(frac.lstrip("0")))
    exponent = lead + (int(exp) if exp else 0)
    return raw.rstrip("0") or "0", exponent


def _g9(v: float) -> str:
    return "%.9g" % v


def write_seed_csv(solution, path: str, fields: Sequence[str] = ()) -> str:
    """The CSV of include/mdsl/io/csv.hpp from a Solution (see PhysicsCompiler.export_particles)."""
    import numpy as np

    dim = solution.dim
    allowed = ["vx", "vy", "p", "speed", "kind"] if dim == 2 else ["vx", "vy", "vz", "p", "speed", "kind"]
    for f in fields:
        if f not in allowed:
            raise ValueError(f"unknown CSV field {f!r}; available in {dim}D: {', '.join(allowed)}")
    axes = ["x", "y", "z"][:dim]
    header = ["t", "id", *axes, "rho", *fields]
    lines = [",".join(header)]
    for t, frame in zip(solution.times, solution.frames):
        fluid = np.asarray(frame["kind"]) == 0
        order = np.argsort(np.asarray(frame["id"])[fluid], kind="stable")
        cols = {k: np.asarray(frame[k])[fluid][order] for k in ("id", *axes, "rho")}
        for k in fields:
            if k == "speed":
                cols[k] = np.sqrt(sum(np.asarray(frame["v" + a], dtype=float)[fluid][order] ** 2 for a in axes))
            else:
                cols[k] = np.asarray(frame[k])[fluid][order]
        time_text = _shortest(t)
        for i in range(len(cols["id"])):
            row = [time_text, str(int(cols["id"][i]))]
            row += [_g9(float(cols[a][i])) for a in axes]
            row.append(_g9(float(cols["rho"][i])))
            for k in fields:
                row.append(str(int(cols[k][i])) if k == "kind" else _g9(float(cols[k][i])))
            lines.append(",".join(row))
    Path(path).write_text("\n".join(lines) + "\n")
    return str(path)
