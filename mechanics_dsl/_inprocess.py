"""In-process runs of a generated solver: the solver's C++ built as a pybind11 extension module.

    module = build_module(cpp_text, "dam_break")           # cached: a second call does not rebuild
    solution = simulate(module, (0, 0.5), every=0.01)       # the run, in this process
    fluid, walls = initial_particles(module)

`cpp_text` is the generated solver (`mdsl.pipeline.compile_to_cpp(text, file)[0]`). It is built
with MDSL_INPROCESS (no `main`) together with include/mdsl/inprocess.hpp, whose module calls the
very function the standalone solver's main calls, `run_solver(argc, argv, hooks)`: the options
are the solver's command line (`run_options` become its flags), the time loop and the outputs are
the solver's, so a run here takes the same steps as the standalone solver given the same options.

The build uses the toolchain `mdslc --emit exe` finds (mdsl/backend/build.py: the compiler, HDF5,
Eigen, OpenMP, CXXFLAGS) plus pybind11's and Python's headers, and lands in a cache folder
(`cache_dir`, else $MECHANICS_DSL_CACHE, else ~/.cache/mechanics_dsl), named by the SHA-256 of
the code, the runtime headers, the command and the compiler's version. It is written under a
temporary name and renamed into place, so concurrent builds of the same code never leave a torn
file (both build; the last rename wins, with identical contents).

`dt` is an UPPER BOUND on the time step, not a fixed step: every step is min(dt, the step the
scene's time-step control gives; the CFL step by default). A fixed step above the CFL limit makes
an explicit scheme blow up; a bound does not, and a dt below the limit still gives steps of dt.
When dt exceeds the stable step in some steps, `simulate` warns (UserWarning) and says which step
those used. For a truly fixed step use the scene's `\\model{timestep}{fixed}` with
`\\parameter{dt}{...}`.
"""
from __future__ import annotations

import hashlib
import importlib.util
import json
import math
import os
import re
import shlex
import subprocess
import sysconfig
import tempfile
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from mdsl.backend import build as _build
from mdsl.backend import resources as _resources

#: The solver's exit statuses (include/mdsl/solver_support.hpp, signals.hpp).
EXIT_OK, EXIT_ERROR, EXIT_UNSTABLE, EXIT_START, EXIT_STOPPED = 0, 1, 3, 4, 5

CACHE_ENV = "MECHANICS_DSL_CACHE"


class BuildError(RuntimeError):
    """The solver module could not be built; the message holds the command and the compiler's
    output."""


class SolverError(RuntimeError):
    """A run that did not finish: `message` is the solver's (as the standalone solver prints it
    after 'error:'), `exit_status` its exit status (1 usage/output error, 3 unstable, 4 the
    start state fails the guard), `stats` its statistics dict where it wrote them."""

    def __init__(self, message: str, exit_status: int, stats: Optional[Dict[str, Any]] = None):
        super().__init__(f"{message} (exit status {exit_status})")
        self.message = message
        self.exit_status = exit_status
        self.stats = stats or {}


@dataclass
class Solution:
    """One run: `times` (output times, s), `frames` (one dict of NumPy arrays per output time:
    'id', 'kind' (0 fluid, 1 wall), 'x', 'y'[, 'z'], 'vx', 'vy'[, 'vz'], 'rho', 'p'; rows in id
    order), `final` (the same for the end state), `stats` (the solver's --stats dict), `dim`."""
    times: np.ndarray
    frames: List[Dict[str, np.ndarray]]
    final: Dict[str, np.ndarray]
    stats: Dict[str, Any]
    dim: int
    dt_max: Optional[float] = None  # the dt bound of the run, if one was given

    def __len__(self) -> int:
        return len(self.frames)


@dataclass(frozen=True)
class BuildInfo:
    """How `build_module` got its module: `built` False when the cache had it."""
    path: Path
    key: str
    built: bool
    seconds: float
    command: Tuple[str, ...] = field(default=())


#: The modules loaded in this process, by file (a file can be loaded only once).
_LOADED: Dict[str, Any] = {}
#: What the last build_module call did (for tests and the closing note).
last_build: Optional[BuildInfo] = None


def cache_folder(cache_dir: Optional[os.PathLike] = None) -> Path:
    if cache_dir is not None:
        return Path(cache_dir)
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    return Path.home() / ".cache" / "mechanics_dsl"


def _compiler_version(cxx: str) -> str:
    try:
        out = subprocess.run(_build.split_words(cxx, "CXX") + ["--version"], capture_output=True, text=True)
        return out.stdout.strip()
    except OSError as e:
        raise BuildError(f"cannot run the compiler '{cxx}': {e.strerror}") from None


