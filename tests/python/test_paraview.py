"""The real client: ParaView (Debian's paraview and python3-paraview, under xvfb) opens the
solver's output the way a user does, with its default pick (OpenDataFile) and with each XDMF
reader by name, and must see one vertex cell per particle, the fluid and the walls apart, the
scheduled times exactly, and a picture with particles in it.

pvpython is a Python of its own, so it runs tests/python/paraview_probe.py in a subprocess and
this file checks the JSON it writes. Skipped where pvpython or xvfb-run is missing, unless
MDSL_REQUIRE_PARAVIEW=1 (as CI sets it): then a missing ParaView is a failure.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from conftest import EXAMPLES, SCENES

PROBE = Path(__file__).with_name("paraview_probe.py")
READERS = ("OpenDataFile", "XDMFReader", "Xdmf3ReaderS", "Xdmf3ReaderT")


def require_paraview() -> None:
    missing = [tool for tool in ("pvpython", "xvfb-run") if shutil.which(tool) is None]
    if not missing:
        return
    message = (f"ParaView is not installed ({', '.join(missing)} not found); "
               f"'make paraview-packages' installs it")
    if os.environ.get("MDSL_REQUIRE_PARAVIEW") == "1":
        pytest.fail(message + " (MDSL_REQUIRE_PARAVIEW=1 makes this a failure)")
    pytest.skip(message)


def probe(xdmf: Path, out: Path, pngs: bool, ends: bool = False, colour: str = "") -> dict:
    """What ParaView makes of `xdmf` (see paraview_probe.py). The path is absolute: Xdmf3 finds
    the .h5 files wrongly from a bare file name."""
    report = out / "probe.json"
    args = ["xvfb-run", "-a", "pvpython", str(PROBE), str(xdmf.resolve()), str(report)]
    if pngs:
        args += ["--pngs", str(out)]
    if ends:
        args.append("--ends")
    if colour:
        args += ["--colour", colour]
    for attempt in range(3):
        result = subprocess.run(args, capture_output=True, text=True, timeout=600,
                                env={**os.environ, "HOME": str(out)})  # ParaView's settings stay here
        # xvfb-run -a picks a display that is free when it looks; two started at once (another
        # test run on the machine) can pick the same one, and pvpython then aborts opening its
        # window. That is the machine, not the files: start again on another display.
        if not (result.returncode == 134 and "CreateAWindow" in result.stderr):
            break
        time.sleep(5 * (attempt + 1))
    assert result.returncode == 0 and report.exists(), (
        f"pvpython failed ({result.returncode}):\n{result.stdout[-3000:]}\n{result.stderr[-3000:]}")
    return json.loads(report.read_text())


def block_counts(h5_files):
    """(fluid, walls) particles of each snapshot, from the .h5 files."""
    counts = []
    for f in h5_files:
        with h5py.File(f) as h:
            counts.append((h["fluid/id"].shape[0], h["walls/id"].shape[0]))
    return counts


def check_reader(name: str, seen: dict, times, counts) -> None:
    """Every time probed, for one reader: the scheduled time exactly, two blocks in the order
    fluid, walls, each with one vertex cell per particle and the solver's particle count."""
    assert seen["times"] == times, name
    probed = [step["time"] for step in seen["steps"]]
    assert probed in (times, [times[0], times[-1]]), name
    if len(probed) < len(times):
        counts = [counts[0], counts[-1]]
    first_names = seen["steps"][0]["names"]
    for step, (n_fluid, n_walls) in zip(seen["steps"], counts):
        where = f"{name} ({seen['reader']}) at t = {step['time']}"
        # Block names stay the same over time: a block hidden or recoloured stays so.
        assert step["names"] == first_names, where
        blocks = [leaf for leaf in step["leaves"] if leaf and leaf["points"] > 0]
        assert [b["kind"] for b in blocks] == [[0, 0], [1, 1]], where
        for block, n in zip(blocks, (n_fluid, n_walls)):
            assert block["points"] == block["cells"] == n, where
            assert block["max_cell_size"] == 1 and block["each_point_once"], where


