"""Golden tests of the generated C++: the same scene must give the same bytes.

On a mismatch the test prints a unified diff. After an intended change of the templates or the
passes, update the golden files with

    MDSL_UPDATE_GOLDEN=1 .venv/bin/python -m pytest tests/python/test_golden.py

and review the diff of tests/golden/ before committing it.
"""
from __future__ import annotations

import difflib
import os
import re
import subprocess
import sys

import pytest

from mdsl.frontend import check as _check
from mdsl import pipeline

from conftest import REPO

GOLDEN = REPO / "tests" / "golden"
CASES = {
    "seed_dam_break": "examples/seed_dam_break.mdsl",   # 2D, viscous (the seed's \viscosity)
    "dam_break": "examples/dam_break.mdsl",             # 2D, inviscid, closed tank
    "column_3d": "tests/scenes/column_3d.mdsl",         # 3D, viscous, flat walls
}


def generate(relative: str) -> str:
    cpp, _ = pipeline.compile_to_cpp((REPO / relative).read_text(), relative)
    return cpp


@pytest.mark.parametrize("name", sorted(CASES))
def test_generated_cpp_matches_golden(name):
    actual = generate(CASES[name])
    golden = GOLDEN / f"{name}.cpp"
    if os.environ.get("MDSL_UPDATE_GOLDEN") == "1":
        golden.write_text(actual)
        pytest.skip(f"updated {golden.relative_to(REPO)}")
    assert golden.exists(), f"no golden file {golden}; run with MDSL_UPDATE_GOLDEN=1 to create it"
    expected = golden.read_text()
    if actual != expected:
        diff = "".join(difflib.unified_diff(expected.splitlines(True), actual.splitlines(True),
                                            f"golden/{name}.cpp", f"generated/{name}.cpp"))
        pytest.fail(f"generated C++ differs from the golden file:\n{diff}")


# Generation in a fresh interpreter per hash seed: a set or dict iterated in hash order would
# give different bytes in different processes, which two calls in one process cannot show.
_GENERATE = ("import sys; from mdsl import pipeline; p = sys.argv[1]; "
             "cpp, c = pipeline.compile_to_cpp(open(p).read(), p); "
             "sys.stdout.buffer.write(cpp.encode() + c.program.to_json().encode())")
DETERMINISM_SCENES = ["examples/seed_dam_break.mdsl", "examples/dam_break.mdsl",
                      "tests/scenes/column_3d.mdsl", "tests/scenes/walls_2d.mdsl"]


def _in_fresh_process(code: str, seed: str, *args: str) -> bytes:
    env = dict(os.environ, PYTHONHASHSEED=seed)
    return subprocess.run([sys.executable, "-c", code, *args], env=env, cwd=REPO,
                          capture_output=True, check=True).stdout


@pytest.mark.parametrize("scene", DETERMINISM_SCENES)
def test_generation_is_deterministic_across_processes(scene):
    outputs = {seed: _in_fresh_process(_GENERATE, seed, scene) for seed in ("0", "1", "4242")}
    assert len(set(outputs.values())) == 1, f"{scene}: output depends on the hash seed"
    assert outputs["0"].startswith(b"// ====")


def test_the_determinism_check_sees_hash_order():
    """The harness can fail: iterating a set of strings does depend on the seed."""
    code = "print(list({'continuity', 'gravity', 'density_diffusion', 'alpha', 'mu', 'h'}))"
    assert len({_in_fresh_process(code, seed) for seed in ("0", "1", "4242")}) > 1


# --- the comments of the constants ----------------------------------------------------------

ALL_DEFAULTS = r"""
\system{still}
\region{pool}{rectangle}
\constraint{x}{0, 1}
\constraint{y}{0, 0.5}
\fluid{water}{pool}
\density{1000}
\smoothing{0.02}
\soundspeed{20}
\parameter{g}{9.81}
"""
_DECL = re.compile(r"^constexpr (?:real|int|std::array<real, dim>) (\w+) = (.*?);  // (.*)$")


def _constant_comments(text: str, file: str):
    cpp, _ = pipeline.compile_to_cpp(text, file)
    found = [_DECL.match(line).groups() for line in cpp.splitlines() if _DECL.match(line)]
    assert len(found) >= 20
    return found