def _cpu_identity(command: Sequence[str]) -> str:
    """With -march=native the binary is this processor's: a cache folder shared between machines
    (a home directory on a cluster) must not hand it to another, where it would die of an illegal
    instruction, taking the interpreter with it."""
    if not any(c == "-march=native" or c == "-mtune=native" for c in command):
        return ""
    try:
        with open("/proc/cpuinfo") as f:
            lines = [ln for ln in f if ln.startswith(("model name", "flags", "vendor_id"))]
        return "".join(sorted(set(lines)))
    except OSError:
        import platform
        return platform.processor() or platform.machine()


def _headers_digest() -> str:
    """The runtime headers the solver includes: a change in them is a change of the code."""
    h = hashlib.sha256()
    root = _resources.include_dir()
    for p in sorted((root / "mdsl").rglob("*.hpp")):
        h.update(str(p.relative_to(root)).encode())
        h.update(b"\0")
        h.update(p.read_bytes())
    return h.hexdigest()


def _module_command(name: str, source: Path, target: Path) -> List[str]:
    import pybind11  # the extra `python` / `test` of pyproject.toml

    try:
        toolchain = _build.find_toolchain(openmp=True)
    except _build.BuildError as e:
        raise BuildError(str(e)) from None
    return (_build.split_words(toolchain.cxx, "CXX") + list(toolchain.compile_flags)
            + ["-DMDSL_INPROCESS", "-fPIC", "-shared", "-fvisibility=hidden",
               f"-isystem{pybind11.get_include()}", f"-isystem{sysconfig.get_paths()['include']}",
               str(source), "-o", str(target)] + list(toolchain.link_flags))


def _identifier(name: str) -> str:
    ident = re.sub(r"\W", "_", name, flags=re.ASCII) or "scene"
    return ident if not ident[0].isdigit() else "_" + ident


def build_module(cpp_text: str, name: str, *, cache_dir: Optional[os.PathLike] = None):
    """The generated solver `cpp_text` as an imported extension module, built once per code,
    headers, flags and compiler (cached in `cache_folder(cache_dir)`). Raises BuildError."""
    global last_build
    started = time.perf_counter()
    folder = cache_folder(cache_dir)
    folder.mkdir(parents=True, exist_ok=True)
    ident = _identifier(name)
    suffix = sysconfig.get_config_var("EXT_SUFFIX") or ".so"
    # The key: everything that makes the binary. The command is taken with placeholder paths (the
    # real ones contain the key), the compiler's version and Python's ABI (the suffix) with it.
    probe = _module_command(ident, Path("SOURCE"), Path("TARGET"))
    h = hashlib.sha256()
    for part in (cpp_text, _headers_digest(), "\0".join(probe), _compiler_version(probe[0]), _cpu_identity(probe),
                 suffix, ident):
        h.update(part.encode())
        h.update(b"\0\1")
    key = h.hexdigest()
    module_name = f"mdsl_{ident}_{key[:16]}"
    target = folder / f"{module_name}{suffix}"
    command: List[str] = []
    built = False
    if not target.is_file():
        source = folder / f"{module_name}.cpp"
        solver_file = folder / f"{module_name}_solver.cpp"
        _write_atomic(solver_file, cpp_text)
        _write_atomic(source, (
            f"// The solver {name!r} as a Python module (mechanics_dsl/_inprocess.py); key {key}\n"
            "#ifndef MDSL_INPROCESS\n#define MDSL_INPROCESS\n#endif\n"
            f'#include "{solver_file.name}"\n'
            "#include <mdsl/inprocess.hpp>\n\n"
            f"PYBIND11_MODULE({module_name}, m) {{\n"
            f"    mdsl::inprocess::define_module(m, run_solver, scene::dim, {json.dumps(name)});\n"
            "}\n"))
        fd, tmp_name = tempfile.mkstemp(prefix=f".{module_name}.", suffix=suffix + ".tmp", dir=folder)
        os.close(fd)
        tmp = Path(tmp_name)
        command = _module_command(ident, source, tmp)
        try:
            result = subprocess.run(command, capture_output=True, text=True, errors="replace")
        except OSError as e:
            tmp.unlink(missing_ok=True)
            raise BuildError(f"cannot run the compiler '{command[0]}': {e.strerror}") from None
        if result.returncode != 0:
            tmp.unlink(missing_ok=True)
            raise BuildError("building the solver module failed:\n  " + " ".join(shlex.quote(c) for c in command)
                             + "\n" + result.stderr.strip()[-6000:])
        os.replace(tmp, target)
        (folder / f"{module_name}.log").write_text(
            " ".join(shlex.quote(c) for c in command) + f"\n# built in {time.perf_counter() - started:.1f} s\n")
        built = True
    module = _load(module_name, target)
    last_build = BuildInfo(target, key, built, time.perf_counter() - started, tuple(command))
    return module