def non_background(png: Path):
    import matplotlib.image
    image = matplotlib.image.imread(png)[..., :3]
    return np.abs(image - 1.0).max(axis=-1) > 0.05  # the background is white


@pytest.fixture(scope="module")
def demo_run(build_solver, tmp_path_factory):
    """The demo dam break, 0.012 s: outputs at 0, 0.003, 0.006, 0.009 (3 x 0.003 in binary is
    0.009000000000000001) and 0.012."""
    require_paraview()
    tmp = tmp_path_factory.mktemp("paraview_demo")
    solver = build_solver(EXAMPLES / "dam_break.mdsl")
    _, stats = solver.run_with_stats(tmp, "--t-end", "0.012", "--every", "0.003", "--out", "out")
    return tmp, stats, probe(tmp / "out" / "dam_break.xdmf", tmp, pngs=True)


def test_every_reader_sees_vertex_cells_fluid_and_walls_and_the_times(demo_run):
    tmp, stats, seen = demo_run
    assert stats["status"] == "ok" and stats["n_removed"] == 0
    times = [0.0, 0.003, 0.006, 0.009, 0.012]
    h5 = sorted((tmp / "out").glob("dam_break_*.h5"))
    counts = block_counts(h5)
    assert counts == [(stats["n_fluid"], stats["n_boundary"])] * len(times)
    for name in READERS:
        check_reader(name, seen[name], times, counts)
    # What each reader calls the blocks: XDMFReader by name, Xdmf3ReaderT by position, and
    # ParaView's default pick (Xdmf3ReaderS) merges them into one block of two pieces.
    assert seen["XDMFReader"]["steps"][-1]["names"] == ["fluid", "walls"]
    assert seen["Xdmf3ReaderT"]["steps"][-1]["names"] == ["Block0", "Block1"]
    assert seen["OpenDataFile"]["reader"] == "Xdmf3ReaderS"


def test_the_default_view_shows_the_particles(demo_run):
    tmp, _, _ = demo_run
    drawn = non_background(tmp / "default.png")
    assert drawn.mean() > 0.02, "hardly any particles drawn"
    rows, cols = np.nonzero(drawn)
    # The walls are drawn too: the picture spans the tank (4 m x 4 m), not the 1 m x 2 m column.
    width, height = cols.max() - cols.min(), rows.max() - rows.min()
    assert 0.8 < width / height < 1.25


def test_fluid_coloured_by_pressure_with_the_walls_hidden(demo_run):
    """Hiding the walls block leaves the fluid alone, and the colour range is the fluid's, not
    the walls' (whose pressures reach far higher in a corner later in a run)."""
    tmp, _, seen = demo_run
    with h5py.File(sorted((tmp / "out").glob("dam_break_*.h5"))[-1]) as h:
        fluid, walls = h["fluid/pressure"][:], h["walls/pressure"][:]
    assert walls.max() > fluid.max()  # else the check below could not tell them apart
    low, high = seen["render"]["fluid_pressure"]["range"]
    assert low == pytest.approx(fluid.min(), rel=1e-9) and high == pytest.approx(fluid.max(), rel=1e-9)
    drawn = non_background(tmp / "fluid_pressure.png")
    rows, cols = np.nonzero(drawn)
    width, height = cols.max() - cols.min(), rows.max() - rows.min()
    assert 0.4 < width / height < 0.6  # the 1 m x 2 m column only
    import matplotlib.image
    colours = matplotlib.image.imread(tmp / "fluid_pressure.png")[..., :3][drawn]
    assert len(np.unique(np.round(colours, 2), axis=0)) > 20  # a colour map, not one colour


