"""`mdslc sweep`: a parameter study of one scene, as a Slurm job array or a local run.

    mdslc sweep study.toml                 build each distinct solver once, write the runs table
                                           and the Slurm script (STUDY/sweep.sbatch)
    mdslc sweep study.toml --run-local     the same, then run every run on this machine's cores
                                           and collect the results
    mdslc sweep study.toml --collect       write STUDY/results.csv and STUDY/results.png from the
                                           runs' --stats files (after a Slurm array, say)

The sweep file (TOML, described in docs/batch.md) names a scene, lists of values for some of its
\\parameter names, repetitions and how each run is run. The product of the lists gives the runs.
A parameter the scene marks run-time (`\\runtime{name}`) reaches the run as `--set name=value`;
every other one is a compile-time constant, so each distinct combination of compile-time values is
one solver, built once (a variant of the scene with those values written in) and reused by every
run that has them, and by a later `mdslc sweep` of the same study while nothing it is built from
changed.

The sweep folder:

    sweep.json            the plan: parameters, variants, every run's values and command
    runs.tsv              one line per run: index, run folder, checkpoint file, command line
                          (read by the Slurm script; paths relative to the sweep folder)
    sweep.sbatch          the Slurm job-array script
    scenes/vK.mdsl        the scene of variant K, bin/vK its solver, bin/builds.log one line
                          per build
    runs/NNNN/            one folder per run: stats.json, log, exit_status, command, snapshots
    results.csv, results.png   the collected table and its plot
"""
from __future__ import annotations

import argparse
import csv
import hashlib
import io
import itertools
import json
import math
import os
import re
import shlex
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

from . import pipeline
from ._version import __version__
from .backend import codegen, resources
from .diagnostics import DiagnosticSink, UserError, render_all, split_lines
from .frontend import check, parser, source

EXIT_OK, EXIT_USER = 0, 1

#: The solver's exit status after a signal made it write a checkpoint and stop (the integrator's
#: signal handling, docs/batch.md): the Slurm script requeues the task on it.
EXIT_CHECKPOINTED = 5

#: The solver option that names the checkpoint file its --checkpoint-every / --checkpoint-wall /
#: signal handling write, and --restart reads. Passed only when the sweep file has [checkpoint].
CHECKPOINT_FILE_OPTION = "--checkpoint"

#: Stats keys copied into the result table, after the run's own columns.
STATS_COLUMNS = ("status", "wall_s", "steps", "particle_steps_per_s", "t_end", "n_fluid",
                 "max_speed", "mass_initial", "mass_final", "mass_removed", "n_removed",
                 "wall_penetrations", "dt_min", "dt_max", "threads")

_TOP_KEYS = ("scene", "output", "repetitions", "threads", "parameters", "run", "build", "slurm",
             "checkpoint", "plot")
_TABLE_KEYS = {
    "run": ("t_end", "every", "snapshots", "csv", "args"),
    "build": ("precision", "cxxflags", "openmp", "cell_index", "max_particles", "max_cells"),
    "slurm": ("time", "signal_s", "partition", "account", "mem", "job_name", "launcher",
              "max_requeues", "array_limit", "options", "setup"),
    "checkpoint": ("every", "wall"),
    "plot": ("quantities",),
}
_RANGE_KEYS = ("start", "stop", "count", "spacing")


# --- errors ---------------------------------------------------------------------------------------

class SweepError(Exception):
    """A problem with the sweep file or its scene; `where` is 'file:line:col' or a file name."""

    def __init__(self, message: str, where: str = "", notes: Sequence[str] = ()):
        super().__init__(message)
        self.where, self.notes = where, tuple(notes)

    def render(self) -> str:
        head = f"{self.where}: error: {self}" if self.where else f"mdslc sweep: error: {self}"
        return head + "".join(f"\n  note: {n}" for n in self.notes)


class _Locator:
    """Finds where a key of the sweep file is written, for file:line:col in a message
    (tomllib gives values, not positions)."""

    def __init__(self, path: str, text: str):
        self.path, self.lines = path, split_lines(text)

    def at(self, key: str, table: Optional[str] = None) -> str:
        section: Optional[str] = None
        header = re.compile(r"\s*\[\s*([A-Za-z0-9_.\- \"]+?)\s*\]", flags=re.ASCII)
        pattern = re.compile(r'\s*(?:"%s"|\'%s\'|%s)\s*=' % ((re.escape(key),) * 3), flags=re.ASCII)
        inline = re.compile(r'[{,]\s*(?:"%s"|%s)\s*=' % ((re.escape(key),) * 2), flags=re.ASCII)
        for number, line in enumerate(self.lines, start=1):
            m = header.match(line)
            if m and not line.lstrip().startswith("[["):
                section = m.group(1).strip().strip('"')
                continue
            if section == table or (table and section and section.startswith(table + ".")):
                m = pattern.match(line)
                if m:
                    return f"{self.path}:{number}:{len(line) - len(line.lstrip()) + 1}"
                m = inline.search(line)
                if m and table is not None and table.split(".")[-1] != key:
                    return f"{self.path}:{number}:{m.start() + 2}"
        return self.path


# --- the run-time names of a scene ---------------------------------------------------------------

