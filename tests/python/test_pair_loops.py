"""The SIMD pair loop (include/mdsl/lanes.hpp, templates/stages/rates_lanes.j2) against the scalar
one: the same solver built with -DMDSL_PAIRS=0 (scalar), 2 (double lanes) and 1 (float lanes, the
default) runs the same steps to the same state, to round-off in double and to float precision in
float; and mdslc gives a scene lanes only where every chosen model has a lane form."""
from __future__ import annotations

import csv
from pathlib import Path

import pytest

from mdsl import pipeline
from mdsl.backend import codegen

from conftest import EXAMPLES, SCENES, Solver, mdslc

CASES = [
    (EXAMPLES / "seed_dam_break.mdsl", "0.05", "vx,vy", (0, 2, 1)),   # 2D, three walls
    (SCENES / "column_3d.mdsl", "0.05", "vx,vy,vz", (0, 1)),         # 3D, a box tank
]


def _final_state(path: Path):
    rows = list(csv.reader(path.open()))
    header, body = rows[0], rows[1:]
    last = body[-1][0]
    return header, {r[1]: [float(v) for v in r[2:]] for r in body if r[0] == last}


@pytest.mark.parametrize("scene, t_end, fields, loops", CASES, ids=[c[0].stem for c in CASES])
def test_simd_and_scalar_builds_agree(tmp_path_factory, scene, t_end, fields, loops):
    out = tmp_path_factory.mktemp("pair_loops")
    runs = {}
    for loop in loops:
        exe = out / f"{scene.stem}_{loop}"
        mdslc(scene, "--emit", "exe", "--cxxflags", f"-DMDSL_PAIRS={loop}", "-o", exe, check=True)
        d = out / f"run{loop}"
        d.mkdir()
        _, stats = Solver(exe).run_with_stats(d, "--t-end", t_end, "--every", t_end, "--out", "",
                                              "--csv", "run.csv", "--csv-fields", fields, "--threads", "2")
        assert stats["status"] == "ok" and stats["steps"] > 100
        runs[loop] = (stats, *_final_state(d / "run.csv"))
    stats0, header, scalar = runs[0]
    n_pos = header.index("rho") - 2          # x, y (, z) after t and id
    assert len(scalar) > 500
    for loop in loops[1:]:
        stats, _, other = runs[loop]
        assert stats["steps"] == stats0["steps"]          # the same time steps
        assert stats["mass_final"] == stats0["mass_final"]
        assert other.keys() == scalar.keys()
        dpos = max(abs(a - b) for k in scalar for a, b in zip(scalar[k][:n_pos], other[k][:n_pos]))
        dvel = max(abs(a - b) for k in scalar for a, b in zip(scalar[k][n_pos + 1:], other[k][n_pos + 1:]))
        speed = stats0["max_speed"]
        if loop == 2:
            # Double lanes: only the order of the sums differs (the CSV keeps 9-10 digits).
            assert dpos <= 1e-9 and dvel <= 1e-9 * max(speed, 1.0)
            assert stats["max_speed"] == pytest.approx(speed, rel=1e-12)
        else:
            # Float lanes on cell-relative positions: float's 1e-7 of the pairs' values, not of
            # the domain (positions in float would be 100x worse here).
            assert dpos <= 2e-8 and dvel <= 1e-6 * max(speed, 1.0)
            assert stats["max_speed"] == pytest.approx(speed, rel=1e-6)
            assert dpos > 0   # it did run in float


def test_pair_loop_choice_and_option(tmp_path):
    dam = (EXAMPLES / "dam_break.mdsl").read_text()
    cpp, _ = pipeline.compile_to_cpp(dam, "dam_break.mdsl")
    assert "#define MDSL_PAIRS 1" in cpp and "mdsl::sweep_lanes<dim, Lane>" in cpp
    assert "// Pair loop: SIMD lanes in float" in cpp
    cpp, _ = pipeline.compile_to_cpp(dam, "dam_break.mdsl", pairs="double")
    assert "#define MDSL_PAIRS 2" in cpp
    cpp, _ = pipeline.compile_to_cpp(dam, "dam_break.mdsl", pairs="scalar")
    assert "sweep_lanes" not in cpp and "lanes.hpp" not in cpp and "// Pair loop: scalar (mdslc --pairs scalar)" in cpp
    with pytest.raises(ValueError):
        pipeline.compile_to_cpp(dam, "dam_break.mdsl", pairs="half")
    # A model without a lane form keeps the scene scalar, and the header says which.
    spline = dam.replace("\\fluid{water}", "\\kernel{cubic_spline}\n\\fluid{water}", 1)
    assert spline != dam
    cpp, _ = pipeline.compile_to_cpp(spline, "spline.mdsl")
    assert "sweep_lanes" not in cpp
    assert "// Pair loop: scalar (kernel cubic_spline has no SIMD lane form yet)" in cpp
    # The command line.
    result = mdslc(EXAMPLES / "dam_break.mdsl", "--pairs", "scalar", "-o", tmp_path / "s.cpp", check=True)
    assert result.returncode == 0 and "sweep_lanes" not in (tmp_path / "s.cpp").read_text()
    bad = mdslc(EXAMPLES / "dam_break.mdsl", "--pairs", "half", "-o", tmp_path / "h.cpp")
    assert bad.returncode != 0 and "--pairs" in bad.stderr and "Traceback" not in bad.stderr


def test_every_model_with_a_lane_form_is_written_for_lanes():
    """The registry's `lanes` flag against the headers: a model that says it has a lane form has
    its pair terms templated on the pair's value type (or has no pair term at all)."""
    from mdsl.models import REGISTRY
    include = Path(codegen.__file__).resolve().parents[2] / "include"
    for m in REGISTRY.models:
        if not m.lanes:
            continue
        header = (include / m.header).read_text()
        terms = [p for p in m.pieces if p.role in ("fluid_density", "wall_density", "fluid_force")]
        if terms:
            assert "Pair<Dim, T>" in header or "Pair<D, T>" in header, m.name
        if m.family == "kernel":
            assert "KernelOfLanes" in header, m.name   # W, F, L of a real and of a lane vector
