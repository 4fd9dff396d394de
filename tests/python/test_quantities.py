"""Derived quantities: no number of a scene, however large or small, makes a traceback, a solver
that does not compile, or one that cannot run.

The property test gives every number of several valid scenes a random magnitude (10^-330 to
10^330, 0, negative) and asks that mdslc either accepts the scene with constants a compiler and
the solver can use, or refuses it with a located diagnostic: never a bug exit. The edge tests
find the smallest smoothing length mdslc accepts and compile the solver there with g++, in
double and in float, and show that one step beyond it g++ rejects the code that mdslc refused.
"""
from __future__ import annotations

import json
import math
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from mdsl import cli, pipeline
from mdsl.ir import quantities
from mdsl.diagnostics import UserError
from mdsl.limits import Limits
from mdsl.models import REGISTRY

from conftest import EXAMPLES, SCENES, mdslc

SEED = EXAMPLES / "seed_dam_break.mdsl"

# A scene with the lattices the others lack: a fluid ball, a solid ball and a solid box wall,
# an explicit domain, the cubic spline, every parameter written.
BALLS = r"""
\system{balls}
\region{drop}{circle}
\center{0.5, 0.6}
\radius{0.2}
\region{rock}{circle}
\center{0.5, 0.2}
\radius{0.1}
\region{slab}{rectangle}
\constraint{x}{0, 1}
\constraint{y}{-0.1, 0}
\region{box}{rectangle}
\constraint{x}{-0.2, 1.2}
\constraint{y}{-0.2, 1.5}
\fluid{water}{drop}
\density{1000}
\viscosity{0.001}
\smoothing{0.02}
\spacing{0.015}
\soundspeed{30}
\boundary{rock}
\boundary{slab}
\domain{box}
\kernel{cubic_spline}
\parameter{g}{9.81}
\parameter{alpha}{0.02}
\parameter{delta}{0.1}
\parameter{cfl}{0.25}
\parameter{layers}{3}
\endtime{0.5}
\output{0.01}
"""

SCENES_TEXT = {
    "seed": SEED.read_text(),
    "dam_break": (EXAMPLES / "dam_break.mdsl").read_text(),
    "column_3d": (SCENES / "column_3d.mdsl").read_text(),
    "walls_2d": (SCENES / "walls_2d.mdsl").read_text(),
    "balls": BALLS,
}
_NUMBER = re.compile(r"(?<![\w.+-])[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?(?![\w.])")
_NAMED = re.compile(r"\s*\\(system|region|fluid|boundary|domain|kernel)\{")


def numbers_of(text: str):
    """(line index, start, end) of every number written in a command of `text`."""
    out = []
    for n, line in enumerate(text.split("\n")):
        code = re.split(r"[#%]", line)[0]
        if not code.lstrip().startswith("\\") or _NAMED.match(code):
            continue
        for m in _NUMBER.finditer(code):
            if code[:m.start()].count("{") > code[:m.start()].count("}") or \
                    code.rfind("{", 0, m.start()) > code.rfind("}", 0, m.start()):
                out.append((n, m.start(), m.end()))
    return out


def mutate(text: str, changes) -> str:
    """`text` with some numbers changed: changes maps a number's index to ("scale", e): times
    10^e; ("exponent", e): its mantissa times 10^e; "zero"; "negative"."""
    lines = text.split("\n")
    spots = numbers_of(text)
    for index in sorted(changes, key=lambda i: spots[i], reverse=True):
        n, a, b = spots[index]
        change, old = changes[index], lines[n][a:b]
        if change == "zero":
            new = "0"
        elif change == "negative":
            new = old[1:] if old.startswith("-") else "-" + old
        elif change[0] == "scale":
            value = float(old) * 10.0 ** change[1] if float(old) else 10.0 ** change[1]
            new = repr(value) if math.isfinite(value) else "1e400"
        else:
            mantissa = old.lower().split("e")[0]
            new = f"{mantissa if float(mantissa) else '1'}e{change[1]}"
        lines[n] = lines[n][:a] + new + lines[n][b:]
    return "\n".join(lines)