@pytest.mark.parametrize("scene", ["all_defaults"] + sorted(CASES))
def test_no_comment_of_a_constant_is_a_tautology(scene):
    """Every constant's comment says something true: the command and line it was written on
    (and that line holds it), or which default it is and the command that would set it, or
    how it is derived. '// default: default' was the bug."""
    if scene == "all_defaults":
        text, file = ALL_DEFAULTS, "defaults.mdsl"
    else:
        text, file = (REPO / CASES[scene]).read_text(), CASES[scene]
    lines = text.split("\n")
    for name, value, comment in _constant_comments(text, file):
        words = re.findall(r"[A-Za-z_]+", comment.lower())
        # 'default: default', 'h h': a word said twice with nothing but a colon or space between.
        assert not re.search(r"\b(\w+)\b[\s:]+\1\b", comment, re.ASCII | re.I), (name, comment)
        assert set(words) - {name.lower(), "default", "derived", "the", "of"}, (name, comment)
        written = re.fullmatch(r"(\\\w+(?:\{[^}]*\})+) \(line (\d+)\)", comment)
        default = re.fullmatch(r"default (.+) \(no \\(\w+)(?:\{(\w+)\})?\)", comment)
        if written:
            assert written.group(1) in lines[int(written.group(2)) - 1], (name, comment)
        elif default:
            what, command, parameter = default.groups()
            assert command in _check._COMMANDS, comment
            if parameter:
                assert _check._parameter_rule(parameter) is not None, comment
            if re.fullmatch(r"[0-9.e+-]+", what):
                assert float(what) == float(value), (name, comment)
        else:
            assert "default" not in words[:1], (name, comment)
            assert len(words) >= 2, (name, comment)


def test_model_no_more_than_the_scene_needs():
    viscous, inviscid, three_d = (generate(CASES[k]) for k in ("seed_dam_break", "dam_break", "column_3d"))
    # Viscosity code only where the scene has \viscosity.
    assert "laminar_viscosity" in viscous and "Viscosity_Morris1997" in viscous
    assert "laminar_viscosity" not in inviscid and "Viscosity_Morris1997" not in inviscid
    # 2D code for a 2D scene: every loop and pair context is instantiated for the scene's dim.
    assert "constexpr int dim = 2;" in inviscid and "constexpr int dim = 3;" in three_d
    assert "mdsl::Pair<dim>" in inviscid and "std::array<real, 3>" not in inviscid
    # Scene numbers are folded in as constexpr.
    assert "constexpr real h = 0.02;" in viscous
    assert "constexpr real rho0 = 1000.0;" in viscous


def test_header_names_scene_and_template():
    cpp = generate(CASES["seed_dam_break"])
    head = "\n".join(cpp.splitlines()[:8])
    assert "examples/seed_dam_break.mdsl" in head and "solver.cpp.j2" in head
    assert "Do NOT modify by hand" in head


def test_kernel_choice_reaches_the_code():
    text = (REPO / CASES["seed_dam_break"]).read_text()
    cubic, _ = pipeline.compile_to_cpp(text + "\\kernel{cubic_spline}\n", "s.mdsl")
    assert "constexpr mdsl::CubicSpline<dim> kernel{h};" in cubic
    assert "Kernel_MonaghanLattanzio1985.hpp" in cubic and "Wendland" not in cubic
    wendland = generate(CASES["seed_dam_break"])
    assert "constexpr mdsl::WendlandC2<dim> kernel{h};" in wendland


def test_pair_loop_calls_the_tested_mu():
    """tests/cpp/test_models.cpp checks PairApproachMonaghan1992::mu; that test means something only
    if the generated pair loop calls that function rather than a copy of its formula, with and
    without artificial viscosity (the time step needs mu_ij either way)."""
    text = (REPO / CASES["seed_dam_break"]).read_text()
    without_av, _ = pipeline.compile_to_cpp(text + "\\parameter{alpha}{0}\n", "s.mdsl")
    for cpp in (generate(CASES["dam_break"]), generate(CASES["column_3d"]), without_av):
        assert "p.mu = pair_approach.mu(p.vdotr, r2);" in cpp
        assert "constexpr mdsl::PairApproachMonaghan1992 pair_approach{h, eta2};" in cpp
        assert "/ (r2 + eta2)" not in cpp  # no inline copy of the formula
    # The artificial viscosity reads p.mu (ArtificialViscosity_Monaghan1992.hpp: pi(p.mu, ...)).
    assert "artificial_viscosity.pair(p, s);" in generate(CASES["dam_break"])
    assert "artificial_viscosity" not in without_av
