"""Checkpoint and restart, and the signals a batch system sends (issue 11, parts 1 and 2).

A run stopped by SIGTERM at a random step, or killed by SIGKILL, and continued with --restart
must write the same snapshots, CSV rows and final state as a run that was never stopped, bit for
bit. Two scenes cover the state a checkpoint must carry: the coarse demo (position Verlet, the
default models) and the dam break with a lifting gate, Verlet's two-step scheme (velocities and
densities of the step before), mDBC walls (their mirror offsets) and particle shifting (rates
carried across the step's end).
"""
from __future__ import annotations

import json
import random
import re
import signal
import subprocess
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from conftest import EXAMPLES


def _coarse(text: str, end: float) -> str:
    return (text.replace(r"\spacing{0.0125}", r"\spacing{0.025}")
                .replace(r"\smoothing{0.01625}", r"\smoothing{0.0325}")
                .replace(r"\endtime{1.0}", rf"\endtime{{{end}}}"))


SCENES = {
    # alpha run-time (\runtime): its value is part of the state a restart must keep
    "demo": lambda: _coarse((EXAMPLES / "dam_break.mdsl").read_text(), 0.1) + "\n\\runtime{alpha}\n",
    "gate": lambda: _coarse((EXAMPLES / "dam_break_gate.mdsl").read_text(), 0.1)
    + "\n\\model{integrator}{verlet}\n\\model{wall}{mdbc}\n\\model{shifting}{lind2012}\n",
}
SYSTEM = {"demo": "dam_break", "gate": "dam_break_gate"}  # their \system names
OUTPUTS = ("--every", "0.01", "--csv", "run.csv", "--csv-fields", "vx,vy,p", "--out", "snaps")


@pytest.fixture(scope="module")
def solvers(build_scene):
    return {name: build_scene(make(), f"checkpoint_{name}") for name, make in SCENES.items()}


@pytest.fixture(scope="module")
def reference(solvers, tmp_path_factory):
    """Each scene run once without a stop: the folder, and its stats."""
    refs = {}
    for name, solver in solvers.items():
        folder = tmp_path_factory.mktemp(f"reference_{name}")
        _, stats = solver.run_with_stats(folder, *OUTPUTS)
        refs[name] = (folder, stats)
    return refs