def changes_for(text: str):
    """One to three numbers of `text`, each changed a little (10^-15..10^15 times), to any
    magnitude (10^-330..10^330; often one where a square, cube or fourth power of it leaves the
    range of a double or a float), to 0 or to its negative."""
    edges = [e * sign for e in (308, 307, 200, 160, 154, 103, 77, 62, 38, 19) for sign in (1, -1)]
    one = st.one_of(st.tuples(st.just("scale"), st.integers(-15, 15)),
                    st.tuples(st.just("exponent"), st.integers(-330, 330)),
                    st.tuples(st.just("exponent"), st.sampled_from(edges + [-320, -330])),
                    st.sampled_from(["zero", "negative"]))
    return st.dictionaries(st.integers(0, len(numbers_of(text)) - 1), one, min_size=1,
                           max_size=3)


# The scene's folded constants: at namespace scope, at the start of a line (the templates' own
# class constants, such as the SIMD rows' column numbers, are indented and not the scene's).
_CONSTEXPR = re.compile(r"^constexpr (real|int|std::array<real, dim>) (\w+) = (.*?);", re.MULTILINE | re.ASCII)


def constants_of(cpp: str):
    out = {}
    for kind, name, value in _CONSTEXPR.findall(cpp):
        if name == "fluid" or "*" in value:
            continue
        items = value.strip("{}").split(",")
        out[name] = [int(v) if kind == "int" else float(v) for v in items]
    return out


def assert_solver_can_use(cpp: str, program, limits: Limits):
    """What an accepted scene must give: constexprs that are finite, nonzero ones normal, ints
    that fit, what the kernel computes from h in range, and sizes within the limits."""
    real = quantities.REALS[limits.precision]
    consts = constants_of(cpp)
    assert {"h", "dx", "mass", "c0", "tait_B", "domain_lo"} <= set(consts)
    for name, values in consts.items():
        for v in values:
            if isinstance(v, int):
                assert abs(v) <= 2 ** 31 - 1, name
                continue
            assert math.isfinite(v) and abs(v) <= real.max, (name, v)
            if name not in ("fluid_top", "domain_lo", "domain_hi", "gravity"):
                assert abs(v) >= real.min, (name, v)
    h = consts["h"][0]
    d = consts["dim"][0]
    # The kernel's constants (include/mdsl/models/Kernel_*.hpp), written out independently.
    norm = 7 / (4 * math.pi * h * h) if d == 2 else 21 / (16 * math.pi * h * h * h)
    rho0, B = consts["rho0"][0], consts["tait_B"][0]
    p_rho2 = 127 * B / (2 * rho0) / (2 * rho0)       # p/rho^2 where the guard stops a run
    for x in (h * h, 1 / h, norm, 5 * norm / (h * h), consts["support"][0] ** 2,
              rho0 * consts["c0"][0] ** 2, p_rho2, consts["mass"][0] * p_rho2 * 5 * norm / h):
        assert real.min <= x <= real.max
    s = program.sizes
    assert s.particles <= limits.max_particles and s.n_cells <= limits.max_cells
    assert s.snapshots <= 100_000 and s.steps <= 1e12


def compile_or_refuse(text: str, limits: Limits = Limits()):
    """(cpp, program) of an accepted scene, or None after checking the refusal is located."""
    try:
        cpp, compiled = pipeline.compile_to_cpp(text, "t.mdsl", limits=limits)
    except UserError as e:
        errors = [d for d in e.diagnostics if d.severity == "error"]
        assert errors
        for d in errors:
            assert d.span is not None and d.span.line > 0, d
        return None
    return cpp, compiled.program


