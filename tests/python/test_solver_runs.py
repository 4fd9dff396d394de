"""The generated solver's run-time robustness: its command line, time loop, guard, stats and summary.

Each test runs a real solver built from a scene (`build_solver`), mostly for a few steps; the
checks are about what a user sees: exit statuses, messages that say what to fix, files that are
never lost, and statistics that tell the truth about the run.
"""
from __future__ import annotations

import json
import os
import subprocess

import pytest

from conftest import EXAMPLES, SCENES

SEED = EXAMPLES / "seed_dam_break.mdsl"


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