def runtime_names(text: str, file: str) -> Tuple[str, ...]:
    """The parameters a scene marks run-time (`\\runtime{name}`, one per command), in order.

    Read from the parsed scene until the compiler has a function of its own for this; swap it in
    here (this is the only place the sweep asks)."""
    tree = parser.parse(text, file, DiagnosticSink())
    names: List[str] = []
    for cmd in tree.commands:
        if cmd.name == "runtime" and cmd.args and cmd.args[0].text.strip() not in names:
            names.append(cmd.args[0].text.strip())
    return tuple(names)


def scene_parameter_names(scene) -> Tuple[str, ...]:
    """Every \\parameter name the checked scene accepts: the scene's own (g, layers) and those of
    its models (chosen or default)."""
    names = list(check._SCENE_PARAMETERS)
    for m in scene.models:
        names += [n for n, _ in m.params if n not in names]
    return tuple(names)


# --- variant scenes ------------------------------------------------------------------------------

def format_value(v: float) -> str:
    """A number as the scene and the solver's --set read it: ints as ints, floats round-trip."""
    if isinstance(v, int):
        return str(v)
    return repr(float(v))


def variant_text(text: str, file: str, values: Dict[str, float]) -> str:
    """The scene with each `\\parameter{name}{value}` of `values` given the new value. Only the
    value argument changes, so every line keeps its number and every other column; a name the
    scene has no \\parameter line for gets one at the end."""
    tree = parser.parse(text, file, DiagnosticSink())
    pieces = re.split(r"(\r\n|\r|\n)", text)          # line, break, line, break, ...
    lines, breaks = pieces[0::2], pieces[1::2]
    edits: Dict[int, List[Tuple[int, int, str]]] = {}
    missing = dict(values)
    for cmd in tree.commands:
        if cmd.name != "parameter" or len(cmd.args) != 2:
            continue
        name = cmd.args[0].text.strip()
        if name not in values:
            continue
        missing.pop(name, None)
        arg = cmd.args[1]
        new = format_value(values[name])
        start, end = arg.span.col - 1, arg.span.end_col - 1
        if arg.text == "":                            # `{}`: the span covers the braces
            new = "{" + new + "}"
        elif arg.text != arg.text.strip():            # keep the spaces around the number
            lead = len(arg.text) - len(arg.text.lstrip())
            start, end = start + lead, start + lead + len(arg.text.strip())
        edits.setdefault(arg.span.line, []).append((start, end, new))
    for number, changes in edits.items():
        line = lines[number - 1]
        for start, end, new in sorted(changes, reverse=True):
            line = line[:start] + new + line[end:]
        lines[number - 1] = line
    out = "".join(l + (breaks[i] if i < len(breaks) else "") for i, l in enumerate(lines))
    if missing:
        if out and not out.endswith(("\n", "\r")):
            out += "\n"
        out += "".join(f"\\parameter{{{n}}}{{{format_value(v)}}}   % added by mdslc sweep\n"
                       for n, v in missing.items())
    return out


# --- the sweep file ------------------------------------------------------------------------------

@dataclass
class Parameter:
    name: str
    values: Tuple[float, ...]
    log: bool                 # the values are log-spaced (the plot uses a log axis)
    runtime: bool = False


@dataclass
class Plan:
    file: Path                # the sweep file
    folder: Path              # the sweep folder
    scene: Path
    scene_text: str
    system: str
    parameters: List[Parameter]
    repetitions: int
    threads: int
    run: dict
    build: dict
    slurm: dict
    checkpoint: Optional[dict]
    plot: dict
    runtime: Tuple[str, ...] = ()


def _load_toml(path: Path) -> Tuple[dict, str]:
    try:
        import tomllib                                # Python 3.11+
    except ImportError:                               # pragma: no cover - older Pythons
        try:
            import tomli as tomllib                   # type: ignore[no-redef]
        except ImportError:
            raise SweepError("reading a sweep file needs Python 3.11 or the 'tomli' package "
                             "(pip install tomli)", str(path)) from None
    try:
        raw = path.read_bytes()
    except OSError as e:
        raise SweepError(f"cannot read the sweep file: {e.strerror}", str(path)) from None
    try:
        text = raw.decode("utf-8")
        data = tomllib.loads(text)
    except UnicodeDecodeError:
        raise SweepError("the sweep file is not UTF-8 text", str(path)) from None
    except tomllib.TOMLDecodeError as e:
        msg = str(e)
        m = re.search(r"\(at line (\d+), column (\d+)\)", msg, flags=re.ASCII)
        where = f"{path}:{m.group(1)}:{m.group(2)}" if m else str(path)
        msg = re.sub(r"\s*\(at line \d+, column \d+\)", "", msg, flags=re.ASCII)
        raise SweepError(f"not valid TOML: {msg}", where,
                         notes=["the format is described in docs/batch.md"]) from None
    return data, text


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _round(v: float) -> float:
    return float(f"{v:.12g}")


