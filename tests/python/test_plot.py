"""mdsl-plot: reads the solver's snapshot layout (/fluid and /walls groups), finds a run's files
in order, and says what is wrong with input it cannot draw. (Real solver output is drawn in
test_e2e.py.)"""
from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest

from mdsl import plot


def write_snapshot(path: Path, time: float, n_fluid: int, n_walls: int, dim: int = 2) -> None:
    """A snapshot in the solver's layout; fluid values are positive, walls' negative."""
    with h5py.File(path, "w") as f:
        f.attrs["time"], f.attrs["step"], f.attrs["dim"] = time, 7, dim
        for kind, n, sign, first_id in (("fluid", n_fluid, 1.0, 0), ("walls", n_walls, -1.0, 1000)):
            g = f.create_group(kind)
            g["position"] = sign * np.arange(3 * n, dtype=float).reshape(n, 3)
            g["velocity"] = sign * np.ones((n, 3))
            g["density"] = sign * np.full(n, 1000.0)
            g["pressure"] = sign * np.arange(n, dtype=float)
            g["id"] = np.arange(first_id, first_id + n, dtype=np.uint32)
            g["kind"] = np.full(n, 0 if kind == "fluid" else 1, dtype=np.uint8)
            g["connectivity"] = np.arange(n, dtype=np.uint32)


def test_read_snapshot_joins_fluid_then_walls(tmp_path):
    write_snapshot(tmp_path / "s_00000.h5", 0.7, n_fluid=5, n_walls=3)
    data = plot.read_snapshot(tmp_path / "s_00000.h5")
    assert data["time"] == 0.7 and data["dim"] == 2 and data["n_fluid"] == 5
    assert data["position"].shape == (8, 3)
    assert list(data["kind"]) == [0] * 5 + [1] * 3
    assert np.all(data["density"][:5] > 0) and np.all(data["density"][5:] < 0)
    assert list(data["id"]) == [0, 1, 2, 3, 4, 1000, 1001, 1002]


def test_read_snapshot_with_an_empty_kind(tmp_path):
    write_snapshot(tmp_path / "s_00000.h5", 0.0, n_fluid=0, n_walls=4)
    data = plot.read_snapshot(tmp_path / "s_00000.h5")
    assert data["n_fluid"] == 0 and data["position"].shape == (4, 3)


def test_snapshot_files_in_number_order_of_one_run(tmp_path):
    for k in (2, 10, 100000, 0):  # 100000: six digits, after 00010 and not before it
        write_snapshot(tmp_path / f"run_{k:05d}.h5", float(k), 1, 1)
    for other in ("run_00003.h5.tmp", "run_00004.xmf", "run.h5", "notes_1.h5", "run_12.h5"):
        (tmp_path / other).write_text("x")
    names = [p.name for p in plot.snapshot_files(tmp_path)]
    assert names == ["run_00000.h5", "run_00002.h5", "run_00010.h5", "run_100000.h5"]
    assert plot.snapshot_files(tmp_path / "run.xdmf") == plot.snapshot_files(tmp_path)
    # The per-kind indexes name the same run's snapshots.
    assert plot.snapshot_files(tmp_path / "run_fluid.xdmf") == plot.snapshot_files(tmp_path)
    assert plot.snapshot_files(tmp_path / "run_walls.xdmf") == plot.snapshot_files(tmp_path)


def test_a_folder_of_two_runs_needs_the_xdmf(tmp_path, capsys):
    write_snapshot(tmp_path / "a_00000.h5", 0.0, 2, 1)
    write_snapshot(tmp_path / "b_00000.h5", 0.0, 3, 1)
    write_snapshot(tmp_path / "b_00001.h5", 0.5, 3, 1)
    assert plot.main([str(tmp_path)]) == 1
    assert "several runs (a, b)" in capsys.readouterr().err
    assert [p.name for p in plot.snapshot_files(tmp_path / "b.xdmf")] == ["b_00000.h5", "b_00001.h5"]


def test_main_draws_the_snapshot_nearest_the_time(tmp_path, capsys):
    for k, t in enumerate((0.0, 0.5, 1.0)):
        write_snapshot(tmp_path / f"s_{k:05d}.h5", t, 6, 4)
    png = tmp_path / "p.png"
    assert plot.main([str(tmp_path / "s.xdmf"), "-o", str(png), "--time", "0.4", "--color", "pressure"]) == 0
    assert png.stat().st_size > 1000
    assert capsys.readouterr().out.strip() == str(png)
    assert plot.pick(plot.snapshot_files(tmp_path), 0.4)[0].name == "s_00001.h5"


def write_flat_layout(folder: Path) -> None:
    """The layout of mdsl before the fluid and the walls had groups of their own."""
    with h5py.File(folder / "s_00000.h5", "w") as f:
        f["position"] = np.zeros((2, 3))


@pytest.mark.parametrize("make, message", [
    (lambda d: None, "no snapshots"),
    (write_flat_layout, "no /fluid and /walls groups"),
    (lambda d: (d / "s_00000.h5").write_text("not hdf5"), "s_00000.h5"),
])
def test_main_reports_what_it_cannot_draw(tmp_path, capsys, make, message):
    make(tmp_path)
    assert plot.main([str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("mdsl-plot: error: ") and message in err
    assert "Traceback" not in err