def _start(solver, folder: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen([str(solver.exe), *OUTPUTS, "--quiet", "--stats", "stats.json", *extra],
                            cwd=folder, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _stop_at_random(solver, folder: Path, wall: float, rng: random.Random, sig: int, *extra: str):
    """Starts a run and sends `sig` at a random moment of its middle; retries earlier when the run
    was done before the signal came. Returns (exit status, stderr)."""
    for share in (0.6, 0.35, 0.15):
        proc = _start(solver, folder, *extra)
        time.sleep(rng.uniform(0.25, 1.0) * share * wall + 0.2)
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=300)
        if proc.returncode != 0:
            return proc.returncode, err
    pytest.fail("the run ended before every signal")


def _restart(solver, folder: Path, scene: str) -> dict:
    path = f"snaps/{SYSTEM[scene]}_checkpoint.h5"
    result = solver.run(*OUTPUTS, "--quiet", "--stats", "stats.json", "--restart", path, cwd=folder, expect=0)
    assert "continuing from" not in result.stderr  # --quiet: no banner
    return json.loads((folder / "stats.json").read_text())


def _snapshot_files(folder: Path):
    return sorted(p.name for p in (folder / "snaps").iterdir() if "checkpoint" not in p.name)


def _assert_index_whole(index: Path) -> int:
    """Follows the XIncludes of an XDMF index down to the HDF5 files: each one is there and
    opens, with the time its piece says. Returns the number of snapshots reached."""
    seen = 0
    todo = [index]
    while todo:
        text = todo.pop().read_text()
        for href in sorted(set(re.findall(r'href="([^"]+)"', text))):
            assert (index.parent / href).is_file(), href
            todo.append(index.parent / href)
        for h5, time_value in zip(re.findall(r">([^<>:]+\.h5):/fluid/position<", text),
                                  re.findall(r'<Time Value="([^"]+)"', text)):
            with h5py.File(index.parent / h5, "r") as f:
                assert f.attrs["time"] == float(time_value)
            seen += 1
    return seen


def _assert_same_run(ref: Path, ref_stats: dict, got: Path, got_stats: dict) -> None:
    assert _snapshot_files(got) == _snapshot_files(ref)
    assert (got / "run.csv").read_bytes() == (ref / "run.csv").read_bytes()
    for name in _snapshot_files(ref):
        a, b = ref / "snaps" / name, got / "snaps" / name
        if name.endswith(".h5"):
            with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
                assert dict(fa.attrs) == dict(fb.attrs), name
                for group in ("fluid", "walls"):
                    for key in fa[group]:
                        assert np.array_equal(fa[group][key][()], fb[group][key][()]), f"{name} {group}/{key}"
        else:
            assert a.read_bytes() == b.read_bytes(), name
    for key in ("steps", "t_end", "dt_min", "dt_max", "max_speed", "n_removed", "mass_final",
                "wall_penetrations", "outputs", "left_domain"):
        assert got_stats[key] == ref_stats[key], key


@pytest.mark.parametrize("scene,seed", [("demo", 1), ("demo", 2), ("gate", 3)])
def test_sigterm_then_restart_equals_the_uninterrupted_run(solvers, reference, tmp_path, scene, seed):
    solver = solvers[scene]
    ref, ref_stats = reference[scene]
    status, err = _stop_at_random(solver, tmp_path, ref_stats["wall_s"], random.Random(seed), signal.SIGTERM)
    assert status == 5, err
    assert "stopped by SIGTERM after step" in err and "--restart" in err
    stopped = json.loads((tmp_path / "stats.json").read_text())
    assert stopped["status"] == "stopped" and stopped["checkpoints"]["written"] == 1
    assert 0 < stopped["steps"] < ref_stats["steps"]
    _assert_index_whole(tmp_path / "snaps" / f"{SYSTEM[scene]}.xdmf")
    continued = _restart(solver, tmp_path, scene)
    assert continued["restarts"] == 1 and continued["restarted_from"]["step"] == stopped["steps"]
    _assert_same_run(ref, ref_stats, tmp_path, continued)


def test_sigkill_leaves_the_last_checkpoint_and_every_snapshot_whole(solvers, reference, tmp_path):
    """kill -9 (no chance to clean up) while checkpoints are written often: the checkpoint and the
    snapshots the index lists open and hold what they claim, and the run continues from there."""
    solver = solvers["demo"]
    ref, ref_stats = reference["demo"]
    rng = random.Random(7)
    for _ in range(3):
        status, _ = _stop_at_random(solver, tmp_path, ref_stats["wall_s"], rng, signal.SIGKILL,
                                    "--checkpoint-every", "0.004")
        if (tmp_path / "snaps" / "dam_break_checkpoint.h5").exists():
            break
    assert status == -signal.SIGKILL
    with h5py.File(tmp_path / "snaps" / "dam_break_checkpoint.h5", "r") as f:
        t, step = float(f.attrs["run.t"]), int(f.attrs["run.step"])
        assert f.attrs["scene"] == b"dam_break" or f.attrs["scene"] == "dam_break"
        assert len(f["particles.rho"]) == ref_stats["n_fluid"] + ref_stats["n_boundary"]
        count = int(f.attrs["outputs.count"])
    assert 0 < t < ref_stats["t_end"] and step > 0
    assert _assert_index_whole(tmp_path / "snaps" / "dam_break.xdmf") >= count
    for k in range(count):
        with h5py.File(tmp_path / "snaps" / f"dam_break_{k:05d}.h5", "r") as s:
            assert s.attrs["time"] <= t + 1e-12 and len(s["fluid/density"]) == ref_stats["n_fluid"]
    continued = _restart(solver, tmp_path, "demo")
    _assert_same_run(ref, ref_stats, tmp_path, continued)


def test_sigusr1_writes_a_checkpoint_and_the_run_goes_on(solvers, reference, tmp_path):
    solver = solvers["demo"]
    _, ref_stats = reference["demo"]
    proc = _start(solver, tmp_path)
    time.sleep(0.4 * ref_stats["wall_s"] + 0.2)
    proc.send_signal(signal.SIGUSR1)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    stats = json.loads((tmp_path / "stats.json").read_text())
    assert stats["status"] == "ok" and stats["steps"] == ref_stats["steps"]
    assert stats["checkpoints"]["written"] == 1 and 0 < stats["checkpoints"]["last_t"] < stats["t_end"]
    with h5py.File(tmp_path / "snaps" / "dam_break_checkpoint.h5", "r") as f:
        assert float(f.attrs["run.t"]) == stats["checkpoints"]["last_t"]


def test_a_second_sigint_stops_at_once(solvers, reference, tmp_path):
    solver = solvers["demo"]
    _, ref_stats = reference["demo"]
    proc = _start(solver, tmp_path)
    time.sleep(0.3 * ref_stats["wall_s"] + 0.2)
    proc.send_signal(signal.SIGINT)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode in (130, 5), err  # 5 if the step ended between the two signals
    if proc.returncode == 130:
        assert "second SIGINT" in err
    # What was written is readable: every file the index names is there and opens.
    assert _assert_index_whole(tmp_path / "snaps" / "dam_break.xdmf") >= 1


def test_restart_refuses_what_it_cannot_continue(solvers, reference, tmp_path):
    demo, gate = solvers["demo"], solvers["gate"]
    demo.run(*OUTPUTS, "--quiet", "--max-steps", "20", "--checkpoint-every", "1e-9", cwd=tmp_path)
    checkpoint = "snaps/dam_break_checkpoint.h5"
    other = gate.run(*OUTPUTS, "--quiet", "--restart", checkpoint, cwd=tmp_path, expect=1)
    assert "solver of another scene, 'dam_break'" in other.stderr
    every = demo.run(*OUTPUTS, "--quiet", "--every", "0.02", "--restart", checkpoint, cwd=tmp_path, expect=1)
    assert "--every 0.01 (this run: 0.02)" in every.stderr
    moved = demo.run(*OUTPUTS[:-1], "elsewhere", "--quiet", "--restart", checkpoint, cwd=tmp_path, expect=1)
    assert "--out 'snaps' (this run: 'elsewhere')" in moved.stderr
    other_alpha = demo.run(*OUTPUTS, "--quiet", "--set", "alpha=0.02", "--restart", checkpoint, cwd=tmp_path,
                           expect=1)
    assert "--set alpha=0.01 (this run: 0.02)" in other_alpha.stderr
    snapshot = demo.run(*OUTPUTS, "--quiet", "--restart", "snaps/dam_break_00000.h5", cwd=tmp_path, expect=1)
    assert "not an mdsl checkpoint" in snapshot.stderr
    missing = demo.run(*OUTPUTS, "--quiet", "--restart", "nothing.h5", cwd=tmp_path, expect=1)
    assert "no such file" in missing.stderr
    for result in (other, every, moved, other_alpha, snapshot, missing):
        assert "Traceback" not in result.stderr and result.stderr.count("error:") == 1


def test_a_checkpoint_that_cannot_be_written_is_refused_or_stops_the_run(solvers, tmp_path):
    demo = solvers["demo"]
    # Asked for on a schedule: checked with the other outputs before the run starts.
    early = demo.run(*OUTPUTS, "--quiet", "--checkpoint-every", "0.001", "--checkpoint", "no/such/folder/x.h5",
                     cwd=tmp_path, expect=1)
    assert "--checkpoint 'no/such/folder/x.h5'" in early.stderr and "snaps" not in early.stderr
    assert not (tmp_path / "snaps").exists()
    # Asked for by a signal only: the run stops with the reason and keeps what it wrote (exit 1).
    proc = subprocess.Popen([str(demo.exe), *OUTPUTS, "--quiet", "--checkpoint", "no/such/folder/x.h5"],
                            cwd=tmp_path, stderr=subprocess.PIPE, text=True)
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=300)
    if proc.returncode != 0:  # 0: the run was done before the signal
        assert proc.returncode == 1, err
        assert "cannot write checkpoint 'no/such/folder/x.h5'" in err and "the outputs up to t = " in err