def _values(name: str, spec, loc: _Locator) -> Tuple[Tuple[float, ...], bool]:
    where = loc.at(name, "parameters")
    if _is_number(spec):
        return (spec,), False
    if isinstance(spec, list):
        if not spec:
            raise SweepError(f"parameter '{name}' has an empty list of values", where)
        bad = [v for v in spec if not _is_number(v)]
        if bad:
            raise SweepError(f"parameter '{name}': {bad[0]!r} is not a number", where,
                             notes=["give numbers, e.g. g = [9.81, 4.905]"])
        if len(set(spec)) != len(spec):
            raise SweepError(f"parameter '{name}' lists a value twice", where)
        return tuple(spec), False
    if isinstance(spec, dict):
        unknown = [k for k in spec if k not in _RANGE_KEYS]
        if unknown:
            raise SweepError(f"parameter '{name}': unknown range key '{unknown[0]}'",
                             loc.at(unknown[0], "parameters") if loc.at(unknown[0], "parameters")
                             != loc.path else where,
                             notes=["a range is {start = A, stop = B, count = N} with "
                                    "spacing = \"linear\" (the default) or \"log\""])
        for k in ("start", "stop", "count"):
            if k not in spec:
                raise SweepError(f"parameter '{name}': the range has no '{k}'", where,
                                 notes=["a range is {start = A, stop = B, count = N}"])
        a, b, n = spec["start"], spec["stop"], spec["count"]
        if not (_is_number(a) and _is_number(b)):
            raise SweepError(f"parameter '{name}': start and stop must be numbers", where)
        if not (isinstance(n, int) and not isinstance(n, bool) and n >= 1):
            raise SweepError(f"parameter '{name}': count must be a whole number, 1 or more "
                             f"(found {n!r})", where)
        spacing = spec.get("spacing", "linear")
        if spacing not in ("linear", "log"):
            raise SweepError(f"parameter '{name}': spacing must be \"linear\" or \"log\" "
                             f"(found {spacing!r})", where)
        if n == 1:
            return (a,), spacing == "log"
        if spacing == "log":
            if a <= 0 or b <= 0:
                raise SweepError(f"parameter '{name}': a log range needs start and stop above 0",
                                 where)
            vals = [_round(a * (b / a) ** (i / (n - 1))) for i in range(n)]
        else:
            vals = [_round(a + (b - a) * i / (n - 1)) for i in range(n)]
        if len(set(vals)) != len(vals):
            raise SweepError(f"parameter '{name}': the range gives a value twice", where)
        return tuple(vals), spacing == "log"
    raise SweepError(f"parameter '{name}': expected a number, a list of numbers or a range "
                     "{start, stop, count}", where)


def _check_keys(table: dict, allowed: Sequence[str], what: str, loc: _Locator,
                section: Optional[str]) -> None:
    for k in table:
        if k not in allowed:
            raise SweepError(f"unknown key '{k}' in {what}", loc.at(k, section),
                             notes=["the keys are: " + ", ".join(allowed)])


def _table(data: dict, name: str, loc: _Locator) -> dict:
    t = data.get(name, {})
    if not isinstance(t, dict):
        raise SweepError(f"'{name}' must be a table ([{name}])", loc.at(name))
    _check_keys(t, _TABLE_KEYS[name], f"[{name}]", loc, name)
    return t


def _expect(table: dict, key: str, kinds, what: str, loc: _Locator, section: str,
            test=lambda v: True) -> None:
    if key in table:
        v = table[key]
        if isinstance(v, bool) and bool not in kinds or not isinstance(v, kinds) or not test(v):
            raise SweepError(f"[{section}] {key} must be {what} (found {v!r})", loc.at(key, section))


