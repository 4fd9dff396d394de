"""The hashed cell index (mdslc --cell-index hashed, include/mdsl/neighbour_grid.hpp) gives the same
run as the dense grid, to the last bit: the same sorted order and the same neighbours in the same
order (tests/cpp/test_hashed_grid.cpp checks the grid itself). And the rule that picks between
them (quantities.hashed_cell_index) takes the hashed one only for sparse domains."""
from __future__ import annotations

from pathlib import Path

import pytest

from mdsl import pipeline

from conftest import EXAMPLES, SCENES, Solver, mdslc

CASES = [
    (EXAMPLES / "seed_dam_break.mdsl", "0.01", "vx,vy,p"),           # 2D, walls
    (EXAMPLES / "validation" / "poiseuille.mdsl", "0.005", "vx,vy"),  # 2D, periodic along x
    (SCENES / "column_3d.mdsl", "0.01", "vx,vy,vz,p"),               # 3D, box tank
]


@pytest.fixture(scope="module")
def solvers(tmp_path_factory):
    out = tmp_path_factory.mktemp("cell_index")
    built = {}

    def build(scene: Path, index: str) -> Solver:
        key = (scene, index)
        if key not in built:
            exe = out / f"{scene.stem}_{index}"
            mdslc(scene, "--emit", "exe", "--cell-index", index, "-o", exe, check=True)
            built[key] = Solver(exe)
        return built[key]

    return build


@pytest.mark.parametrize("scene, t_end, fields", CASES, ids=[c[0].stem for c in CASES])
def test_hashed_and_dense_runs_are_identical(solvers, tmp_path, scene, t_end, fields):
    runs = {}
    for index in ("dense", "hashed"):
        for threads in ("1", "2"):
            d = tmp_path / f"{index}{threads}"
            d.mkdir()
            _, stats = solvers(scene, index).run_with_stats(
                d, "--t-end", t_end, "--every", t_end, "--out", "", "--csv", "run.csv",
                "--csv-fields", fields, "--threads", threads)
            assert stats["status"] == "ok" and stats["steps"] > 10
            runs[index, threads] = (d / "run.csv").read_bytes()
    reference = runs["dense", "1"]
    assert len(reference.splitlines()) > 100
    for key, text in runs.items():
        assert text == reference, key


def test_cell_index_rule_and_option():
    """Dense for the examples (a box a few times the water's size), hashed for a domain far larger
    than the particles; --cell-index overrides the rule; the code names CellIndex only when
    hashed."""
    dam = (EXAMPLES / "dam_break.mdsl").read_text()
    cpp, _ = pipeline.compile_to_cpp(dam, "dam_break.mdsl")
    assert "CellIndex" not in cpp
    cpp, _ = pipeline.compile_to_cpp(dam, "dam_break.mdsl", cell_index="hashed")
    assert "mdsl::CellIndex::hashed" in cpp
    # The same water in a domain 10 000x the tank's area: 106 cells per particle.
    sparse = dam + ("\n\\region{big}{rectangle}\n\\constraint{x}{-1, 41}\n\\constraint{y}{-1, 41}\n"
                    "\\domain{big}\n")
    cpp, compiled = pipeline.compile_to_cpp(sparse, "sparse.mdsl")
    assert "mdsl::CellIndex::hashed" in cpp
    # The sparse-domain warning stays (a domain that large may be a typo), without the slowness.
    warning = next(d.message for d in compiled.warnings if "neighbour grid has" in d.message)
    assert "hashed cell index" in warning and "slower" not in warning
    cpp, _ = pipeline.compile_to_cpp(sparse, "sparse.mdsl", cell_index="dense")
    assert "CellIndex" not in cpp
    with pytest.raises(ValueError):
        pipeline.compile_to_cpp(dam, "dam_break.mdsl", cell_index="sparse")