@pytest.mark.parametrize("name", sorted(SCENES_TEXT))
@settings(max_examples=120, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(data=st.data())
def test_any_magnitude_of_any_number_is_accepted_sanely_or_refused_at_a_place(name, data):
    text = SCENES_TEXT[name]
    changes = data.draw(changes_for(text))
    mutated = mutate(text, changes)
    result = compile_or_refuse(mutated)             # any other exception fails the test
    if result is not None:
        assert_solver_can_use(*result, Limits())


@settings(max_examples=60, deadline=None, derandomize=True, database=None)
@given(data=st.data())
def test_the_same_holds_in_float(data):
    text = SCENES_TEXT[data.draw(st.sampled_from(sorted(SCENES_TEXT)))]
    mutated = mutate(text, data.draw(changes_for(text)))
    limits = Limits(precision="float")
    result = compile_or_refuse(mutated, limits)
    if result is not None:
        assert_solver_can_use(*result, limits)


def test_the_mutations_reach_every_number():
    """The property test is only as good as its mutations: each scene's every number is found."""
    counts = {name: len(numbers_of(text)) for name, text in SCENES_TEXT.items()}
    # The seed: 4 constraints of 2 numbers, density, viscosity, smoothing, g; the balls: 2
    # centres, 2 radii, 4 constraints, 5 numeric commands, 5 parameters, end time, output.
    assert counts["seed"] == 12 and counts["balls"] == 26
    every = {i: ("exponent", 5) for i in range(12)}
    assert mutate(SCENES_TEXT["seed"], every).count("e5") == 12


# --- the issue's cases -------------------------------------------------------------------------

def run_cli(args, capsys):
    code = cli.main([str(a) for a in args])
    return code, capsys.readouterr().err


def seed_with(old: str, new: str) -> str:
    text = SEED.read_text()
    assert old in text
    return text.replace(old, new, 1)


G = "\\parameter{g}{9.81}"
ISSUE_CASES = [
    # (scene edit, line:col of the error, words of its message)
    (("\\constraint{x}{0, 2.0}", "\\constraint{x}{0, 1e308}"), "10:19", "cannot resolve"),
    (("\\smoothing{0.02}", "\\smoothing{1e308}"), "14:15", "holds no particle"),
    ((G, G + "\n\\soundspeed{1e160}"), "24:13", "tait_B"),
    (("\\density{1000}", "\\density{9e307}"), "15:10", "tait_B"),
    (("\\viscosity{0.001}", "\\viscosity{1e-320}"), "16:12", "too small"),
    (("\\smoothing{0.02}", "\\smoothing{1e-200}"), "17:12", "is 0 in double"),
    (("\\density{1000}", "\\density{1e-320}"), "15:10", "too small"),
    ((G, G + "\n\\parameter{layers}{3000000000}"), "24:20", "more than an int holds"),
    ((G, G + "\n\\output{1e-300}"), "24:9", "snapshots"),
    ((G, G + "\n\\endtime{1e30}"), "24:10", "time steps"),
    (("\\constraint{x}{0, 2.0}", "\\constraint{x}{0, 1e-200}"), None, None),   # a tiny wall: fine
]


@pytest.mark.parametrize("edit, where, words", ISSUE_CASES,
                         ids=[e[0][1].split("\n")[-1] for e in ISSUE_CASES])
def test_the_issues_numbers_are_located_diagnostics(edit, where, words, tmp_path, capsys):
    scene = tmp_path / "s.mdsl"
    scene.write_text(seed_with(*edit))
    code, err = run_cli([scene, "-o", tmp_path / "s.cpp"], capsys)
    assert "Traceback" not in err and "internal compiler error" not in err
    if where is None:
        assert code == 0, err
        return
    assert code == 1
    first = err.splitlines()[0]
    assert first.startswith(f"{scene}:{where}: error:") and words in first, first
    assert not (tmp_path / "s.cpp").exists()


def test_a_circle_far_away_and_a_tiny_line_are_no_traceback(tmp_path, capsys):
    text = BALLS.replace("\\center{0.5, 0.2}", "\\center{1e300, 0.2}")
    scene = tmp_path / "far.mdsl"
    scene.write_text(text)
    code, err = run_cli([scene, "--emit", "ir"], capsys)
    assert code == 1 and "Traceback" not in err
    line = BALLS.replace("\\region{slab}{rectangle}\n\\constraint{x}{0, 1}\n"
                         "\\constraint{y}{-0.1, 0}", "\\region{slab}{line}\n"
                         "\\constraint{x}{0, 1e-200}\n\\constraint{y}{-0.1, -0.1}")
    assert line != BALLS
    scene.write_text(line)
    code, err = run_cli([scene, "--emit", "ir", "-o", tmp_path / "ir.json"], capsys)
    assert code in (0, 1) and "Traceback" not in err


def test_a_deep_column_with_a_small_sound_speed_starts_outside_the_guard(tmp_path, capsys):
    # 10 m of water: rho/rho0 at the bottom = (1 + 7 g H/c0^2)^(1/7) = 2.09 with c0 = 2 m/s.
    text = seed_with("\\constraint{y}{0, 1.0}", "\\constraint{y}{0, 10}") + "\\soundspeed{2}\n"
    text = text.replace("\\smoothing{0.02}", "\\smoothing{0.1}")
    scene = tmp_path / "deep.mdsl"
    scene.write_text(text)
    code, err = run_cli([scene, "--emit", "ir"], capsys)
    assert code == 1
    # (The speed of sound is also far below 5 sqrt(2 g H), which a warning before it says.)
    assert f"{scene}:24:13: warning: the speed of sound c0 = 2 m/s" in err
    first = next(line for line in err.splitlines() if ": error: " in line)
    assert first.startswith(f"{scene}:24:13: error: the fluid starts outside the solver's "
                            "density guard") and "is 2.09 rho0 (allowed 0.5 to 2)" in first
    suggested = float(re.search(r"a speed of sound of at least ([0-9.]+) m/s", err).group(1))
    # The help's number is right: that sound speed starts within the guard, a little less not.
    scene.write_text(text.replace("\\soundspeed{2}", f"\\soundspeed{{{suggested * 1.01:.4g}}}"))
    assert run_cli([scene, "--emit", "ir", "-o", tmp_path / "ir.json"], capsys)[0] == 0
    scene.write_text(text.replace("\\soundspeed{2}", f"\\soundspeed{{{suggested * 0.98:.4g}}}"))
    assert run_cli([scene, "--emit", "ir"], capsys)[0] == 1


# --- limits --------------------------------------------------------------------------------------

def box_scene(x: float, y: float, h: float, z: float = None, wall_x: float = None) -> str:
    text = ("\\system{big}\n\\region{water}{box}\n"
            f"\\constraint{{x}}{{0, {x}}}\n\\constraint{{y}}{{0, {y}}}\n")
    if z is not None:
        text += f"\\constraint{{z}}{{0, {z}}}\n"
    text += f"\\fluid{{w}}{{water}}\n\\density{{1000}}\n\\smoothing{{{h}}}\n\\soundspeed{{20}}\n"
    if wall_x is not None:
        text += (f"\\region{{far}}{{line}}\n\\constraint{{x}}{{{wall_x}, {wall_x}}}\n"
                 f"\\constraint{{y}}{{0, {y}}}\n\\boundary{{far}}\n")
    return text


def test_particle_counts_are_limited_and_the_limit_can_be_raised(tmp_path, capsys):
    scene = tmp_path / "big.mdsl"
    # 10^10 particles: beyond what the solver can index, whatever the limit.
    scene.write_text(box_scene(1000, 1000, 0.013))
    code, err = run_cli([scene, "--emit", "ir", "--max-particles", "1e11"], capsys)
    assert code == 1 and "more than the solver can index (4 294 967 295)" in err
    # 3.8e7 particles: over the default limit, fine with a larger one.
    scene.write_text(box_scene(80, 80, 0.0169))
    code, err = run_cli([scene, "--emit", "ir"], capsys)
    assert code == 1
    assert f"{scene}:5:1: error: the scene needs 37 8" in err
    assert "more than the limit of 20 000 000 (--max-particles)" in err
    assert "help: raise the limit with --max-particles 38000000 if" in err
    assert "region 'water' defined here" in err
    out = tmp_path / "ir.json"
    code, err = run_cli([scene, "--emit", "ir", "--max-particles", "40000000", "-o", out], capsys)
    assert code == 0, err
    sizes = json.loads(out.read_text())["sizes"]
    assert sizes["fluid_particles"] == math.floor(80 / (0.0169 / 1.3) + 0.5) ** 2   # lround


def test_a_huge_grid_for_few_particles_is_refused_then_warned(tmp_path, capsys):
    # The issue's 3D case: 2 197 particles (13^3) in a domain of about 10^9 cells.
    scene = tmp_path / "grid.mdsl"
    text = box_scene(0.2, 0.2, 0.02, z=0.2) + ("\\region{big}{box}\n\\constraint{x}{-20, 20}\n"
                                               "\\constraint{y}{-20, 20}\n"
                                               "\\constraint{z}{-10, 30}\n\\domain{big}\n")
    text = text.replace("\\smoothing{0.02}", "\\smoothing{0.02}\n\\spacing{0.0153846}")
    scene.write_text(text)
    code, err = run_cli([scene, "--emit", "ir"], capsys)
    assert code == 1
    assert "the neighbour grid needs 1 000 000 000 cells (1 000 x 1 000 x 1 000" in err
    assert "--max-cells" in err and "region 'big' defined here" in err
    code, err = run_cli([scene, "--emit", "ir", "--max-cells", "1e9", "-o", tmp_path / "i"],
                        capsys)
    assert code == 0 and "warning: the neighbour grid has 1 000 000 000 cells for 2 197" in err


def test_a_far_wall_gets_a_warning_at_that_wall(tmp_path, capsys):
    # The issue's wall at x = 10 000: a grid of 10^7 cells for a few thousand particles.
    scene = tmp_path / "far.mdsl"
    scene.write_text(box_scene(0.5, 0.5, 0.02, wall_x=10000))
    code, err = run_cli([scene, "--emit", "ir", "-o", tmp_path / "ir.json"], capsys)
    assert code == 0
    first = err.splitlines()[0]
    assert first.startswith(f"{scene}:12:1: warning: the neighbour grid has")
    assert "wall 'far' reaches 1e+04 m beyond the fluid region 'water'" in err
    assert "region 'far' defined here" in err


def test_the_counts_are_in_the_ir_and_the_header(tmp_path):
    ir = json.loads(mdslc(SEED, "--emit", "ir", check=True).stdout)
    assert ir["sizes"]["fluid_particles"] == 65 * 33   # round(0.5/dx) x round(1/dx), dx = h/1.3
    cpp = pipeline.compile_to_cpp(SEED.read_text(), "s.mdsl")[0]
    assert "//   particles: 2 145 fluid + 402 wall (3 layers)" in cpp


# --- precision ---------------------------------------------------------------------------------

def test_float_refuses_what_only_double_holds(tmp_path, capsys):
    # A 3D scene at 10 nm: the kernel gradient factor 105/(16 pi h^5) = 2e40 > FLT_MAX.
    scene = tmp_path / "micro.mdsl"
    scene.write_text(box_scene(2e-7, 2e-7, 1e-8, z=2e-7))
    assert run_cli([scene, "--emit", "ir", "-o", tmp_path / "d.json"], capsys)[0] == 0
    code, err = run_cli([scene, "--emit", "ir", "--precision", "float"], capsys)
    assert code == 1 and "too large for float" in err and "use --precision double" in err


# --- the edge of acceptance compiles -----------------------------------------------------------

def _scaled(h: float) -> str:
    """A scene whose only extreme numbers are h, its lengths and its times (particle and step
    counts fixed): the kernel's constants, ~h^-4, are what overflow first."""
    return box_scene(20 * h, 20 * h, h) + f"\\endtime{{{100 * h!r}}}\n"


def _smallest_accepted_h(precision: str) -> float:
    lo, hi = -400.0, 0.0                     # log10 h: refused at lo, accepted at hi
    for _ in range(60):
        mid = (lo + hi) / 2
        ok = compile_or_refuse(_scaled(10 ** mid), Limits(precision=precision)) is not None
        lo, hi = (lo, mid) if ok else (mid, hi)
    return 10 ** hi


def _syntax_check(cpp: str, tmp_path: Path, name: str, *flags: str) -> subprocess.CompletedProcess:
    from mdsl.backend import build
    toolchain = build.find_toolchain(openmp=False)
    source = tmp_path / f"{name}.cpp"
    source.write_text(cpp)
    return subprocess.run(build.split_words(toolchain.cxx, "CXX") + list(toolchain.compile_flags)
                          + list(flags) + ["-fsyntax-only", str(source)],
                          capture_output=True, text=True)


@pytest.mark.parametrize("precision", ["double", "float"])
def test_the_smallest_accepted_smoothing_length_compiles_and_the_next_does_not(
        precision, tmp_path, monkeypatch):
    if shutil.which(os.environ.get("CXX", "g++")) is None:
        pytest.skip("no C++ compiler")
    flags = ("-DMDSL_REAL=float",) if precision == "float" else ()
    h = _smallest_accepted_h(precision)
    cpp, _ = compile_or_refuse(_scaled(h), Limits(precision=precision))
    ok = _syntax_check(cpp, tmp_path, "edge", *flags)
    assert ok.returncode == 0, ok.stderr[-3000:]
    # A little smaller, mdslc refuses; with its check switched off, g++ refuses the code too:
    # the check is as strict as the compiler, no stricter by more than the step.
    smaller = h / 1.5
    assert compile_or_refuse(_scaled(smaller), Limits(precision=precision)) is None
    monkeypatch.setattr(quantities, "check", lambda *a, **k: None)
    cpp, _ = pipeline.compile_to_cpp(_scaled(smaller), "t.mdsl", limits=Limits(precision=precision))
    bad = _syntax_check(cpp, tmp_path, "beyond", *flags)
    assert bad.returncode != 0 and "constant" in bad.stderr


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("kernel", [m.name for m in REGISTRY.family("kernel")
                                    if m.name != REGISTRY.defaults["kernel"]])
def test_the_smallest_accepted_smoothing_length_compiles_with_every_kernel(kernel, precision, tmp_path):
    """Each kernel's `runtime` entries (models/kernels.py) mirror its constructor: at the smallest
    h mdslc accepts the solver compiles, in the precision it was checked for, and h/1.5 is
    refused. (g++ need not refuse h/1.5 too: for the quintic spline and the Mueller set what binds
    first is a value computed at run time, the pair acceleration 120 sigma/h^2 ... and the Spiky
    F at its floor, which would overflow in the pair loop, not in constexpr.)"""
    if shutil.which(os.environ.get("CXX", "g++")) is None:
        pytest.skip("no C++ compiler")
    scaled = lambda h: _scaled(h) + f"\\kernel{{{kernel}}}\n"   # noqa: E731
    limits = Limits(precision=precision)
    lo, hi = -400.0, 0.0
    for _ in range(60):
        mid = (lo + hi) / 2
        ok = compile_or_refuse(scaled(10 ** mid), limits) is not None
        lo, hi = (lo, mid) if ok else (mid, hi)
    h = 10 ** hi
    cpp, _ = compile_or_refuse(scaled(h), limits)
    assert f"kernel model '{kernel}'" in cpp
    flags = ("-DMDSL_REAL=float",) if precision == "float" else ()
    ok = _syntax_check(cpp, tmp_path, "edge", *flags)
    assert ok.returncode == 0, ok.stderr[-3000:]
    assert compile_or_refuse(scaled(h / 1.5), limits) is None