def read_plan(path: Path, output: Optional[str] = None) -> Plan:
    """The sweep file, checked against itself and against its scene."""
    data, text = _load_toml(path)
    loc = _Locator(str(path), text)
    _check_keys(data, _TOP_KEYS, "the sweep file", loc, None)
    if "scene" not in data or not isinstance(data["scene"], str) or not data["scene"]:
        raise SweepError("the sweep file names no scene (scene = \"path/to/scene.mdsl\", "
                         "relative to the sweep file)", loc.at("scene"))
    base = path.resolve().parent
    scene = (base / data["scene"]).resolve()
    try:
        name, scene_text = source.read_scene(str(scene))
    except source.SourceError as e:
        raise SweepError(f"the scene: {e}", loc.at("scene")) from None

    sink = DiagnosticSink()
    try:
        checked = pipeline.front_end(scene_text, name, sink)
    except UserError as e:
        raise SweepError("the scene has errors:\n" + render_all(e.diagnostics,
                                                                 {name: scene_text, **e.sources}),
                         loc.at("scene")) from None
    known = scene_parameter_names(checked)
    runtime = runtime_names(scene_text, name)

    params_t = data.get("parameters", {})
    if not isinstance(params_t, dict) or not params_t:
        raise SweepError("the sweep file has no [parameters] to vary", loc.at("parameters"),
                         notes=["add e.g. '[parameters]' and 'g = [9.81, 4.905]'"])
    parameters = []
    for pname, spec in params_t.items():
        if pname not in known and pname not in runtime:
            notes = ["its parameters are: " + ", ".join(known),
                     "a parameter is a \\parameter name of the scene or of its models "
                     "(docs/language.md)"]
            if pname in check._NUMERIC:
                notes.append(f"'{pname}' is a command of its own (\\{pname}), not a "
                             "\\parameter: a sweep varies \\parameter values only")
            raise SweepError(f"scene '{scene.name}' has no parameter '{pname}'",
                             loc.at(pname, "parameters"), notes=notes)
        vals, log = _values(pname, spec, loc)
        parameters.append(Parameter(pname, vals, log, pname in runtime))

    reps = data.get("repetitions", 1)
    if not (isinstance(reps, int) and not isinstance(reps, bool) and reps >= 1):
        raise SweepError(f"repetitions must be a whole number, 1 or more (found {reps!r})",
                         loc.at("repetitions"))
    threads = data.get("threads", 1)
    if not (isinstance(threads, int) and not isinstance(threads, bool) and threads >= 1):
        raise SweepError(f"threads must be a whole number, 1 or more (found {threads!r})",
                         loc.at("threads"))

    run, build = _table(data, "run", loc), _table(data, "build", loc)
    slurm, plot = _table(data, "slurm", loc), _table(data, "plot", loc)
    checkpoint = _table(data, "checkpoint", loc) if "checkpoint" in data else None
    positive = (lambda v: v > 0)
    for k in ("t_end", "every"):
        _expect(run, k, (int, float), "a number above 0", loc, "run", positive)
    for k in ("snapshots", "csv"):
        _expect(run, k, (bool,), "true or false", loc, "run")
    _expect(run, "args", (list,), "a list of strings", loc, "run",
            lambda v: all(isinstance(a, str) and "\t" not in a and "\n" not in a for a in v))
    _expect(build, "precision", (str,), "\"double\" or \"float\"", loc, "build",
            lambda v: v in ("double", "float"))
    _expect(build, "cell_index", (str,), "\"auto\", \"dense\" or \"hashed\"", loc, "build",
            lambda v: v in ("auto", "dense", "hashed"))
    _expect(build, "cxxflags", (str,), "a string", loc, "build")
    _expect(build, "openmp", (bool,), "true or false", loc, "build")
    for k in ("max_particles", "max_cells"):
        _expect(build, k, (int,), "a whole number, 0 or more", loc, "build", lambda v: v >= 0)
    for k in ("time", "partition", "account", "mem", "job_name", "launcher"):
        _expect(slurm, k, (str,), "a string", loc, "slurm",
                lambda v: "\n" not in v and "'" not in v)
    if "time" in slurm and _slurm_seconds(slurm["time"]) is None:
        raise SweepError(f"[slurm] time must be Slurm's MM, HH:MM:SS or D-HH:MM:SS "
                         f"(found {slurm['time']!r})", loc.at("time", "slurm"))
    for k in ("signal_s", "max_requeues", "array_limit"):
        _expect(slurm, k, (int,), "a whole number, 0 or more", loc, "slurm", lambda v: v >= 0)
    for k in ("options", "setup"):
        _expect(slurm, k, (list,), "a list of strings", loc, "slurm",
                lambda v: all(isinstance(a, str) and "\n" not in a for a in v))
    limit = _slurm_seconds(slurm.get("time", "01:00:00"))
    if limit is not None and slurm.get("signal_s", 120) >= limit:
        raise SweepError(f"[slurm] signal_s ({slurm.get('signal_s', 120)} s) must be less than "
                         f"the time limit ({limit} s)", loc.at("signal_s", "slurm"))
    if checkpoint is not None:
        for k in ("every", "wall"):
            _expect(checkpoint, k, (int, float), "a number above 0", loc, "checkpoint", positive)
    _expect(plot, "quantities", (list,), "a list of stats keys", loc, "plot",
            lambda v: all(isinstance(a, str) for a in v))

    folder = Path(output).resolve() if output else \
        (base / data.get("output", path.stem + "_sweep")).resolve()
    if "output" in data and not isinstance(data["output"], str):
        raise SweepError("output must be a folder name", loc.at("output"))
    return Plan(path, folder, scene, scene_text, checked.name, parameters, reps, threads, run,
                build, slurm, checkpoint, plot, runtime)


def _slurm_seconds(text: str) -> Optional[int]:
    """Slurm's time formats (M, M:S, H:M:S, D-H, D-H:M, D-H:M:S) -> seconds."""
    m = re.fullmatch(r"(?:(\d+)-)?(\d+)(?::(\d+))?(?::(\d+))?", text.strip(), flags=re.ASCII)
    if not m:
        return None
    d, a, b, c = (int(x) if x else None for x in m.groups())
    if d is not None:                       # D-H[:M[:S]]
        return d * 86400 + a * 3600 + (b or 0) * 60 + (c or 0)
    if c is not None:                       # H:M:S
        return a * 3600 + b * 60 + c
    if b is not None:                       # M:S
        return a * 60 + b
    return a * 60                           # M


# --- runs and variants ---------------------------------------------------------------------------

@dataclass
class Variant:
    index: int
    values: Dict[str, float]  # the compile-time values
    text: str                 # its scene

    @property
    def name(self) -> str:
        return f"v{self.index}"


@dataclass
class Run:
    index: int
    values: Dict[str, float]
    repetition: int
    variant: int
    folder: str               # relative to the sweep folder
    command: List[str] = field(default_factory=list)

    @property
    def checkpoint(self) -> str:
        return f"{self.folder}/checkpoint.h5"


