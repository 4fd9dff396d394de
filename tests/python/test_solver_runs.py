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