def _write_atomic(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def _load(module_name: str, path: Path):
    key = str(path)
    if key in _LOADED:
        return _LOADED[key]
    _prefer_passive_wait()
    spec = importlib.util.spec_from_file_location(module_name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    _LOADED[key] = module
    return module


def _prefer_passive_wait() -> None:
    """The standalone solver runs with OMP_WAIT_POLICY=passive unless the user set a policy
    (include/mdsl/threads.hpp, WaitPolicy: spinning threads lose badly on a shared node). It gets
    it by executing itself again, which a Python process must not do; libgomp reads the variable
    when it is loaded, so it is set here, before the first module loads libgomp, and only if
    neither the user nor an already loaded libgomp decided it."""
    if os.environ.get("OMP_WAIT_POLICY") or os.environ.get("GOMP_SPINCOUNT") or \
            os.environ.get("MDSL_WAIT_POLICY_DEFAULT"):
        return
    try:
        with open("/proc/self/maps") as f:
            if "libgomp" in f.read():
                return  # too late: its policy is fixed
    except OSError:
        return
    os.environ["OMP_WAIT_POLICY"] = "passive"
    os.environ["MDSL_WAIT_POLICY_DEFAULT"] = "1"


# --- runs -----------------------------------------------------------------------------------------

def _number(value, what: str, *, positive: bool = True) -> float:
    if isinstance(value, bool):
        raise ValueError(f"{what} must be a number, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a number, got {value!r}") from None
    if not math.isfinite(v) or (positive and not v > 0):
        raise ValueError(f"{what} must be a finite number{' > 0' if positive else ''}, got {value!r}")
    return v


def check_t_span(t_span) -> Tuple[float, float]:
    """(t0, t_end) as floats, or a ValueError saying what is wrong with it."""
    if isinstance(t_span, (str, bytes)) or not hasattr(t_span, "__len__") or len(t_span) != 2:
        raise ValueError(f"t_span must be a pair (t0, t_end) of numbers, got {t_span!r}")
    t0 = _number(t_span[0], "t_span[0] (t0)", positive=False)
    t1 = _number(t_span[1], "t_span[1] (t_end)", positive=False)
    if t0 != 0:
        raise ValueError(f"t_span must start at t0 = 0 (the scene's state is known at t = 0 only; to continue "
                         f"a run use restart='checkpoint.h5'), got t0 = {t0!r}")
    if not t1 > 0:
        raise ValueError(f"t_span's end must be after its start t0 = 0, got t_end = {t1!r}")
    return t0, t1


def _flags(run_options: Dict[str, Any]) -> List[str]:
    """Keyword options as the solver's flags: out='dir' -> --out dir, max_steps=10 ->
    --max-steps 10, quiet=True -> --quiet (False: left out), set={'alpha': 0.02} -> --set
    alpha=0.02 (see the solver's --help)."""
    args: List[str] = []
    for key, value in run_options.items():
        flag = "--" + key.replace("_", "-")
        if key == "set":
            for n, v in dict(value).items():
                args += ["--set", f"{n}={float(v)!r}"]
        elif value is True:
            args.append(flag)
        elif value is False or value is None:
            continue
        elif isinstance(value, (list, tuple)):
            args += [flag, ",".join(map(str, value))]
        elif isinstance(value, float):
            args += [flag, repr(value)]
        else:
            args += [flag, os.fspath(value) if isinstance(value, os.PathLike) else str(value)]
    return args


def _run(module, args: List[str], progress_cb=None, dt_max: float = math.inf, initial_only: bool = False):
    return module.run([module.scene] + args, progress_cb, dt_max, initial_only)


def simulate(module, t_span, dt: Optional[float] = None, *, every: Optional[float] = None,
             threads: Optional[int] = None, progress: bool = True, **run_options) -> Solution:
    """Runs the solver `module` (from build_module) from 0 to t_span[1] in this process.

    `dt`: an upper bound on the time step (see the module's docstring); a warning says so when
    it exceeds the stable step. `every`: the output interval (default the scene's \\output);
    `threads`: OpenMP threads (default as the standalone solver); `progress`: a progress bar
    (mechanics_dsl/progress.py). `run_options`: any other option of the solver, by its name
    (out='dir' for HDF5 snapshots, csv='file.csv', max_steps=..., set={...}, quiet=False for the
    solver's banner and summary on stderr). Raises ValueError for bad arguments, SolverError for
    a run that fails (unstable, a bad option), KeyboardInterrupt on Ctrl-C."""
    _, t_end = check_t_span(t_span)
    dt_max = math.inf if dt is None else _number(dt, "dt")
    args = ["--t-end", repr(t_end)]
    if every is not None:
        args += ["--every", repr(_number(every, "every"))]
    if threads is not None:
        if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
            raise ValueError(f"threads must be a whole number >= 1, got {threads!r}")
        args += ["--threads", str(threads)]
    for reserved in ("t_end", "every", "threads", "help"):
        if reserved in run_options:
            raise ValueError(f"{reserved!r} is not a run option here" +
                             ("" if reserved == "help" else f"; give it as simulate's own argument"))
    run_options = dict(run_options)
    run_options.setdefault("out", "")       # no snapshot files unless asked for
    run_options.setdefault("quiet", True)   # the progress bar instead of the solver's lines
    user_stats = run_options.pop("stats", None)
    with tempfile.TemporaryDirectory(prefix="mdsl_run_") as tmp:
        stats_path = Path(user_stats) if user_stats else Path(tmp) / "stats.json"
        args += _flags(run_options) + ["--stats", str(stats_path)]
        bar = None
        if progress:
            from .progress import ProgressBar
            bar = ProgressBar(t_end, label=module.scene)
        try:
            result = _run(module, args, bar.update if bar else None, dt_max)
            stats = json.loads(stats_path.read_text()) if stats_path.is_file() else {}
            if bar and stats.get("status") == "ok":
                bar.done(stats["t_end"], stats["steps"], stats["n_fluid"] + stats["n_boundary"])
        finally:
            if bar:
                bar.close()
    status = int(result["status"])
    if status != EXIT_OK:
        message = stats.get("message") or result["error"] or f"the run ended with exit status {status}"
        raise SolverError(f"{module.scene}: {message}", status, stats)
    frames = list(result["frames"])
    final = result["final"] if result["final"] is not None else (frames[-1] if frames else {})
    below = int(result["steps_control_below_max"])
    if dt is not None and below > 0:
        warnings.warn(
            f"dt = {dt_max:g} s exceeds the stable time step of the scene's time-step control in {below} of "
            f"{stats.get('steps', '?')} steps (down to {result['dt_control_min']:.4g} s); dt is an upper bound, "
            f"so those steps used the stable step (the run's steps: {stats.get('dt_min', 0):.4g} .. "
            f"{stats.get('dt_max', 0):.4g} s)", UserWarning, stacklevel=2)
    _warn_from_stats(stats, module.scene)
    return Solution(np.asarray(result["times"], dtype=np.float64), frames, final, stats, int(module.dim),
                    None if dt is None else dt_max)


def initial_particles(module, **run_options) -> Tuple[np.ndarray, np.ndarray]:
    """(fluid (n, dim), walls (m, dim)): the positions the solver makes at the start, in id
    order, exactly as its make_particles makes them (`run_options`: set={...} for a scene whose
    lattice depends on a run-time parameter)."""
    run_options = dict(run_options)
    run_options.setdefault("out", "")
    run_options.setdefault("quiet", True)
    result = _run(module, _flags(run_options), initial_only=True)
    if int(result["status"]) != EXIT_OK:
        raise SolverError(f"{module.scene}: {result['error']}", int(result["status"]))
    start = result["start"]
    axes = ("x", "y", "z")[: int(module.dim)]
    xyz = np.column_stack([start[a] for a in axes])
    fluid = start["kind"] == 0
    return xyz[fluid], xyz[~fluid]


def _warn_from_stats(stats: Dict[str, Any], scene: str) -> None:
    """The warnings the standalone solver prints even with --quiet (its stderr, which a notebook
    does not show), as Python warnings: fluid through a wall, a fixed step past the CFL limit."""
    n = int(stats.get("wall_penetrations", 0) or 0)
    if n > 0:
        first = stats.get("first_wall_penetration", {})
        warnings.warn(f"{scene}: {n} fluid particle{'s' if n != 1 else ''} passed through a wall, all its layers "
                      f"(the first, particle {first.get('id')}, through '{first.get('wall')}' at t = "
                      f"{first.get('t', 0):g} s); a larger \\soundspeed, a smaller \\parameter{{cfl}} or more wall "
                      "layers keep the fluid out", UserWarning, stacklevel=3)
    cfl = stats.get("fixed_dt_vs_cfl") or {}
    if int(cfl.get("steps_exceeded", 0) or 0) > 0:
        warnings.warn(f"{scene}: the scene's fixed time step exceeded the CFL limit in {cfl['steps_exceeded']} of "
                      f"{stats.get('steps')} steps, by up to {cfl.get('worst_ratio', 0):.3g} times (first at t = "
                      f"{cfl.get('first_t', 0):g} s)", UserWarning, stacklevel=3)