def expand(plan: Plan) -> Tuple[List[Variant], List[Run]]:
    """The runs (the product of the parameter lists in file order, the last one fastest, then
    the repetitions) and the variants they need (one per distinct compile-time combination)."""
    combos = list(itertools.product(*(p.values for p in plan.parameters)))
    total = len(combos) * plan.repetitions
    width = max(4, len(str(total - 1)))
    variants: Dict[Tuple, Variant] = {}
    runs: List[Run] = []
    for combo in combos:
        values = {p.name: v for p, v in zip(plan.parameters, combo)}
        fixed = {p.name: values[p.name] for p in plan.parameters if not p.runtime}
        key = tuple(fixed.items())
        if key not in variants:
            variants[key] = Variant(len(variants), fixed,
                                    variant_text(plan.scene_text, str(plan.scene), fixed))
        for rep in range(plan.repetitions):
            i = len(runs)
            run = Run(i, values, rep, variants[key].index, f"runs/{i:0{width}d}")
            run.command = _command(plan, variants[key], run)
            runs.append(run)
    return list(variants.values()), runs


def _command(plan: Plan, variant: Variant, run: Run) -> List[str]:
    r = plan.run
    cmd = [f"bin/{variant.name}"]
    if "t_end" in r:
        cmd += ["--t-end", format_value(r["t_end"])]
    if "every" in r:
        cmd += ["--every", format_value(r["every"])]
    cmd += ["--out", f"{run.folder}/out" if r.get("snapshots", True) else ""]
    if r.get("csv", False):
        cmd += ["--csv", f"{run.folder}/particles.csv"]
    cmd += ["--stats", f"{run.folder}/stats.json", "--quiet", "--threads", str(plan.threads)]
    for p in plan.parameters:
        if p.runtime:
            cmd += ["--set", f"{p.name}={format_value(run.values[p.name])}"]
    if plan.checkpoint is not None:
        cmd += [CHECKPOINT_FILE_OPTION, run.checkpoint]
        if "every" in plan.checkpoint:
            cmd += ["--checkpoint-every", format_value(plan.checkpoint["every"])]
        if "wall" in plan.checkpoint:
            cmd += ["--checkpoint-wall", format_value(plan.checkpoint["wall"])]
    return cmd + list(r.get("args", []))


# --- building ------------------------------------------------------------------------------------

def _build_args(plan: Plan) -> List[str]:
    b = plan.build
    args = ["--precision", b.get("precision", "double"), "--cell-index", b.get("cell_index", "auto")]
    if b.get("cxxflags"):
        args.append("--cxxflags=" + b["cxxflags"])
    if not b.get("openmp", True):
        args.append("--no-openmp")
    for k in ("max_particles", "max_cells"):
        if k in b:
            args += ["--" + k.replace("_", "-"), str(b[k])]
    return args


def _inputs_digest() -> str:
    """A digest of everything a solver is built from besides its scene: the templates, the
    runtime headers, the compiler's own code and the environment the build reads."""
    h = hashlib.sha256(__version__.encode())
    files = [Path(p) for p in codegen.template_files()]
    files += sorted(resources.include_dir().rglob("*.hpp"))
    files += sorted(p for p in Path(__file__).resolve().parent.rglob("*.py")
                    if p.name not in ("sweep.py", "plot.py"))      # they build nothing
    for p in files:
        h.update(str(p).encode())
        try:
            h.update(p.read_bytes())
        except OSError:
            pass
    for var in ("CXX", "CXXFLAGS", "HDF5_ROOT", "HDF5_DIR", "EIGEN3_INCLUDE_DIR"):
        h.update(f"{var}={os.environ.get(var, '')}".encode())
    return h.hexdigest()


def _check_variants(plan: Plan, variants: Sequence[Variant], folder: Path) -> None:
    """Every variant through the compiler's checks before any build: a value outside a
    parameter's rule is reported at once, in the variant's scene."""
    for v in variants:
        name = str(folder / "scenes" / f"{v.name}.mdsl")
        try:
            pipeline.compile_program(v.text, name)
        except UserError as e:
            values = ", ".join(f"{k} = {format_value(x)}" for k, x in v.values.items())
            raise SweepError(f"the scene with {values} has errors:\n"
                             + render_all(e.diagnostics, {name: v.text, **e.sources}),
                             _blame(plan, v, e.diagnostics)) from None


def _blame(plan: Plan, v: Variant, diagnostics) -> str:
    """Where in the sweep file the value is that a variant's first error points at (its
    \\parameter line), else the sweep file."""
    _, text = _load_toml(plan.file)
    loc = _Locator(str(plan.file), text)
    tree = parser.parse(v.text, "variant", DiagnosticSink())
    lines = {d.span.line for d in diagnostics if getattr(d, "span", None) is not None}
    for cmd in tree.commands:
        if cmd.name == "parameter" and cmd.args and cmd.span.line in lines:
            name = cmd.args[0].text.strip()
            if name in v.values:
                return loc.at(name, "parameters")
    return str(plan.file)


