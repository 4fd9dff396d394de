"""The generated solver's run-time robustness: its command line, time loop, guard, stats and summary.

Each test runs a real solver built from a scene (`build_solver`), mostly for a few steps; the
checks are about what a user sees: exit statuses, messages that say what to fix, files that are
never lost, and statistics that tell the truth about the run.
"""
from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mdsl.backend import build, codegen
from mdsl import ir, pipeline
from mdsl.ir import lattice, passes

from conftest import EXAMPLES, SCENES, Solver

SEED = EXAMPLES / "seed_dam_break.mdsl"


def read_csv(path: Path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def cores() -> int:
    # omp_get_num_procs() honours the affinity mask, as sched_getaffinity does.
    return len(os.sched_getaffinity(0))


# --- threads ----------------------------------------------------------------------------------

@pytest.mark.parametrize("how", ["option", "environment"])
def test_absurd_thread_counts_are_capped_not_a_crash(build_solver, tmp_path, how):
    """--threads 100000 (or OMP_NUM_THREADS=100000) overflowed libgomp's stack: a segfault before
    the first step. Now the count is capped at 4 per processor, with a warning saying so."""
    solver = build_solver(SEED)
    env = dict(os.environ)
    args = ["--t-end", "0.0005", "--every", "0.0005", "--out", "", "--stats", "s.json"]
    if how == "option":
        args += ["--threads", "100000"]
        env.pop("OMP_NUM_THREADS", None)
    else:
        env["OMP_NUM_THREADS"] = "100000"
    result = subprocess.run([str(solver.exe), *args], cwd=tmp_path, capture_output=True, text=True,
                            env=env, timeout=600)
    assert result.returncode == 0, result.stderr[-2000:]
    cap = 4 * cores()
    assert f"using {cap} threads" in result.stderr
    assert ("--threads 100000" if how == "option" else "OMP_NUM_THREADS") in result.stderr
    stats = json.loads((tmp_path / "s.json").read_text())
    assert stats["status"] == "ok" and stats["threads"] == cap


@pytest.mark.parametrize("option, omp, slurm, used, source", [
    ("1", "2", "3", 1, "--threads"),
    (None, "2", "3", 2, "OMP_NUM_THREADS"),
    (None, None, "3", 3, "SLURM_CPUS_PER_TASK"),
    (None, "zero", "3", 3, "SLURM_CPUS_PER_TASK"),
    (None, None, None, None, "cores"),
])
def test_default_thread_count_order(build_solver, tmp_path, option, omp, slurm, used, source):
    """Without --threads the count is OMP_NUM_THREADS, else SLURM_CPUS_PER_TASK, else the cores
    of the affinity mask; the stats say which (counts differ per source, so a swapped order
    fails)."""
    solver = build_solver(SEED)
    env = {k: v for k, v in os.environ.items() if k not in ("OMP_NUM_THREADS", "SLURM_CPUS_PER_TASK")}
    if omp is not None:
        env["OMP_NUM_THREADS"] = omp
    if slurm is not None:
        env["SLURM_CPUS_PER_TASK"] = slurm
    args = ["--t-end", "0.0005", "--every", "0.0005", "--out", "", "--stats", "s.json"]
    if option is not None:
        args += ["--threads", option]
    result = subprocess.run([str(solver.exe), *args], cwd=tmp_path, capture_output=True, text=True,
                            env=env, timeout=600)
    assert result.returncode == 0, result.stderr[-2000:]
    stats = json.loads((tmp_path / "s.json").read_text())
    assert stats["threads_source"] == source
    assert stats["threads"] == (used if used is not None else cores())
    assert f"({source})" in result.stderr  # the banner says it too
    if omp == "zero":
        assert "OMP_NUM_THREADS='zero' is not a thread count" in result.stderr


@pytest.mark.parametrize("env_set, policy, source, libgomp_sees", [
    ({}, "passive", "mdsl default", "PASSIVE"),
    ({"OMP_WAIT_POLICY": "active"}, "active", "OMP_WAIT_POLICY", "ACTIVE"),
    ({"GOMP_SPINCOUNT": "1000"}, "GOMP_SPINCOUNT=1000", "GOMP_SPINCOUNT", None),
    ({"MDSL_WAIT_POLICY_DEFAULT": "0"}, "libgomp default", "none", None),
])
def test_idle_threads_sleep_unless_the_user_chose(build_solver, tmp_path, env_set, policy, source, libgomp_sees):
    """Spinning threads made 2 threads 4-10x slower than 1 beside another CPU-bound process; the
    solver runs itself again with OMP_WAIT_POLICY=passive unless the user set a policy (which
    wins). OMP_DISPLAY_ENV shows what libgomp itself read in the process that runs."""
    solver = build_solver(SEED)
    env = {k: v for k, v in os.environ.items()
           if k not in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT", "MDSL_WAIT_POLICY_DEFAULT")}
    env.update(env_set)
    env["OMP_DISPLAY_ENV"] = "true"
    result = subprocess.run([str(solver.exe), "--t-end", "0.0005", "--every", "0.0005", "--out", "",
                             "--stats", "s.json", "--threads", "2"], cwd=tmp_path, capture_output=True,
                            text=True, env=env, timeout=600)
    assert result.returncode == 0, result.stderr[-2000:]
    stats = json.loads((tmp_path / "s.json").read_text())
    assert (stats["wait_policy"], stats["wait_policy_source"]) == (policy, source)
    seen = [line.split("=")[1].strip().strip("'") for line in result.stderr.splitlines()
            if line.strip().startswith("OMP_WAIT_POLICY")]
    assert seen, result.stderr[-2000:]
    if libgomp_sees:
        assert seen[-1] == libgomp_sees  # the last process, the one that ran
    # Re-executed once at most, and only when nothing was set.
    assert len(seen) == (2 if source == "mdsl default" else 1)


def test_stats_report_peak_memory(build_solver, tmp_path):
    """--stats gives the process's peak resident memory (getrusage), in bytes and per particle."""
    solver = build_solver(SEED)
    _, stats = solver.run_with_stats(tmp_path, "--t-end", "0.0005", "--every", "0.0005", "--out", "out",
                                     "--threads", "1")
    n = stats["n_fluid"] + stats["n_boundary"]
    assert 4e6 < stats["peak_rss_bytes"] < 2e9  # the libraries alone are several MB
    assert stats["peak_rss_bytes_per_particle"] == pytest.approx(stats["peak_rss_bytes"] / n)


# --- outputs that would be lost ---------------------------------------------------------------

def _same_file_spellings(tmp):
    """Ways of naming the file `x` twice: the same text, ./x, sub/../x, an absolute path, a
    symbolic link and a hard link (the last two exist before the run)."""
    (tmp / "sub").mkdir()
    (tmp / "x").write_text("precious")
    (tmp / "link").symlink_to("x")
    os.link(tmp / "x", tmp / "hard")
    return [("x", "x"), ("x", "./x"), ("sub/../x", "x"), (str(tmp / "x"), "x"), ("link", "x"), ("hard", "x")]


def _pairs():
    """Every pair of output options, each with the ways the two can name one file."""
    cases = []
    for first, second in (("--csv", "--stats"), ("--stats", "--csv")):
        for k in range(6):
            cases.append(pytest.param(first, second, k, id=f"{first[2:]}-{second[2:]}-spelling{k}"))
    for option in ("--csv", "--stats"):
        for target in ("index", "snapshot", "snapshot-tmp", "folder"):
            for exists in (False, True):
                cases.append(pytest.param(option, "--out", (target, exists),
                                          id=f"{option[2:]}-out-{target}-{'existing' if exists else 'new'}"))
    return cases


@pytest.mark.parametrize("first, second, how", _pairs())
def test_outputs_that_are_one_file_are_refused_before_any_work(build_solver, tmp_path, first, second, how):
    """--csv X --stats X, or --csv onto the XDMF index or a snapshot, lost a file with exit 0.
    Every pair of output options naming one file must be a usage error (exit 1) before the
    particles are even made: no banner, no folder created, no file touched."""
    solver = build_solver(SEED)
    scene = "dam_break"  # the seed's \system
    args = ["--t-end", "0.002", "--every", "0.001"]
    if second == "--out":
        target, exists = how
        out = tmp_path / "out"
        if exists:
            out.mkdir()
            for leaf in (f"{scene}.xdmf", f"{scene}_00000.h5", f"{scene}_00000.h5.tmp"):
                (out / leaf).write_text("earlier run")
        path = {"index": f"out/{scene}.xdmf", "snapshot": f"out/{scene}_00000.h5",
                "snapshot-tmp": f"out/{scene}_00000.h5.tmp", "folder": "out"}[target]
        args += ["--out", "out", first, path]
        if first == "--stats":
            args += ["--csv", "other.csv"]
    else:
        a, b = _same_file_spellings(tmp_path)[how]
        args += ["--out", "", first, a, second, b]
    before = {p: (p.read_bytes() if p.is_file() else None) for p in tmp_path.rglob("*")}
    result = solver.run(*args, cwd=tmp_path, expect=1)
    assert first in result.stderr and second in result.stderr, result.stderr
    assert "particles:" not in result.stderr  # refused before the banner, i.e. before any work
    after = {p: (p.read_bytes() if p.is_file() else None) for p in tmp_path.rglob("*")}
    assert after == before  # nothing created, nothing truncated


def test_stats_in_a_missing_folder_is_refused_before_the_run(build_solver, tmp_path):
    """It used to be found after the last step (a 21 s run, then exit 1)."""
    solver = build_solver(SEED)
    result = solver.run("--t-end", "0.002", "--out", "out", "--stats", "no/such/stats.json",
                        cwd=tmp_path, expect=1)
    assert "no/such" in result.stderr and "does not exist" in result.stderr
    assert not (tmp_path / "out").exists()


def test_a_full_disk_at_the_end_keeps_the_run_status(build_solver, tmp_path):
    """A stats file that cannot be written is an I/O error (exit 1) for a good run, with the
    reason; for an unstable run the exit status stays 3 and the message says both."""
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    ok = build_solver(SEED).run("--t-end", "0.001", "--out", "", "--stats", "/dev/full", "--quiet",
                                cwd=tmp_path, expect=1)
    assert "No space left on device" in ok.stderr and "finished" in ok.stderr
    bad = build_solver(SCENES / "unstable.mdsl").run("--out", "", "--stats", "/dev/full", cwd=tmp_path,
                                                     expect=3)
    assert "unstable" in bad.stderr and "No space left on device" in bad.stderr
    assert "stays 3" in bad.stderr


def test_a_full_disk_during_the_run_says_why(build_solver, tmp_path):
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    result = build_solver(SEED).run("--t-end", "0.001", "--out", "", "--csv", "/dev/full", "--quiet",
                                    cwd=tmp_path, expect=1)
    assert "cannot write CSV file '/dev/full'" in result.stderr
    assert "No space left on device" in result.stderr


# --- the start state and the time step -------------------------------------------------------

def build_from_program(program, exe: Path) -> Solver:
    """A solver built from an IR program directly, past the front end: for states that the
    front end refuses (or will refuse) but the solver must still survive, as its own guard."""
    cpp = exe.with_suffix(".cpp")
    cpp.write_text(codegen.render(program))
    # -O0: these solvers stop at the start, so compile them as fast as possible.
    build.build_executable(cpp, exe, build.find_toolchain(extra_flags=("-O0",)))
    return Solver(exe)


@pytest.fixture(scope="module")
def underflowing_solvers(tmp_path_factory):
    """The seed with \\density{1e-320} (particle mass 0, and a viscous time-step limit of 0), and
    the seed with only its viscous limit set to 0, compiled past the front end."""
    tmp = tmp_path_factory.mktemp("underflow")
    program = pipeline.compile_program(SEED.read_text(), str(SEED)).program
    tiny = passes.fold_constants(program.replace(rho0=1e-320))
    assert tiny.constant("mass").value == 0.0 and tiny.constant("dt_viscous").value == 0.0
    zero_dt = program.replace(constants=tuple(
        c.__class__(c.name, 0.0, c.kind, c.origin) if c.name == "dt_viscous" else c for c in program.constants))
    return build_from_program(tiny, tmp / "tiny_density"), build_from_program(zero_dt, tmp / "zero_dt")


def test_density_that_underflows_stops_at_the_start(underflowing_solvers, tmp_path):
    """\\density{1e-320} looped forever at dt = 0 while all fluid was silently lost. Now the start
    is checked first: not finite, so it is a scene error (exit 4) that names a particle."""
    tiny, _ = underflowing_solvers
    result = tiny.run("--out", "out", "--stats", "s.json", cwd=tmp_path, expect=4)
    assert "the start state fails the guard" in result.stderr
    assert "fluid particle" in result.stderr and "non-finite" in result.stderr
    assert "under- or overflows" in result.stderr
    assert not (tmp_path / "out").exists()  # nothing written, nothing called good
    stats = json.loads((tmp_path / "s.json").read_text())
    assert stats["status"] == "start_failed" and stats["exit_status"] == 4 and stats["steps"] == 0


def test_a_zero_time_step_is_a_guard_stop_not_a_hang(underflowing_solvers, tmp_path):
    """A time step of 0 at the start: refused with the limit that gave it (exit 4), at once."""
    _, zero_dt = underflowing_solvers
    result = subprocess.run([str(zero_dt.exe), "--out", "", "--stats", "s.json"], cwd=tmp_path,
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 4, result.stderr[-2000:]
    assert "time step at the start is 0 s" in result.stderr
    assert "viscous limit" in result.stderr and "\\viscosity" in result.stderr
    assert json.loads((tmp_path / "s.json").read_text())["status"] == "start_failed"


def test_a_start_outside_the_guard_band_is_a_scene_error(tmp_path):
    """A start whose hydrostatic density exceeds 2 rho0 ran, failed, and then called the start
    'the last good snapshot'. mdslc now refuses the scene (at its \\soundspeed); built past the
    front end, the solver refuses it too, before the first step, naming the particle and what to
    change, with its own exit status; no snapshot is written."""
    scene = SCENES / "start_too_soft.mdsl"
    refused = subprocess.run([sys.executable, "-m", "mdsl", str(scene), "-o", str(tmp_path / "x.cpp")],
                             capture_output=True, text=True)
    assert refused.returncode == 1 and "starts outside the solver's density guard" in refused.stderr
    # The same scene with a c0 the front end accepts, then the c0 of the scene put back in the IR.
    text = scene.read_text().replace("\\soundspeed{0.5}", "\\soundspeed{1}")
    program = pipeline.compile_program(text, str(scene)).program
    soft = passes.fold_constants(program.replace(sound_speed=0.5))
    solver = build_from_program(soft, tmp_path / "start_too_soft")
    result = solver.run("--out", "out", "--csv", "run.csv", "--stats", "s.json", cwd=tmp_path, expect=4)
    err = result.stderr
    assert "the start state fails the guard" in err and "fluid particle 0" in err
    assert "2.22 rho0" in err and "larger \\soundspeed" in err
    assert "last good" not in err
    assert not (tmp_path / "out").exists() and not (tmp_path / "run.csv").exists()
    stats = json.loads((tmp_path / "s.json").read_text())
    assert stats["status"] == "start_failed" and stats["steps"] == 0 and stats["outputs"] == 0
    assert "4" in solver.run("--help", cwd=tmp_path).stdout.split("Exit status:")[1]


# --- wall penetrations ------------------------------------------------------------------------

def _beyond_floor(data, depth, x_lo, x_hi):
    """Ids seen in the CSV snapshots more than `depth` below the floor y = 0, under it."""
    mask = (data["y"] < -depth) & (data["x"] >= x_lo) & (data["x"] <= x_hi)
    return set(data["id"][mask].astype(int))


def test_fluid_through_walls_is_counted_and_reported_2d(build_solver, tmp_path):
    """tests/scenes/unstable.mdsl: water passes through all 3 layers of its floor and falls out
    of the domain before the guard stops the run; that used to go unreported."""
    solver = build_solver(SCENES / "unstable.mdsl")
    result = solver.run("--out", "", "--csv", "run.csv", "--stats", "s.json", "--quiet", cwd=tmp_path,
                        expect=3)
    stats = json.loads((tmp_path / "s.json").read_text())
    assert stats["wall_penetrations"] > 0
    assert stats["wall_penetrations_by_wall"] == {"floor": stats["wall_penetrations"]}
    first = stats["first_wall_penetration"]
    assert first["wall"] == "floor" and 0 < first["t"] < stats["t_end"]
    assert "passed through a wall" in result.stderr and "'floor'" in result.stderr  # also with --quiet
    # The snapshots (every 0.01 s) see a subset of them below the floor's 3 layers (3 x 0.02 m).
    seen = _beyond_floor(read_csv(tmp_path / "run.csv"), 0.06, -0.5, 1.0)
    assert 0 < len(seen) <= stats["wall_penetrations"]
    # Those that fell out of the bottom had all passed through the floor.
    bottom = stats["left_domain"]["y_min"]
    assert bottom["count"] > 0 and bottom["after_wall_penetration"] == bottom["count"]


def test_fluid_through_walls_is_counted_in_3d_even_when_the_run_ends_ok(build_solver, tmp_path):
    """tests/scenes/unstable_3d.mdsl: water enters the hollow of a solid slab through its shell
    from t = 0.31 s; stopped at 0.35 s, before the guard fires, the run ends "ok" and must still
    say so (a warning even with --quiet, and in the stats)."""
    solver = build_solver(SCENES / "unstable_3d.mdsl")
    result = solver.run("--t-end", "0.35", "--every", "0.35", "--out", "", "--stats", "s.json", "--quiet",
                        cwd=tmp_path)
    stats = json.loads((tmp_path / "s.json").read_text())
    assert stats["status"] == "ok" and stats["dim"] == 3
    assert stats["wall_penetrations"] > 0
    assert stats["wall_penetrations_by_wall"]["slab"] == stats["wall_penetrations"]
    assert "warning:" in result.stderr and "passed through a wall" in result.stderr


def test_wall_penetration_count_does_not_depend_on_threads(build_solver, tmp_path):
    solver = build_solver(SCENES / "unstable.mdsl")
    counts = []
    for threads in ("1", "2"):
        _, stats = solver.run_with_stats(tmp_path, "--out", "", "--threads", threads, expect=3)
        counts.append((stats["wall_penetrations"], stats["first_wall_penetration"], stats["left_domain"]))
    assert counts[0] == counts[1]


# Walls that hold report no penetration: test_e2e.py checks it on the runs it makes anyway
# (test_walls_of_every_kind_hold_the_water, 2D, every kind of wall; test_3d_column_collapses).


@pytest.mark.parametrize("scene", ["walls_2d.mdsl", "column_3d.mdsl", "unstable_3d.mdsl"])
def test_wall_checks_fit_the_wall_particles(build_solver, tmp_path, scene):
    """The penetration tests come from the IR (lower._wall_check), the wall particles from the
    lattice generators (geometry.hpp): the two must agree, or a change to either would count
    water in the layers as "passed through" (too thin a slab) or miss it (too thick). Every wall
    particle lies within its wall's slab or shell, and the outermost row lies within a spacing
    of the test's limit."""
    program = pipeline.compile_program((SCENES / scene).read_text(), scene).program
    dx = program.spacing
    solver = build_solver(SCENES / scene)
    solver.run("--t-end", "1e-4", "--every", "1e-4", "--out", "out", "--quiet", cwd=tmp_path)
    import h5py
    with h5py.File(sorted((tmp_path / "out").glob("*_00000.h5"))[0]) as h:
        if "walls" in h:  # the layout with /fluid and /walls groups
            pos = np.concatenate([h["fluid/position"][:], h["walls/position"][:]])[:, : program.dim]
            kind = np.concatenate([np.zeros(len(h["fluid/position"])), np.ones(len(h["walls/position"]))])
        else:
            pos, kind = h["position"][:, : program.dim], h["kind"][:]
    fluid = pos[kind == 0]
    assert program.wall_checks
    sources = {s.region: s for s in program.sources if s.role == "wall"}
    for check in program.wall_checks:
        # Where walls meet, one wall's layers reach into another's (walls_2d: the ramp's bottom
        # rows dip into the slab): judge each wall by the particles no other wall can have made.
        others = [lattice.extent(src, dx, program.layers) for name, src in sources.items()
                  if name != check.region]
        walls = pos[kind == 1]
        for lo, hi in others:
            walls = walls[~np.all((walls >= np.array(lo) - 1e-9) & (walls <= np.array(hi) + 1e-9), axis=1)]
        if isinstance(check, ir.FlatWallCheck):
            rel = walls - np.array(check.corner)
            s = rel @ np.array(check.away)
            within = np.all([(rel @ np.array(a) >= 0) & (rel @ np.array(a) <= n)
                             for a, n in zip(check.along, check.lengths)], axis=0)
            mine = within & (s > 0) & (s < check.thickness + dx)
            assert mine.any(), check.region
            assert s[mine].max() <= check.thickness - dx / 2 + 1e-9, check.region
            assert s[mine].max() > check.thickness - dx, check.region
            assert np.all((np.array(fluid) - np.array(check.corner)) @ np.array(check.away) < 0)
        elif isinstance(check, ir.SolidBoxCheck):
            lo = np.array(check.lo) + np.array(check.thickness)
            hi = np.array(check.hi) - np.array(check.thickness)
            hollow = np.all((walls > lo) & (walls < hi), axis=1)
            assert not hollow.any(), check.region
            near = np.all((walls > lo - dx) & (walls < hi + dx), axis=1)
            assert near.any(), check.region  # the innermost row borders the hollow
        else:
            r = np.linalg.norm(walls - np.array(check.center), axis=1)
            assert not (r < check.inner_radius).any(), check.region
            assert (r < check.inner_radius + dx).any(), check.region


# --- a scene too large for the machine -------------------------------------------------------

def test_a_scene_too_large_for_memory_says_so(tmp_path):
    """std::bad_alloc while making the particles ended with 'error: std::bad_alloc'. The seed with
    a spacing of 1.6e-4 m (2e7 fluid particles, ~3 GB), compiled past the front end (which will
    refuse such counts), run under a 1 GiB address-space limit: a sentence that says what ran out
    and what to change, and exit 1."""
    import resource
    program = pipeline.compile_program(SEED.read_text(), str(SEED)).program
    huge = passes.fold_constants(program.replace(spacing=1.6e-4))
    solver = build_from_program(huge, tmp_path / "huge")
    limit = 1 << 30

    def cap_memory():
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    result = subprocess.run([str(solver.exe), "--out", "", "--threads", "1"], cwd=tmp_path,
                            capture_output=True, text=True, timeout=120, preexec_fn=cap_memory)
    assert result.returncode == 1, result.stderr[-2000:]
    assert "out of memory while making the particles" in result.stderr
    assert "\\spacing" in result.stderr and "std::bad_alloc" not in result.stderr
