"""End to end: scene -> mdslc --emit exe -> run -> outputs checked against physics.

Tolerances are stated next to each check with the reason for them. These tests build real solvers
(a few seconds each) and run them for short simulated times.
"""
from __future__ import annotations

import csv
import json
import math
import re
from pathlib import Path

import h5py
import numpy as np
import pytest

from conftest import EXAMPLES, SCENES

G = 9.81


def read_csv(path: Path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    data = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
    return data


def at_time(data, t):
    m = np.isclose(data["t"], t, atol=1e-9)
    assert m.any(), f"no rows at t = {t}; times: {sorted(set(data['t']))}"
    return {k: v[m] for k, v in data.items()}


# --- the seed's dam break -------------------------------------------------------------------------

@pytest.fixture(scope="module")
def seed_run(build_solver, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("seed")
    solver = build_solver(EXAMPLES / "seed_dam_break.mdsl")
    _, stats = solver.run_with_stats(tmp, "--t-end", "0.1", "--every", "0.05", "--out", "out",
                                     "--csv", "run.csv", "--csv-fields", "vx,vy,p")
    return tmp, stats, read_csv(tmp / "run.csv")


def test_seed_run_finishes_and_counts_mass(seed_run):
    _, stats, _ = seed_run
    assert stats["status"] == "ok"
    assert stats["t_end"] == pytest.approx(0.1, abs=1e-12)
    assert stats["n_fluid"] > 2000 and stats["n_boundary"] > 300
    # Fluid mass is carried by particles of fixed mass: what is in the domain plus what left it
    # must be what there was, to round-off.
    assert stats["mass_final"] + stats["mass_removed"] == pytest.approx(stats["mass_initial"], rel=1e-12)
    assert stats["mass_initial"] == pytest.approx(1000 * 0.5 * 1.0, rel=0.05)  # rho0 * column area


def test_seed_run_stays_finite(seed_run):
    _, _, data = seed_run
    for key in ("x", "y", "rho", "vx", "vy", "p"):
        assert np.all(np.isfinite(data[key])), key
    # Weakly compressible: density within a few percent of rho0 (c0 = 10 x the flow speed scale).
    assert np.all(np.abs(data["rho"] / 1000 - 1) < 0.03)


def test_seed_column_top_falls_no_faster_than_free_fall(seed_run):
    _, _, data = seed_run
    start, end = at_time(data, 0.0), at_time(data, 0.1)
    top_ids = start["id"][start["y"] > start["y"].max() - 1e-9]
    top_now = end["y"][np.isin(end["id"], top_ids)]
    drop = start["y"].max() - top_now.min()
    free_fall = 0.5 * G * 0.1 ** 2
    dx = 0.02 / 1.3
    # Nothing falls faster than free fall (numerical slack: a tenth of a particle spacing)...
    assert drop <= free_fall + 0.1 * dx
    # ...and the top of this tall, open column does fall, nearly freely at first (its pressure
    # field decays over a column width). Gravity divided by density would leave it standing.
    assert drop >= 0.5 * free_fall


def test_seed_front_moves_outward_no_faster_than_ritter(seed_run):
    _, _, data = seed_run
    start, end = at_time(data, 0.0), at_time(data, 0.1)
    advance = end["x"].max() - start["x"].max()
    # The dam-break front cannot outrun Ritter's shallow-water front speed 2 sqrt(g H).
    assert advance <= 2 * math.sqrt(G * 1.0) * 0.1
    # It does move: at least a few particle spacings in 0.1 s.
    assert advance >= 3 * (0.02 / 1.3)


def xdmf_steps(folder: Path, file: str, kind: str = "fluid"):
    """The snapshot pieces an XDMF file of the solver stands for, following its XIncludes."""
    text = (folder / file).read_text()
    refs = re.findall(r'<xi:include href="([^"]+)" xpointer="xpointer\(/Xdmf/Domain/Grid\[@Name=\'%s\'\]/\*\)"/>'
                      % kind, text)
    if not refs:
        return [file]
    return [step for ref in refs for step in xdmf_steps(folder, ref, kind)]


def test_seed_snapshots_readable(seed_run):
    tmp, stats, _ = seed_run
    out = tmp / "out"
    files = sorted(out.glob("dam_break_*.h5"))
    assert len(files) == 3 == stats["outputs"]  # t = 0, 0.05, 0.1
    pieces = [f.with_suffix(".xmf").name for f in files]
    assert xdmf_steps(out, "dam_break.xdmf", "fluid") == pieces
    assert xdmf_steps(out, "dam_break.xdmf", "walls") == pieces
    for f, t in zip(files, (0.0, 0.05, 0.1)):
        with h5py.File(f) as h:
            assert h.attrs["time"] == t and h.attrs["dim"] == 2
            fluid, walls = h["fluid"], h["walls"]
            # Each kind in its own group, in id order, with one vertex cell per particle.
            for g, kind in ((fluid, 0), (walls, 1)):
                n = g["id"].shape[0]
                assert np.all(g["kind"][:] == kind)
                assert np.all(np.diff(g["id"][:].astype(np.int64)) > 0)
                assert np.array_equal(g["connectivity"][:], np.arange(n))
                assert g["position"].shape == (n, 3) and g["velocity"].shape == (n, 3)
                assert g["density"].shape == (n,) and g["pressure"].shape == (n,)
                assert np.all(g["position"][:, 2] == 0)  # 2D scene
            assert walls["id"].shape[0] == stats["n_boundary"]
            assert fluid["id"].shape[0] + walls["id"].shape[0] == (
                stats["n_fluid"] + stats["n_boundary"] - stats["n_removed"])
            # Walls do not move; the fluid does, from rest.
            assert np.all(walls["velocity"][:] == 0)
            if t > 0:
                assert np.abs(fluid["velocity"][:]).max() > 0


def test_output_times_are_the_scheduled_ones(build_solver, tmp_path):
    """every = 0.003: the 3rd output is at 0.009, not 3 x 0.003 = 0.009000000000000001, in the
    .h5 attribute, the XDMF and the CSV alike, and the simulation clock lands on it."""
    solver = build_solver(EXAMPLES / "seed_dam_break.mdsl")
    solver.run_with_stats(tmp_path, "--t-end", "0.012", "--every", "0.003", "--out", "out",
                          "--csv", "run.csv")
    meant = [0.0, 0.003, 0.006, 0.009, 0.012]
    assert 3 * 0.003 != 0.009  # the check below would not see the old noise otherwise
    files = sorted((tmp_path / "out").glob("dam_break_*.h5"))
    times = []
    for f in files:
        with h5py.File(f) as h:
            times.append(float(h.attrs["time"]))
    assert times == meant
    xml_times = re.findall(r'<Time Value="([^"]+)"/>', "".join(
        (tmp_path / "out" / p).read_text() for p in xdmf_steps(tmp_path / "out", "dam_break.xdmf")))
    assert [float(t) for t in xml_times] == [t for t in meant for _ in ("fluid", "walls")]
    with open(tmp_path / "run.csv") as f:
        csv_times = sorted({float(row["t"]) for row in csv.DictReader(f)})
    assert csv_times == meant


def test_a_new_run_clears_the_leftovers_of_earlier_ones(build_solver, tmp_path):
    """A run killed while writing leaves *.tmp files, and a longer earlier run more snapshots:
    the next run into the same folder removes them (our file names only) and indexes its own."""
    out = tmp_path / "out"
    out.mkdir()
    leftovers = ["dam_break_00002.h5.tmp", "dam_break.xdmf.tmp", "dam_break_00007.xmf.tmp",
                 "dam_break_00040.h5", "dam_break_00040.xmf", "dam_break_00030-00039.xmf"]
    kept = ["notes.txt", "other_00001.h5.tmp", "dam_break_00001.h5.orig"]
    for name in leftovers + kept:
        (out / name).write_text("x")
    solver = build_solver(EXAMPLES / "seed_dam_break.mdsl")
    solver.run_with_stats(tmp_path, "--t-end", "0.004", "--every", "0.002", "--out", "out")
    for name in leftovers:
        assert not (out / name).exists(), name
    for name in kept:
        assert (out / name).read_text() == "x", name
    assert xdmf_steps(out, "dam_break.xdmf") == [f"dam_break_{k:05d}.xmf" for k in range(3)]
    assert sorted(p.name for p in out.glob("dam_break_*.h5")) == [f"dam_break_{k:05d}.h5" for k in range(3)]


def test_mdsl_plot_draws_the_solver_output(seed_run, capsys):
    from mdsl import plot
    tmp, stats, _ = seed_run
    png = tmp / "last.png"
    assert plot.main([str(tmp / "out"), "-o", str(png), "--color", "pressure"]) == 0
    assert png.stat().st_size > 10_000
    data = plot.read_snapshot(sorted((tmp / "out").glob("dam_break_*.h5"))[-1])
    assert data["time"] == 0.1
    assert data["n_fluid"] == stats["n_fluid"] - stats["n_removed"]
    assert int((data["kind"] == 0).sum()) == data["n_fluid"]


def test_seed_water_falls_off_the_open_floor(build_solver, tmp_path):
    """The seed's floor is open at its left end, under the column: water that runs off it leaves
    the domain, is removed and counted, and the mass balance still closes. The summary and the
    stats say where it left (the domain's -x side, past the floor's open end) and that none of it
    went through a wall; "N particles left the domain" alone did not say why water was lost."""
    solver = build_solver(EXAMPLES / "seed_dam_break.mdsl")
    result = solver.run("--t-end", "0.4", "--every", "0.4", "--out", "", "--stats", "stats.json",
                        cwd=tmp_path)
    stats = json.loads((tmp_path / "stats.json").read_text())
    assert stats["status"] == "ok"
    assert stats["n_removed"] > 0
    assert stats["mass_final"] + stats["mass_removed"] == pytest.approx(stats["mass_initial"], rel=1e-12)
    left = stats["left_domain"]
    assert set(left) == {"x_min", "x_max", "y_min", "y_max"}
    assert sum(f["count"] for f in left.values()) == stats["n_removed"]
    assert sum(f["mass"] for f in left.values()) == pytest.approx(stats["mass_removed"], rel=1e-12)
    # The floor runs from x = 0 to 2 under a column at 0..0.5: water leaves past its left end.
    x_min = left["x_min"]
    assert x_min["count"] == stats["n_removed"] and x_min["bound"] == pytest.approx(-(2 * 0.02 + 3 * 0.02 / 1.3))
    assert x_min["mass_fraction"] == pytest.approx(stats["n_removed"] / stats["n_fluid"])
    assert 0 < x_min["first_t"] < 0.4 and x_min["after_wall_penetration"] == 0
    assert stats["wall_penetrations"] == 0
    err = result.stderr
    assert f"{stats['n_removed']} fluid particles" in err and "of the fluid mass) left the domain" in err
    assert re.search(r"through x < -0\.086\d* m \(the domain's -x side\)", err)
    assert "none of them through a wall" in err


# --- a column at rest --------------------------------------------------------------------------

@pytest.fixture(scope="module")
def hydrostatic(build_solver, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("hydrostatic")
    solver = build_solver(SCENES / "hydrostatic_tank.mdsl")
    _, stats = solver.run_with_stats(tmp, "--csv", "run.csv", "--csv-fields", "vx,vy,p", "--out", "")
    return stats, read_csv(tmp / "run.csv")


def test_column_at_rest_stays_at_rest(hydrostatic):
    stats, data = hydrostatic
    assert stats["status"] == "ok" and stats["n_removed"] == 0
    scale = math.sqrt(G * 1.0)
    # The start is balanced (hydrostatic fluid density, wall pressure extrapolated from it); what
    # remains is acoustic noise. Measured: 0.074 sqrt(gH) at most over the run (a surface particle),
    # 0.03 sqrt(gH) at the end.
    assert stats["max_speed"] < 0.15 * scale
    end = at_time(data, stats["t_end"])
    assert np.hypot(end["vx"], end["vy"]).max() < 0.05 * scale


def test_bottom_pressure_is_hydrostatic(hydrostatic):
    stats, data = hydrostatic
    end = at_time(data, stats["t_end"])
    dx = 0.025
    surface = end["y"].max() + dx / 2
    rho_g = 1000 * G
    # Away from the side walls, so the check is about the floor.
    inner = np.abs(end["x"] - 0.5) < 0.3
    # The bottom layer of fluid: its mean pressure against rho0 g (H - y) at its mean height.
    layer = inner & (end["y"] < dx)
    expected = rho_g * (surface - end["y"][layer].mean())
    assert end["p"][layer].mean() == pytest.approx(expected, rel=0.05)
    # The pressure profile of the lower half, extrapolated to the floor: rho0 g H within 5%.
    lower = inner & (end["y"] < 0.5)
    slope, intercept = np.polyfit(end["y"][lower], end["p"][lower], 1)
    assert intercept == pytest.approx(rho_g * surface, rel=0.05)
    # Measured 0.995 rho0 g at 1.5 s; Molteni's diffusion flattens it slowly (docs/design.md).
    assert -slope == pytest.approx(rho_g, rel=0.1)


# --- 3D -------------------------------------------------------------------------------------------

def test_3d_column_collapses(build_solver, tmp_path):
    solver = build_solver(SCENES / "column_3d.mdsl")
    _, stats = solver.run_with_stats(tmp_path, "--csv", "run.csv", "--out", "out")
    assert stats["status"] == "ok" and stats["dim"] == 3
    assert stats["n_fluid"] == 10 * 10 * 10
    assert stats["mass_final"] + stats["mass_removed"] == pytest.approx(stats["mass_initial"], rel=1e-12)
    data = read_csv(tmp_path / "run.csv")
    assert set(data) >= {"t", "id", "x", "y", "z", "rho"}
    start, end = at_time(data, 0.0), at_time(data, 0.1)
    drop = start["z"].max() - end["z"][np.isin(end["id"], start["id"][start["z"] == start["z"].max()])].min()
    assert 0 < drop <= 0.5 * G * 0.1 ** 2 + 0.002
    assert end["x"].max() > start["x"].max() + 0.02   # spreads along x ...
    assert end["y"].max() > start["y"].max() + 0.02   # ... and y
    assert end["z"].min() > -0.01                      # and the floor holds it
    assert stats["wall_penetrations"] == 0
    assert set(stats["wall_penetrations_by_wall"]) == {"floor", "west", "east", "south", "north"}
    assert sum(stats["left_domain"][face]["count"] for face in stats["left_domain"]) == stats["n_removed"]
    with h5py.File(sorted((tmp_path / "out").glob("*.h5"))[-1]) as h:
        assert np.any(h["fluid/position"][:, 2] != 0)


# --- the guard ------------------------------------------------------------------------------------

def test_unstable_run_stops_with_a_message_and_keeps_output(build_solver, tmp_path):
    solver = build_solver(SCENES / "unstable.mdsl")
    stats_file = tmp_path / "stats.json"
    result = solver.run("--out", "out", "--stats", stats_file, cwd=tmp_path, expect=3)
    err = result.stderr
    assert "unstable at step" in err and "t = " in err and "fluid particle" in err
    assert "last good snapshot" in err
    stats = json.loads(stats_file.read_text())
    assert stats["status"] == "unstable" and "message" in stats
    files = sorted((tmp_path / "out").glob("unstable_*.h5"))
    assert files, "no snapshot kept"
    with h5py.File(files[-1]) as h:
        assert np.all(np.isfinite(h["fluid/density"][:]))
    assert xdmf_steps(tmp_path / "out", "unstable.xdmf") == [f.with_suffix(".xmf").name for f in files]


# --- the solver's command line --------------------------------------------------------------------

def test_solver_help_and_usage_errors(build_solver, tmp_path):
    solver = build_solver(EXAMPLES / "seed_dam_break.mdsl")
    help_text = solver.run("--help", cwd=tmp_path).stdout
    for option in ("--t-end", "--every", "--out", "--csv", "--csv-fields", "--threads", "--stats",
                   "--quiet"):
        assert option in help_text
    bad = solver.run("--t-ned", "1", cwd=tmp_path, expect=1)
    assert "--t-end" in bad.stderr  # suggests the option meant
    bad = solver.run("--csv", "x.csv", "--csv-fields", "vz", cwd=tmp_path, expect=1)
    assert "vz" in bad.stderr
    bad = solver.run("--t-end", "-1", cwd=tmp_path, expect=1)
    assert "t-end" in bad.stderr


def test_csv_has_the_seed_columns_and_extra_fields(seed_run):
    tmp, stats, _ = seed_run
    header = (tmp / "run.csv").read_text().splitlines()[0]
    assert header == "t,id,x,y,rho,vx,vy,p"


# --- every kind of wall ---------------------------------------------------------------------------

def test_walls_of_every_kind_hold_the_water(build_solver, tmp_path):
    """A column falls on a circle, onto a solid floor, against a flat wall and up a slanted line:
    no fluid particle may be found inside any wall (half a spacing of slack: the wall surface lies
    halfway between the last fluid row and the first wall row)."""
    solver = build_solver(SCENES / "walls_2d.mdsl")
    _, stats = solver.run_with_stats(tmp_path, "--csv", "run.csv", "--out", "")
    assert stats["status"] == "ok"
    assert stats["mass_final"] + stats["mass_removed"] == pytest.approx(stats["mass_initial"], rel=1e-12)
    data = read_csv(tmp_path / "run.csv")
    dx = 0.01
    x, y = data["x"], data["y"]
    in_slab = (x > -0.1) & (x < 1.1) & (y < -dx / 2) & (y > -0.1)
    in_rock = np.hypot(x - 0.4, y - 0.1) < 0.08 - dx / 2
    behind_left = (x < -dx / 2) & (y < 1.0)
    # The ramp from (0.8, 0) to (1.0, 0.5): distance on its dry side, within its length.
    a, b = np.array([0.8, 0.0]), np.array([1.0, 0.5])
    t_hat = (b - a) / np.linalg.norm(b - a)
    normal = np.array([t_hat[1], -t_hat[0]])            # points to the dry side (+x)
    rel = np.stack([x, y], axis=1) - a
    along, across = rel @ t_hat, rel @ normal
    behind_ramp = (across > dx / 2) & (along > 0) & (along < np.linalg.norm(b - a))
    for name, mask in (("slab", in_slab), ("rock", in_rock), ("left", behind_left),
                       ("ramp", behind_ramp)):
        assert not mask.any(), f"{mask.sum()} fluid particle rows inside wall '{name}'"
    # The solver's own count of fluid that passed through a wall agrees, for every wall.
    assert stats["wall_penetrations"] == 0
    assert stats["wall_penetrations_by_wall"] == {"slab": 0, "left": 0, "ramp": 0, "rock": 0}
    # The water did reach every wall: the floor under the column and the ramp.
    end = at_time(data, 0.5)
    assert end["x"].max() > 0.8


def test_results_do_not_depend_on_the_thread_count(build_solver, tmp_path):
    """Each particle gathers its sums in a fixed order and the sort is stable, so one thread and
    two give the same bits: a run can be reproduced on any machine size."""
    solver = build_solver(EXAMPLES / "seed_dam_break.mdsl")
    outputs = []
    for threads in ("1", "2"):
        csv_file = tmp_path / f"t{threads}.csv"
        solver.run("--t-end", "0.02", "--every", "0.01", "--out", "", "--threads", threads,
                   "--csv", csv_file, "--csv-fields", "vx,vy,p", "--quiet", cwd=tmp_path)
        outputs.append(csv_file.read_text())
    assert outputs[0] == outputs[1]
