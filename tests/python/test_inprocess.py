"""In-process runs (mechanics_dsl._inprocess): the generated solver built as a pybind11 module and
run in this interpreter, against the standalone solver built from the same scene.

One coarse 2D dam break (the seed page's scene, 2145 fluid + 402 wall particles, 0.05 s, ~800
steps) built once as a module (into a fresh cache, so the first build is a real build) and once
as an executable; tests/scenes/unstable.mdsl as a module for a run that fails.
"""
from __future__ import annotations

import json
import math
import os
import signal
import threading
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from conftest import EXAMPLES, SCENES, mdslc

h5py = pytest.importorskip("h5py")
pytest.importorskip("pybind11")

from mdsl import pipeline  # noqa: E402
from mechanics_dsl import _inprocess as ip  # noqa: E402
from mechanics_dsl.progress import ProgressBar  # noqa: E402

# The seed page's scene (examples/seed_dam_break.mdsl), ended early.
DAM = (EXAMPLES / "seed_dam_break.mdsl").read_text() + "\\endtime{0.05}\n\\output{0.01}\n"
T_END = 0.05


@pytest.fixture(scope="module")
def dam(tmp_path_factory):
    """(scene path, module, seconds of its first build, cache folder)."""
    folder = tmp_path_factory.mktemp("inprocess")
    scene = folder / "dam_break.mdsl"
    scene.write_text(DAM)
    cpp = pipeline.compile_to_cpp(DAM, str(scene))[0]
    cache = folder / "cache"
    t0 = time.perf_counter()
    module = ip.build_module(cpp, "dam_break", cache_dir=cache)
    seconds = time.perf_counter() - t0
    assert ip.last_build.built, "a fresh cache folder must build"
    return scene, cpp, module, seconds, cache


@pytest.fixture(scope="module")
def standalone(dam):
    """The standalone solver of the same scene file: its C++ is the module's, to the byte."""
    scene, cpp, *_ = dam
    exe = scene.parent / "dam_break_exe"
    mdslc(scene, "--emit", "exe", "-o", exe, check=True)
    mdslc(scene, "-o", scene.parent / "dam_break_exe.cpp", check=True)
    assert (scene.parent / "dam_break_exe.cpp").read_text() == cpp
    return exe


def _snapshot_frames(folder: Path):
    """The HDF5 snapshots of a standalone run as (time, {'id','x','y','rho',...}) in id order."""
    out = []
    for f in sorted(folder.glob("dam_break_*.h5")):
        with h5py.File(f) as h:
            ids = np.concatenate([h["fluid/id"][:], h["walls/id"][:]])
            order = np.argsort(ids, kind="stable")
            pos = np.concatenate([h["fluid/position"][:], h["walls/position"][:]])[order]
            vel = np.concatenate([h["fluid/velocity"][:], h["walls/velocity"][:]])[order]
            frame = {"id": ids[order], "x": pos[:, 0], "y": pos[:, 1], "vx": vel[:, 0], "vy": vel[:, 1],
                     "rho": np.concatenate([h["fluid/density"][:], h["walls/density"][:]])[order],
                     "p": np.concatenate([h["fluid/pressure"][:], h["walls/pressure"][:]])[order]}
            out.append((float(h.attrs["time"]), frame))
    return out


def test_matches_the_standalone_solver_bit_for_bit(dam, standalone, tmp_path):
    # The same C++ (checked in the fixture) built with the same compiler and flags (the module
    # adds -fPIC -shared -DMDSL_INPROCESS, which change no arithmetic), the same options and one
    # thread (the order of every sum fixed): the same operations in the same order, so the same
    # doubles. Any difference would be a difference in the run, not round-off.
    _, _, module, _, _ = dam
    result = subprocess_run([str(standalone), "--threads", "1", "--out", "snaps", "--csv", "dam.csv",
                             "--stats", "stats.json", "--quiet"], tmp_path)
    assert result.returncode == 0, result.stderr
    theirs = _snapshot_frames(tmp_path / "snaps")
    ours = ip.simulate(module, (0, T_END), threads=1, progress=False)
    assert [t for t, _ in theirs] == list(ours.times) == pytest.approx([0, 0.01, 0.02, 0.03, 0.04, 0.05])
    assert len(theirs) == 6
    for (t, f), g in zip(theirs, ours.frames):
        for key in ("id", "x", "y", "vx", "vy", "rho", "p"):
            assert np.array_equal(f[key], g[key]), f"{key} differs at t = {t}"
    # Something moved, or the comparison would prove nothing: the column has started to fall.
    assert np.abs(ours.final["vy"]).max() > 0.1
    stats = json.loads((tmp_path / "stats.json").read_text())
    assert ours.stats["steps"] == stats["steps"] and ours.stats["n_fluid"] == stats["n_fluid"] == 2145
    # The CSV of the standalone run holds what export_particles writes: the fluid rows of each time.
    csv = np.loadtxt(tmp_path / "dam.csv", delimiter=",", skiprows=1)
    last = csv[csv[:, 0] == T_END]
    fluid = ours.final["kind"] == 0
    assert np.array_equal(last[:, 1], ours.final["id"][fluid])
    np.testing.assert_allclose(last[:, 2], ours.final["x"][fluid], rtol=1e-8, atol=1e-12)  # %.9g text


