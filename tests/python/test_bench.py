"""The benchmark harness (bench/speed.py): its counts and measures on a tiny case (no PySPH, no
timing asserted). Speed itself is never asserted: only that the harness computes what it says."""
from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]


def _load(name):
    spec = importlib.util.spec_from_file_location(f"bench_{name}", REPO / "bench" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


speed = _load("speed")


def brute_pairs(a, b, radius, same):
    d2 = ((a[:, None, :] - b[None, :, :]) ** 2).sum(axis=2)
    inside = d2 < radius * radius
    if same:
        np.fill_diagonal(inside, False)
    return int(inside.sum())


@pytest.mark.parametrize("dim", [2, 3])
def test_pair_count_matches_brute_force(dim):
    rng = np.random.default_rng(7 + dim)
    # a lattice (pairs exactly at the lattice distances test the strict '<') and random points
    side = 9 if dim == 2 else 5
    grid = np.stack(np.meshgrid(*[np.arange(side) * 0.1] * dim, indexing="ij"), -1).reshape(-1, dim)
    pts = rng.uniform(-0.3, 1.1, size=(400, dim))
    for a, b, same in ((grid, grid, True), (pts, pts, True), (pts, grid, False), (grid, pts, False)):
        for radius in (0.1, 0.2001, 0.37):
            # a small chunk forces the chunked expansion to split rows across chunks
            assert speed.count_pairs(a, b, radius, same, chunk=97) == brute_pairs(a, b, radius, same)
    # just under the lattice spacing, a lattice has no pairs at all
    assert speed.count_pairs(grid, grid, 0.0999, True) == 0


def test_scene_text_scales_spacing_and_smoothing(tmp_path):
    text = speed.scene_text(speed.DAM_2D, 0.05, "tiny")
    assert "\\spacing{0.05}" in text and "\\smoothing{0.065}" in text and "\\system{tiny}" in text
    assert "\\spacing{0.0125}" not in text
    bad = tmp_path / "no_spacing.mdsl"
    bad.write_text("\\system{x}\n\\smoothing{0.1}\n")
    with pytest.raises(ValueError, match="spacing"):
        speed.scene_text(bad, 0.1, "x")


def test_tiny_case_measures_are_consistent(tmp_path):
    """One tiny 2D dam break through the harness: the steps asked for are the steps run
    (--max-steps), particle-steps/s is N x steps / wall from the stats, the pairs per step are
    2 FF + 3 FW of a brute-force count on its start snapshot, and the memory is per particle."""
    dx = 0.1
    exe = tmp_path / "tiny"
    build_s = speed.build(speed.scene_text(speed.DAM_2D, dx, "tiny"), exe)
    assert build_s > 0
    rc, text, _ = speed.run_child([str(exe), "--threads", "1", "--max-steps", "1", "--quiet", "--out",
                                   str(tmp_path / "start")], cwd=tmp_path)
    assert rc == 0, text
    fluid, walls, dim = speed.read_snapshot(tmp_path / "start" / "tiny_00000.h5")
    assert dim == 2 and len(fluid) == 10 * 20  # 1 m x 2 m at dx = 0.1
    support = speed.KERNEL_SUPPORT * speed.HDX * dx
    pairs = speed.pair_counts(fluid, walls, support)
    ff, fw = brute_pairs(fluid, fluid, support, True), brute_pairs(fluid, walls, support, False)
    assert (pairs["ff_ordered"], pairs["fw"]) == (ff, fw)
    assert pairs["ww_ordered"] == brute_pairs(walls, walls, support, True)
    assert pairs["per_step"] == 2 * ff + 3 * fw
    # an interior fluid particle at h = 1.3 dx, support 2.6 dx, has 20 lattice neighbours
    assert ff / len(fluid) < 20 < (ff + fw) / len(fluid) + 6

    r = speed.run_mdsl(exe, 1, 17, tmp_path, pairs)
    stats = json.loads((tmp_path / "tiny.t1.json").read_text())
    assert stats["steps"] == r["steps"] == 17
    n = len(fluid) + len(walls)
    assert r["n"] == n
    assert r["particle_steps_per_s"] == pytest.approx(n * 17 / stats["wall_s"], rel=1e-9)
    assert r["ns_per_particle_step"] == pytest.approx(1e9 / r["particle_steps_per_s"], rel=1e-9)
    assert r["pairs_per_s"] == pytest.approx((2 * ff + 3 * fw) * 17 / stats["wall_s"], rel=1e-12)
    assert 0 < stats["t_end"] < 0.01  # stopped by --max-steps long before the scene's end time
    assert r["wall_s_per_sim_s"] == pytest.approx(stats["wall_s"] / stats["t_end"])
    assert r["bytes_per_particle"] == pytest.approx(r["peak_rss_bytes"] / n)
    # The peak RSS is the solver's, not the harness's: with 300 MB held here, a solver of a few
    # hundred particles still reports tens of MB (started straight from this process, Linux
    # would hand it this process's high-water mark through vfork + exec).
    held = np.ones(300 * 2**20 // 8)
    again = speed.run_mdsl(exe, 1, 3, tmp_path, pairs)
    assert held.sum() > 0
    assert 2**20 < r["peak_rss_bytes"] < 100 * 2**20
    assert 2**20 < again["peak_rss_bytes"] < 100 * 2**20


def test_pysph_line_parsing_and_ratio_inputs():
    info = {"example": "dam_break_2d", "counts": {"fluid": 1000, "boundary": 500}, "n": 1500, "n_fluid": 1000,
            "dx": 0.03, "hdx": 1.3, "h_fluid": 0.039, "m_fluid": 0.9, "steps_done": 11, "steps_timed": 10,
            "wall_s": 0.5, "t_reached": 0.001, "integrator": "PECIntegrator", "kernel": "WendlandQuintic"}
    text = "Using h = 0.039\nsome log\nPYSPH_BENCH " + json.dumps(info) + "\n"
    parsed = speed.parse_pysph(text)
    m = speed.pysph_metrics(parsed, 2, 100 * 2**20)
    assert m["particle_steps_per_s"] == pytest.approx(1500 * 10 / 0.5)
    assert m["bytes_per_particle"] == pytest.approx(100 * 2**20 / 1500)
    with pytest.raises(RuntimeError, match="PYSPH_BENCH"):
        speed.parse_pysph("Traceback ...\n")