def test_compressed_snapshots_and_checkpoints_hold_the_same_numbers(solvers, tmp_path):
    demo = solvers["demo"]
    plain, packed = tmp_path / "plain", tmp_path / "packed"
    for folder, extra in ((plain, ()), (packed, ("--compress", "4"))):
        folder.mkdir()
        demo.run(*OUTPUTS, "--quiet", "--max-steps", "150", "--checkpoint-every", "0.005", *extra, cwd=folder)
    names = [p.name for p in sorted((plain / "snaps").glob("*.h5"))]
    assert len(names) >= 3 and "dam_break_checkpoint.h5" in names
    for name in names:
        with h5py.File(plain / "snaps" / name, "r") as a, h5py.File(packed / "snaps" / name, "r") as b:
            keys = [k for k in a] if "fluid" not in a else [f"{g}/{k}" for g in ("fluid", "walls") for k in a[g]]
            for key in keys:
                assert np.array_equal(a[key][()], b[key][()], equal_nan=True), f"{name} {key}"
            big = max(keys, key=lambda k: a[k].size)
            assert b[big].compression == "gzip" and a[big].compression is None
        assert (packed / "snaps" / name).stat().st_size < 0.9 * (plain / "snaps" / name).stat().st_size, name
    bad = demo.run("--compress", "12", cwd=tmp_path, expect=1)
    assert "--compress expects a deflate level from 0 (none) to 9" in bad.stderr