def build_variants(plan: Plan, variants: Sequence[Variant], verbose: bool = False) -> Tuple[int, int]:
    """Build each variant's solver unless the one in bin/ was built from the same inputs.
    Returns (built, reused)."""
    from . import cli                                  # cli imports this module lazily
    scenes, bins = plan.folder / "scenes", plan.folder / "bin"
    scenes.mkdir(parents=True, exist_ok=True)
    bins.mkdir(parents=True, exist_ok=True)
    digest = _inputs_digest()
    build_args = _build_args(plan)
    built = reused = 0
    for v in variants:
        scene_file, exe = scenes / f"{v.name}.mdsl", bins / v.name
        key = hashlib.sha256((v.text + "\0" + json.dumps(build_args) + "\0" + digest)
                             .encode()).hexdigest()
        stamp = bins / f"{v.name}.key"
        if exe.is_file() and stamp.is_file() and stamp.read_text().strip() == key:
            reused += 1
            continue
        cli.write_atomic(str(scene_file), v.text.encode())
        values = ", ".join(f"{k} = {format_value(x)}" for k, x in v.values.items()) or "as written"
        _say(f"building {v.name} ({values})")
        started = time.monotonic()
        status = cli.run([str(scene_file), "--emit", "exe", "-o", str(exe)] + build_args
                         + (["-v"] if verbose else []))
        if status != 0:
            _remove(stamp)
            raise SweepError(f"building the solver of {v.name} ({values}) failed (the "
                             "compiler's message is above)", str(plan.file))
        cli.write_atomic(str(stamp), (key + "\n").encode())
        with open(bins / "builds.log", "a") as log:
            log.write(f"{time.strftime('%Y-%m-%dT%H:%M:%S')}\t{v.name}\t{values}\t"
                      f"{time.monotonic() - started:.1f} s\n")
        built += 1
    return built, reused


# --- writing the sweep folder -------------------------------------------------------------------

def write_folder(plan: Plan, variants: Sequence[Variant], runs: Sequence[Run]) -> None:
    from . import cli
    folder = plan.folder
    for sub in ["scenes", "bin"] + [run.folder for run in runs]:
        (folder / sub).mkdir(parents=True, exist_ok=True)
    for v in variants:
        cli.write_atomic(str(folder / "scenes" / f"{v.name}.mdsl"), v.text.encode())
    rows = ["index\trun\tcheckpoint\tcommand"]
    rows += [f"{r.index}\t{r.folder}\t{r.checkpoint}\t{shlex.join(r.command)}" for r in runs]
    cli.write_atomic(str(folder / "runs.tsv"), ("\n".join(rows) + "\n").encode())
    meta = {
        "mdsl": __version__, "sweep_file": str(plan.file), "scene": str(plan.scene),
        "system": plan.system, "repetitions": plan.repetitions, "threads": plan.threads,
        "parameters": [{"name": p.name, "values": list(p.values), "log": p.log,
                        "runtime": p.runtime} for p in plan.parameters],
        "variants": [{"name": v.name, "values": v.values} for v in variants],
        "plot": plan.plot,
        "runs": [{"index": r.index, "values": r.values, "repetition": r.repetition,
                  "variant": f"v{r.variant}", "folder": r.folder, "command": r.command}
                 for r in runs],
    }
    cli.write_atomic(str(folder / "sweep.json"), (json.dumps(meta, indent=2) + "\n").encode())
    script = slurm_script(plan, len(runs))
    cli.write_atomic(str(folder / "sweep.sbatch"), script.encode())
    os.chmod(folder / "sweep.sbatch", 0o755 & ~_umask())


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def slurm_script(plan: Plan, n_runs: int) -> str:
    import jinja2
    s = plan.slurm
    launcher = s.get("launcher", "srun")
    if launcher == "srun":
        launcher = f'srun --ntasks=1 --cpus-per-task="${{SLURM_CPUS_PER_TASK:-{plan.threads}}}"'
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(resources.template_dir())),
                             undefined=jinja2.StrictUndefined, trim_blocks=True,
                             lstrip_blocks=True, keep_trailing_newline=True, autoescape=False)
    return env.get_template("batch/sweep.sbatch.j2").render(
        sweep_file=str(plan.file), folder=str(plan.folder), folder_q=shlex.quote(str(plan.folder)),
        n_runs=n_runs, threads=plan.threads, time=s.get("time", "01:00:00"),
        signal_s=s.get("signal_s", 120), job_name=s.get("job_name", plan.system),
        partition=s.get("partition", ""), account=s.get("account", ""), mem=s.get("mem", ""),
        array_limit=s.get("array_limit", 0), options=s.get("options", []),
        setup=s.get("setup", []), launcher=launcher,
        max_requeues=s.get("max_requeues", 20), checkpointed=EXIT_CHECKPOINTED,
        log_width=max(4, len(str(n_runs - 1))), version=__version__)


# --- running here --------------------------------------------------------------------------------

def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):          # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _done(folder: Path, run: Run) -> bool:
    """A run that finished with this very command needs no rerun."""
    d = folder / run.folder
    try:
        return ((d / "exit_status").read_text().strip() == "0" and (d / "stats.json").is_file()
                and (d / "command").read_text() == shlex.join(run.command) + "\n")
    except OSError:
        return False