def subprocess_run(args, cwd):
    import subprocess
    return subprocess.run(args, cwd=cwd, capture_output=True, text=True, timeout=300)


def test_second_build_is_cached(dam):
    _, cpp, module, first, cache = dam
    so = ip.last_build.path if ip.last_build and ip.last_build.path.parent == cache else None
    files = sorted(cache.glob("*.so"))
    assert len(files) == 1
    mtime = files[0].stat().st_mtime_ns
    t0 = time.perf_counter()
    again = ip.build_module(cpp, "dam_break", cache_dir=cache)
    seconds = time.perf_counter() - t0
    assert not ip.last_build.built and ip.last_build.path == files[0]
    assert again is module
    assert files[0].stat().st_mtime_ns == mtime
    assert seconds < min(2.0, first / 5), (seconds, first)
    assert so is None or so == files[0]
    # No stray temporary files beside it.
    assert not list(cache.glob(".*.tmp"))


def test_arrays(dam):
    _, _, module, _, _ = dam
    s = ip.simulate(module, (0, 0.02), every=0.01, progress=False)
    assert s.dim == module.dim == 2
    assert isinstance(s.times, np.ndarray) and s.times.dtype == np.float64
    assert list(s.times) == [0.0, 0.01, 0.02]
    n = s.stats["n_fluid"] + s.stats["n_boundary"]
    for frame in s.frames + [s.final]:
        assert set(frame) == {"id", "kind", "x", "y", "vx", "vy", "rho", "p"}
        assert frame["id"].dtype == np.uint32 and frame["kind"].dtype == np.uint8
        for key in ("x", "y", "vx", "vy", "rho", "p"):
            assert frame[key].dtype == np.float64 and frame[key].shape == (n,)
        assert np.all(np.diff(frame["id"].astype(np.int64)) > 0)
        assert (frame["kind"] == 0).sum() == s.stats["n_fluid"]
    # No copy: each array views the solver's buffer, kept alive by a capsule.
    x = s.frames[1]["x"]
    assert not x.flags.owndata and type(x.base).__name__ == "PyCapsule"
    # The pressure is the equation of state's at the density (Tait, gamma 7, B = c0^2 rho0 / 7).
    c0, rho0 = s.stats["c0"], s.stats["rho0"]
    f = s.final
    np.testing.assert_allclose(f["p"], c0 ** 2 * rho0 / 7 * ((f["rho"] / rho0) ** 7 - 1), rtol=1e-9, atol=1e-6)


def test_initial_particles_are_the_solvers(dam):
    _, _, module, _, _ = dam
    fluid, walls = ip.initial_particles(module)
    assert fluid.shape == (2145, 2) and walls.shape[1] == 2 and walls.shape[0] > 0
    start = ip.simulate(module, (0, 0.01), progress=False).frames[0]
    k = start["kind"] == 0
    assert np.array_equal(fluid, np.column_stack([start["x"][k], start["y"][k]]))
    assert np.array_equal(walls, np.column_stack([start["x"][~k], start["y"][~k]]))
    # The water column of the scene: x in (0, 0.5), y in (0, 1).
    assert fluid[:, 0].min() > 0 and fluid[:, 0].max() < 0.5 and fluid[:, 1].max() < 1


def test_dt_is_an_upper_bound(dam):
    _, _, module, _, _ = dam
    free = ip.simulate(module, (0, 0.01), progress=False)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        small = ip.simulate(module, (0, 0.01), 2e-5, progress=False)
    # (the output clock may stretch a step by 1e-9 to land on an output time)
    assert small.stats["dt_max"] <= 2e-5 * (1 + 1e-9) and small.stats["steps"] >= 500
    assert free.stats["dt_max"] > 2e-5
    with pytest.warns(UserWarning, match=r"dt = 0.001 s exceeds the stable time step .* upper bound"):
        big = ip.simulate(module, (0, 0.01), 1e-3, progress=False)
    # Every step took the stable step: the run is the run without dt, to the bit.
    assert big.stats["steps"] == free.stats["steps"]
    assert np.array_equal(big.final["y"], free.final["y"])