def test_the_fluid_index_shows_the_fluid_alone_in_every_reader(demo_run, tmp_path):
    """BASE_fluid.xdmf: what a user opens to colour the water. ParaView's default reader merges
    the two series of BASE.xdmf, so picking `pressure` there takes the walls' range too; here
    every reader sees the fluid only, and picking `pressure` gives the fluid's own range."""
    tmp, stats, _ = demo_run
    seen = probe(tmp / "out" / "dam_break_fluid.xdmf", tmp_path, pngs=True, colour="pressure")
    times = [0.0, 0.003, 0.006, 0.009, 0.012]
    h5 = sorted((tmp / "out").glob("dam_break_*.h5"))
    for name in READERS:
        assert seen[name]["times"] == times, name
        for step in seen[name]["steps"]:
            blocks = [leaf for leaf in step["leaves"] if leaf and leaf["points"] > 0]
            assert [b["kind"] for b in blocks] == [[0, 0]], name
            assert blocks[0]["points"] == blocks[0]["cells"] == stats["n_fluid"], name
    with h5py.File(h5[-1]) as h:
        fluid, walls = h["fluid/pressure"][:], h["walls/pressure"][:]
    assert walls.max() > fluid.max()
    low, high = seen["render"]["colour"]["range"]
    assert low == pytest.approx(fluid.min(), rel=1e-9) and high == pytest.approx(fluid.max(), rel=1e-9)
    drawn = non_background(tmp_path / "colour.png")
    rows, cols = np.nonzero(drawn)
    assert 0.4 < (cols.max() - cols.min()) / (rows.max() - rows.min()) < 0.6  # the column only
    # The walls' series alone, likewise.
    walls_seen = probe(tmp / "out" / "dam_break_walls.xdmf", tmp_path, pngs=False, ends=True)
    for name in READERS:
        blocks = [leaf for leaf in walls_seen[name]["steps"][-1]["leaves"] if leaf and leaf["points"] > 0]
        assert [b["kind"] for b in blocks] == [[1, 1]], name
        assert blocks[0]["points"] == blocks[0]["cells"] == stats["n_boundary"], name


def test_readers_follow_the_groups_of_a_long_series(build_solver, tmp_path):
    """102 snapshots: the index includes the group 0-99 (itself of ten groups of ten) and two
    single snapshots; every reader must see all 102 times, exactly k / 10000."""
    require_paraview()
    solver = build_solver(EXAMPLES / "seed_dam_break.mdsl")
    _, stats = solver.run_with_stats(tmp_path, "--t-end", "0.0101", "--every", "0.0001", "--out", "out")
    out = tmp_path / "out"
    assert (out / "dam_break_00000-00099.xmf").exists()
    assert (out / "dam_break_00090-00099.xmf").exists()
    seen = probe(out / "dam_break.xdmf", tmp_path, pngs=False, ends=True)
    times = [k / 10000 for k in range(102)]
    counts = block_counts(sorted(out.glob("dam_break_*.h5")))
    assert counts[0] == (stats["n_fluid"], stats["n_boundary"])
    for name in READERS:
        check_reader(name, seen[name], times, counts)


def test_every_reader_opens_compressed_snapshots(build_solver, tmp_path):
    """--compress (chunked, deflated datasets): ParaView's HDF5 inflates them, in every reader."""
    require_paraview()
    solver = build_solver(EXAMPLES / "dam_break.mdsl")
    _, stats = solver.run_with_stats(tmp_path, "--t-end", "0.006", "--every", "0.003", "--out", "out",
                                     "--compress", "4")
    h5 = sorted((tmp_path / "out").glob("dam_break_*.h5"))
    with h5py.File(h5[-1]) as f:
        assert f["fluid/position"].compression == "gzip"
    seen = probe(tmp_path / "out" / "dam_break.xdmf", tmp_path, pngs=False)
    counts = block_counts(h5)
    assert counts == [(stats["n_fluid"], stats["n_boundary"])] * 3
    for name in READERS:
        check_reader(name, seen[name], [0.0, 0.003, 0.006], counts)