def run_local(plan: Plan, runs: Sequence[Run], jobs: int, rerun: bool = False) -> int:
    """Run the runs here, `jobs` at a time; returns how many did not end with status 0."""
    folder = plan.folder
    todo = [r for r in runs if rerun or not _done(folder, r)]
    if len(todo) < len(runs):
        _say(f"{len(runs) - len(todo)} run(s) already done with the same command (--rerun to "
             "run them again)")
    running: Dict[int, Tuple[subprocess.Popen, Run, object, float]] = {}
    failed = 0
    queue = list(todo)

    def start(run: Run) -> None:
        d = folder / run.folder
        d.mkdir(parents=True, exist_ok=True)
        _remove(d / "exit_status")
        _remove(d / "stats.json")                  # a failed run must not show older stats
        (d / "command").write_text(shlex.join(run.command) + "\n")
        cmd = list(run.command)
        if (folder / run.checkpoint).is_file():
            cmd += ["--restart", run.checkpoint]
        log = open(d / "log", "a")
        log.write(f"# mdslc sweep: {shlex.join(cmd)}\n")
        log.flush()
        cmd[0] = str(folder / cmd[0])
        proc = subprocess.Popen(cmd, cwd=folder, stdout=log, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL)
        running[proc.pid] = (proc, run, log, time.monotonic())

    try:
        while queue or running:
            while queue and len(running) < jobs:
                start(queue.pop(0))
            finished = [pid for pid, (p, *_rest) in running.items() if p.poll() is not None]
            if not finished:
                time.sleep(0.05)
                continue
            for pid in finished:
                proc, run, log, t0 = running.pop(pid)
                log.close()
                (folder / run.folder / "exit_status").write_text(f"{proc.returncode}\n")
                failed += proc.returncode != 0
                _say(f"run {run.index} ({_describe(run.values)}, repetition {run.repetition}): "
                     f"exit {proc.returncode} after {time.monotonic() - t0:.1f} s")
    except KeyboardInterrupt:
        for proc, *_ in running.values():
            proc.send_signal(signal.SIGTERM)   # the solver checkpoints and stops (exit 5)
        for proc, run, log, _ in running.values():
            proc.wait()
            log.close()
            (folder / run.folder / "exit_status").write_text(f"{proc.returncode}\n")
        raise
    return failed


def _describe(values: Dict[str, float]) -> str:
    return ", ".join(f"{k} = {format_value(v)}" for k, v in values.items())


# --- collecting ----------------------------------------------------------------------------------

def collect(folder: Path) -> Tuple[Path, Optional[Path], int, int]:
    """results.csv (one row per run) and results.png from the runs' stats. Returns the paths,
    the number of runs and the number that ended ok."""
    from . import cli
    try:
        meta = json.loads((folder / "sweep.json").read_text())
    except (OSError, ValueError) as e:
        raise SweepError(f"no sweep here: cannot read {folder / 'sweep.json'} "
                         f"({getattr(e, 'strerror', None) or e}); run 'mdslc sweep FILE' first",
                         str(folder)) from None
    names = [p["name"] for p in meta["parameters"]]
    columns = ["index"] + names + ["repetition", "variant", "exit_status"] + list(STATS_COLUMNS)
    rows = []
    for r in meta["runs"]:
        d = folder / r["folder"]
        row = {"index": r["index"], "repetition": r["repetition"], "variant": r["variant"]}
        row.update(r["values"])
        try:
            stats = json.loads((d / "stats.json").read_text())
        except (OSError, ValueError):
            stats = {}
        try:
            row["exit_status"] = int((d / "exit_status").read_text().strip())
        except (OSError, ValueError):
            row["exit_status"] = stats.get("exit_status", "")
        for k in STATS_COLUMNS:
            row[k] = stats.get(k, "")
        if not stats:
            row["status"] = "not run" if row["exit_status"] == "" else "no stats"
        rows.append(row)
    out = io.StringIO()
    w = csv.DictWriter(out, fieldnames=columns, lineterminator="\n")
    w.writeheader()
    for row in rows:
        w.writerow({k: ("" if row.get(k) is None else row.get(k, "")) for k in columns})
    csv_path = folder / "results.csv"
    cli.write_atomic(str(csv_path), out.getvalue().encode())
    ok = sum(1 for r in rows if r["status"] == "ok")
    png = _plot(folder / "results.png", meta, rows)
    return csv_path, png, len(rows), ok


def _plot(png: Path, meta: dict, rows: List[dict]) -> Optional[Path]:
    """One panel per parameter (columns) and quantity (rows): the quantity against the
    parameter, one line per combination of the other parameters (mean over repetitions)."""
    try:
        import matplotlib
    except ImportError:
        _say("matplotlib is missing: no results.png (pip install mdsl[plot])")
        return None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    params = meta["parameters"]
    quantities = meta.get("plot", {}).get("quantities") or ["max_speed", "particle_steps_per_s"]
    ok = [r for r in rows if r["status"] == "ok"]
    fig, axes = plt.subplots(len(quantities), len(params), squeeze=False, dpi=120,
                             figsize=(4.2 * len(params), 3.2 * len(quantities)))
    for col, p in enumerate(params):
        others = [q["name"] for q in params if q["name"] != p["name"]]
        for row_i, qty in enumerate(quantities):
            ax = axes[row_i][col]
            groups: Dict[Tuple, Dict[float, List[float]]] = {}
            for r in ok:
                y = r.get(qty, "")
                if not _is_number(y):
                    continue
                g = tuple(r[o] for o in others)
                groups.setdefault(g, {}).setdefault(r[p["name"]], []).append(y)
            for g, by_x in sorted(groups.items()):
                xs = sorted(by_x)
                ys = [sum(by_x[x]) / len(by_x[x]) for x in xs]
                label = ", ".join(f"{o} = {format_value(v)}" for o, v in zip(others, g)) or None
                ax.plot(xs, ys, marker="o", label=label)
            if p["log"]:
                ax.set_xscale("log")
            ax.set_xlabel(p["name"] + (" (run-time)" if p["runtime"] else ""))
            ax.set_ylabel(qty)
            ax.grid(alpha=0.3)
            if 0 < len(groups) <= 6 and others:
                ax.legend(fontsize=7)
    fig.suptitle(f"{meta['system']}: {len(ok)} of {len(rows)} runs ok")
    fig.tight_layout()
    tmp = png.with_name("." + png.name + ".tmp.png")
    fig.savefig(tmp)
    plt.close(fig)
    os.replace(tmp, png)
    return png