@pytest.mark.parametrize("t_span, what", [
    ((0.1, 0.2), "start at t0 = 0"), ((0, -1), "after its start"), ((0, float("nan")), "finite"),
    ((0,), "pair"), ("0,1", "pair"), ((0, "x"), "number"), (None, "pair")])
def test_bad_t_span(dam, t_span, what):
    _, _, module, _, _ = dam
    with pytest.raises(ValueError, match=what):
        ip.simulate(module, t_span, progress=False)


def test_bad_arguments(dam):
    _, _, module, _, _ = dam
    with pytest.raises(ValueError, match="dt"):
        ip.simulate(module, (0, 0.01), dt=0, progress=False)
    with pytest.raises(ValueError, match="threads"):
        ip.simulate(module, (0, 0.01), threads=0, progress=False)
    # An option the solver refuses: its usage error, raised, exit status 1.
    with pytest.raises(ip.SolverError, match="--csv-fields has no effect without --csv") as e:
        ip.simulate(module, (0, 0.01), csv_fields=["p"], progress=False)
    assert e.value.exit_status == ip.EXIT_ERROR


def test_unstable_run_raises(tmp_path_factory, dam):
    _, _, _, _, cache = dam
    scene = SCENES / "unstable.mdsl"
    module = ip.build_module(pipeline.compile_to_cpp(scene.read_text(), str(scene))[0], "unstable",
                             cache_dir=cache)
    with pytest.raises(ip.SolverError, match=r"unstable: the run became unstable at step \d+") as e:
        ip.simulate(module, (0, 1.0), progress=False)
    assert e.value.exit_status == ip.EXIT_UNSTABLE
    assert e.value.stats["status"] == "unstable" and "density" in e.value.message
    # The interpreter lives on, and so does the module.
    assert ip.simulate(module, (0, 0.005), progress=False).stats["status"] == "ok"


def test_ctrl_c_stops_the_run_cleanly(dam):
    _, _, module, _, _ = dam
    timer = threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGINT))
    t0 = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            ip.simulate(module, (0, 5.0), progress=False)  # ~100 s if it ran to the end
    finally:
        timer.cancel()
    assert time.perf_counter() - t0 < 10
    # Python's own handler is still the one installed: the solver took nothing over.
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    assert ip.simulate(module, (0, 0.005), progress=False).stats["status"] == "ok"


def test_progress_bar_text_and_terminal_line():
    import io

    class Tty(io.StringIO):
        def isatty(self):
            return True

    out = Tty()
    bar = ProgressBar(2.0, label="dam", stream=out, notebook=False)
    bar.update(0.5, 2.0, 1e-4, 100, 1000)
    bar.done(2.0, 400, 1000)
    bar.close()
    text = out.getvalue()
    assert text.startswith("\rdam: t = 0.5000 / 2.0000 s [######..................]  25%")
    assert "\r" in text[1:] and "100%" in text and text.endswith("\n") and text.count("\n") == 1
    quiet = io.StringIO()
    ProgressBar(1.0, stream=quiet, notebook=False).close()  # nothing ran: nothing drawn
    assert quiet.getvalue() == ""


def test_progress_bar_in_a_notebook_without_ipython_display(monkeypatch):
    import builtins
    import io

    real_import = builtins.__import__

    def no_ipython(name, *args, **kwargs):
        if name.startswith("IPython"):
            raise ImportError(name)
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_ipython)
    out = io.StringIO()
    bar = ProgressBar(1.0, stream=out, notebook=True)
    bar.update(0.25, 1.0, 1e-4, 10, 100)
    bar.done(1.0, 40, 100)
    bar.close()
    lines = out.getvalue().splitlines()
    assert len(lines) == 2 and "25%" in lines[0] and "100%" in lines[1] and "\r" not in out.getvalue()


def test_max_steps_gives_the_end_state_as_final(dam):
    _, _, module, _, _ = dam
    s = ip.simulate(module, (0, T_END), max_steps=30, progress=False)
    assert s.stats["steps"] == 30 and list(s.times) == [0.0]
    assert s.final is not s.frames[-1] and np.all(np.diff(s.final["id"].astype(np.int64)) > 0)
    assert not np.array_equal(s.final["y"], s.frames[0]["y"])


