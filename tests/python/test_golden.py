"""Golden tests of the generated C++: the same scene must give the same bytes.

On a mismatch the test prints a unified diff. After an intended change of the templates or the
passes, update the golden files with

    MDSL_UPDATE_GOLDEN=1 .venv/bin/python -m pytest tests/python/test_golden.py

and review the diff of tests/golden/ before committing it.
"""
from __future__ import annotations

import difflib
import os

import pytest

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


def test_generation_is_deterministic():
    assert generate(CASES["dam_break"]) == generate(CASES["dam_break"])


def test_model_no_more_than_the_scene_needs():
    viscous, inviscid, three_d = (generate(CASES[k]) for k in ("seed_dam_break", "dam_break", "column_3d"))
    # Viscosity code only where the scene has \viscosity.
    assert "laminar_viscosity" in viscous and "Viscosity_Morris1997" in viscous
    assert "laminar_viscosity" not in inviscid and "Viscosity_Morris1997" not in inviscid
    # 2D code for a 2D scene: no z coordinate anywhere in the loops.
    assert "constexpr int dim = 2;" in inviscid and "const real zi" not in inviscid
    assert "constexpr int dim = 3;" in three_d and "const real zi" in three_d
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
        assert "const real mu_ij = pair_approach.mu(vdotr, r2);" in cpp
        assert "constexpr mdsl::PairApproachMonaghan1992 pair_approach{h, eta2};" in cpp
        assert "/ (r2 + eta2)" not in cpp  # no inline copy of the formula
    assert "artificial_viscosity.pi(mu_ij" in generate(CASES["dam_break"])
    assert "artificial_viscosity" not in without_av