# --- the command ---------------------------------------------------------------------------------

def _say(text: str) -> None:
    try:
        sys.stderr.write(f"mdslc sweep: {text}\n")
        sys.stderr.flush()
    except (OSError, ValueError):
        pass


def _remove(path) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


def make_parser() -> argparse.ArgumentParser:
    from .cli import _Parser
    p = _Parser(prog="mdslc sweep", description=__doc__,
                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("sweep_file", help="the sweep file (TOML; docs/batch.md)")
    p.add_argument("-o", "--output", metavar="DIR",
                   help="the sweep folder (default: the sweep file's 'output', else "
                        "NAME_sweep next to it)")
    what = p.add_mutually_exclusive_group()
    what.add_argument("--run-local", action="store_true",
                      help="also run every run on this machine, then collect")
    what.add_argument("--collect", action="store_true",
                      help="only collect the runs' stats into results.csv and results.png")
    p.add_argument("-j", "--jobs", metavar="N", type=int, default=0,
                   help="--run-local: runs at a time (default: the cores divided by the "
                        "sweep's threads per run; N x threads may not exceed the cores)")
    p.add_argument("--rerun", action="store_true",
                   help="--run-local: run again the runs that already ended ok")
    p.add_argument("-v", "--verbose", action="store_true", help="show the build commands")
    return p


def main(argv: Sequence[str]) -> int:
    args = make_parser().parse_args(list(argv))
    try:
        return _main(args)
    except SweepError as e:
        sys.stderr.write(e.render() + "\n")
        return EXIT_USER
    except resources.InstallationError as e:
        sys.stderr.write(f"mdslc sweep: error: {e}\n")
        return EXIT_USER
    except OSError as e:                          # the sweep folder: unwritable, full disk
        sys.stderr.write(f"mdslc sweep: error: {e.strerror or e}"
                         + (f": '{e.filename}'" if e.filename else "") + "\n")
        return EXIT_USER
    except Exception as e:
        from .cli import OutputError
        if isinstance(e, OutputError):
            sys.stderr.write(f"mdslc sweep: error: {e}\n")
            return EXIT_USER
        raise


def _main(args: argparse.Namespace) -> int:
    path = Path(args.sweep_file)
    if args.collect:
        folder = Path(args.output).resolve() if args.output else read_plan(path).folder
        return _report_collect(folder)
    plan = read_plan(path, args.output)
    variants, runs = expand(plan)
    cores = _cores()
    jobs = args.jobs or max(1, cores // plan.threads)
    if args.run_local:
        if args.jobs < 0:
            raise SweepError("-j must be 1 or more")
        if args.jobs and args.jobs * plan.threads > cores:
            raise SweepError(f"-j {args.jobs} runs x {plan.threads} threads each is more than "
                             f"the {cores} cores here; use -j {max(1, cores // plan.threads)}")
        if plan.threads > cores:
            _say(f"each run asks for {plan.threads} threads and this machine has {cores} "
                 "cores: running one at a time")
    try:
        plan.folder.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise SweepError(f"cannot make the sweep folder '{plan.folder}': {e.strerror}") from None
    _check_variants(plan, variants, plan.folder)
    built, reused = build_variants(plan, variants, args.verbose)
    write_folder(plan, variants, runs)
    _say(f"{len(runs)} runs of {len(variants)} solver(s) ({built} built, {reused} reused) "
         f"in {plan.folder}")
    if len(runs) > 1001:
        _say(f"warning: {len(runs)} runs: Slurm's default MaxArraySize allows array indices up "
             "to 1000; ask your admins, or split the study")
    if re.search(r"\s", str(plan.folder), flags=re.ASCII):
        _say(f"warning: the sweep folder '{plan.folder}' has a space in its path: sweep.sbatch's "
             "#SBATCH --chdir cannot hold it (the local runner can); choose another folder")
    if not args.run_local:
        again = shlex.join(["mdslc", "sweep", args.sweep_file]
                           + (["-o", args.output] if args.output else []))
        print(f"submit on Slurm:  sbatch {shlex.quote(str(plan.folder / 'sweep.sbatch'))}")
        print(f"or run here:      {again} --run-local")
        print(f"then collect:     {again} --collect")
        return EXIT_OK
    _say(f"running {len(runs)} runs, {jobs} at a time with {plan.threads} thread(s) each")
    try:
        failed = run_local(plan, runs, jobs, args.rerun)
    except KeyboardInterrupt:
        _say("interrupted: the running solvers were sent SIGTERM; "
             "rerun the same command to continue")
        _report_collect(plan.folder)
        return 130
    status = _report_collect(plan.folder)
    if failed:
        _say(f"{failed} run(s) did not end with status 0 (see runs/*/log)")
        return EXIT_USER
    return status


def _report_collect(folder: Path) -> int:
    csv_path, png, n, ok = collect(folder)
    print(csv_path)
    if png:
        print(png)
    _say(f"{ok} of {n} runs ok")
    return EXIT_OK