def test_cache_key_and_concurrent_builds_without_a_compiler(tmp_path, monkeypatch):
    """The cache's bookkeeping with the compiler replaced by a stand-in (no C++ is compiled):
    two builds of the same code at once leave one whole module and no temporary file; other code
    is another module; a failed build raises BuildError with the compiler's message and leaves
    nothing behind."""
    import subprocess
    real_run = subprocess.run
    calls = []
    barrier = threading.Barrier(2, timeout=10)

    def fake_run(command, **kwargs):
        if "-shared" not in command:  # pkg-config, the compiler's --version: the real ones
            return real_run(command, **kwargs)
        calls.append(command)
        target = Path(command[command.index("-o") + 1])
        if "mdsl_BROKEN_" in command[command.index("-o") - 1]:
            return subprocess.CompletedProcess(command, 1, "", "error: this does not compile")
        if len(calls) <= 2:
            barrier.wait()  # both builds are under way at once
        target.write_bytes(b"module " + target.name.encode() * 1000)
        return subprocess.CompletedProcess(command, 0, "", "")

    monkeypatch.setattr(ip.subprocess, "run", fake_run)
    monkeypatch.setattr(ip, "_load", lambda name, path: (name, path.read_bytes()))
    results = []
    threads = [threading.Thread(target=lambda: results.append(ip.build_module("int x;", "s", cache_dir=tmp_path)))
               for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(calls) == 2 and len(results) == 2 and results[0][0] == results[1][0]
    modules = list(tmp_path.glob("mdsl_s_*.so"))
    assert len(modules) == 1 and modules[0].read_bytes().startswith(b"module ")
    # Each build wrote a name of its own, never the module's: a reader sees a whole file or none.
    outs = [c[c.index("-o") + 1] for c in calls]
    assert len(set(outs)) == 2 and str(modules[0]) not in outs
    assert not list(tmp_path.glob(".*"))  # no temporary file left
    ip.build_module("int x;", "s", cache_dir=tmp_path)
    assert len(calls) == 2 and not ip.last_build.built  # cached
    other = ip.build_module("int y;", "s", cache_dir=tmp_path)
    assert len(calls) == 3 and other[0] != results[0][0] and len(list(tmp_path.glob("mdsl_s_*.so"))) == 2
    with pytest.raises(ip.BuildError, match="this does not compile"):
        ip.build_module("BROKEN", "BROKEN", cache_dir=tmp_path)
    assert not list(tmp_path.glob("mdsl_BROKEN_*.so")) and not list(tmp_path.glob(".*"))


def test_3d_arrays_and_the_solvers_warnings(dam):
    """tests/scenes/unstable_3d.mdsl (300 fluid particles): water enters the hollow of a solid
    slab through its shell from t = 0.31 s (test_solver_runs.py); stopped at 0.35 s the run ends
    "ok", and what the standalone solver warns about on stderr comes as a Python warning."""
    _, _, _, _, cache = dam
    scene = SCENES / "unstable_3d.mdsl"
    module = ip.build_module(pipeline.compile_to_cpp(scene.read_text(), str(scene))[0], "unstable_3d",
                             cache_dir=cache)
    assert module.dim == 3
    with pytest.warns(UserWarning, match=r"passed through a wall.*'slab'"):
        s = ip.simulate(module, (0, 0.35), every=0.35, progress=False)
    assert s.dim == 3 and list(s.times) == [0.0, 0.35] and s.stats["wall_penetrations"] > 0
    n = s.stats["n_fluid"] + s.stats["n_boundary"]
    assert set(s.final) == {"id", "kind", "x", "y", "z", "vx", "vy", "vz", "rho", "p"}
    assert all(v.shape == (n,) for v in s.frames[0].values())
    # Fluid that left the domain (through the slab's hollow) is gone from the later frames.
    assert s.stats["n_removed"] > 0
    assert all(v.shape == (n - s.stats["n_removed"],) for v in s.final.values())
    assert np.all(np.diff(s.final["id"].astype(np.int64)) > 0)
    fluid, walls = ip.initial_particles(module)
    assert fluid.shape == (s.stats["n_fluid"], 3) and walls.shape == (s.stats["n_boundary"], 3)
    # The column 0.2 x 0.2 x 0.5 m at spacing 0.04 m, above the slab (its top at z = 0).
    assert fluid[:, 2].min() > 0 and fluid[:, 2].max() <= 0.5 and walls[:, 2].max() <= 0
