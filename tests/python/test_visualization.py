"""mechanics_dsl.visualization and mechanics_dsl.plots: animations with one frame per output time
(GIF read back with Pillow; mp4 only where ffmpeg exists), the dam-break front and height against
a hand count on particles placed by hand, the Martin & Moyce (1952) points as the file holds
them, energies and mass of particles whose values are known exactly, and a real solver's CSV and
HDF5 output read alike."""
from __future__ import annotations

import math
import re
import shutil
import subprocess
import warnings
from pathlib import Path
from types import SimpleNamespace

import h5py
import numpy as np
import pytest
from PIL import Image

from mechanics_dsl import plots, visualization
from mechanics_dsl.visualization import FFmpegMissingWarning, MechanicsVisualizer

REPO = Path(__file__).resolve().parents[2]
G = 9.81
# Animations made only to look at their data are never rendered; matplotlib says so when they go.
pytestmark = pytest.mark.filterwarnings("ignore:Animation was deleted without rendering")


# --- synthetic outputs ----------------------------------------------------------------------------
def write_csv(path: Path, frames, extra=()):
    """frames: list of (t, rows), rows a list of dicts with id, x, y (, z), rho and `extra`."""
    dim = 3 if "z" in frames[0][1][0] else 2
    cols = ["id", "x", "y"] + (["z"] if dim == 3 else []) + ["rho", *extra]
    lines = [",".join(["t", *cols])]
    for t, rows in frames:
        for r in sorted(rows, key=lambda r: r["id"]):
            lines.append(",".join([repr(t)] + [repr(r.get(c, 1000.0)) for c in cols]))
    path.write_text("\n".join(lines) + "\n")
    return path


def column(a=0.4, h=0.8, dx=0.1):
    """A lattice column a wide and h high standing on y = 0 against x = 0, as mdsl fills it."""
    rows, k = [], 0
    for j in range(round(h / dx)):
        for i in range(round(a / dx)):
            rows.append({"id": k, "x": (i + 0.5) * dx, "y": (j + 0.5) * dx})
            k += 1
    return rows


def solution(frames, dim=2, stats=None):
    """A stand-in for the Solution of simulate_sph (the brief's contract)."""
    return SimpleNamespace(times=np.array([t for t, _ in frames], dtype=float),
                           frames=[f for _, f in frames], final=frames[-1][1], stats=stats or {}, dim=dim)


def frame(kind, **cols):
    n = len(kind)
    out = {"id": np.arange(n), "kind": np.asarray(kind, dtype=np.uint8)}
    out.update({k: np.asarray(v, dtype=float) for k, v in cols.items()})
    return out


def write_snapshots(folder: Path, base: str, times, n_fluid=6, n_walls=4):
    """HDF5 snapshots in the layout of include/mdsl/io/hdf5_snapshots.hpp, fluid moving right."""
    folder.mkdir(exist_ok=True)
    for k, t in enumerate(times):
        with h5py.File(folder / f"{base}_{k:05d}.h5", "w") as f:
            f.attrs["time"], f.attrs["step"], f.attrs["dim"] = t, k, 2
            for kind, n, first in (("fluid", n_fluid, 0), ("walls", n_walls, 100)):
                g = f.create_group(kind)
                pos = np.zeros((n, 3))
                pos[:, 0] = np.arange(n) * 0.1 + (t if kind == "fluid" else 0.0)
                pos[:, 1] = 0.05 if kind == "fluid" else -0.05
                g["position"] = pos
                g["velocity"] = np.tile([1.0, 0.0, 0.0], (n, 1)) * (kind == "fluid")
                g["density"] = np.full(n, 1000.0)
                g["pressure"] = np.arange(n, dtype=float) + 10 * k
                g["id"] = np.arange(first, first + n, dtype=np.uint32)
                g["kind"] = np.full(n, 0 if kind == "fluid" else 1, dtype=np.uint8)
                g["connectivity"] = np.arange(n, dtype=np.uint32)


def gif_frames(path) -> int:
    with Image.open(path) as im:
        return im.n_frames


# --- animations -----------------------------------------------------------------------------------
def test_mp4_without_ffmpeg_falls_back_to_a_gif_with_one_frame_per_output_time(tmp_path, monkeypatch):
    monkeypatch.setattr(visualization, "_ffmpeg_available", lambda: False)
    rows = column()
    frames = []
    for k in range(5):
        frames.append((0.01 * k, [{**r, "x": r["x"] + 0.02 * k, "rho": 1000.0 + k} for r in rows]))
    csv = write_csv(tmp_path / "dam_break.csv", frames)
    viz = MechanicsVisualizer()
    anim = viz.animate_fluid_from_csv(csv, title="Dam Break Simulation")
    with pytest.warns(FFmpegMissingWarning) as record:
        written = viz.save_animation_to_file(anim, tmp_path / "dam_break.mp4", fps=30)
    message = str(record[0].message)
    assert written == str(tmp_path / "dam_break.gif")
    assert "ffmpeg" in message and "apt-get install ffmpeg" in message and written in message
    assert not (tmp_path / "dam_break.mp4").exists()
    assert gif_frames(written) == 5
    np.testing.assert_array_equal(anim.times, [0.0, 0.01, 0.02, 0.03, 0.04])


@pytest.mark.skipif(shutil.which("ffmpeg") is None, reason="ffmpeg not installed: the mp4 path cannot be exercised here")
def test_mp4_with_ffmpeg_has_one_frame_per_output_time(tmp_path):
    frames = [(0.01 * k, [{**r, "y": r["y"] - 0.01 * k} for r in column()]) for k in range(7)]
    anim = MechanicsVisualizer().animate_fluid_from_csv(write_csv(tmp_path / "r.csv", frames))
    with warnings.catch_warnings():
        warnings.simplefilter("error", FFmpegMissingWarning)
        written = MechanicsVisualizer().save_animation_to_file(anim, tmp_path / "r.mp4", fps=10)
    assert written == str(tmp_path / "r.mp4") and not (tmp_path / "r.gif").exists()
    # Decode every frame (ffmpeg alone: ffprobe does not come with every ffmpeg) and count them.
    decoded = subprocess.run(["ffmpeg", "-nostdin", "-v", "info", "-i", written, "-map", "0:v:0", "-f", "null", "-"],
                             capture_output=True, text=True, check=True)
    counts = re.findall(r"frame=\s*(\d+)", decoded.stderr)
    assert counts and int(counts[-1]) == 7


def test_hdf5_animation_has_the_walls_and_a_frame_per_snapshot(tmp_path):
    write_snapshots(tmp_path / "out", "tank", [0.0, 0.1, 0.2, 0.3])
    viz = MechanicsVisualizer()
    for source in (tmp_path / "out", tmp_path / "out" / "tank.xdmf", tmp_path / "out" / "tank_fluid.xdmf"):
        anim = viz.animate_fluid_from_hdf5(source, color="p")
        assert len(anim.times) == 4
    assert set(np.unique(anim.run.frames[0]["kind"])) == {0, 1}
    written = viz.save_animation_to_file(anim, tmp_path / "tank.gif", fps=5)
    assert written == str(tmp_path / "tank.gif") and gif_frames(written) == 4
    # The last frame shows the last snapshot: the fluid moved by 0.3 m.
    anim._func(3)
    fluid_sc = anim._fig.axes[0].collections[1]
    np.testing.assert_allclose(fluid_sc.get_offsets()[:, 0], np.arange(6) * 0.1 + 0.3)
    np.testing.assert_allclose(fluid_sc.get_array(), np.arange(6) + 30.0)


@pytest.mark.parametrize("view", [None, "xy", "3d"])
def test_3d_solution_animation(tmp_path, view):
    kinds = [0, 0, 0, 1]
    frames = [(0.05 * k, frame(kinds, x=[0.1, 0.2, 0.3, 0.0], y=[0.1] * 4, z=[0.1 + 0.01 * k, 0.2, 0.3, 0.0],
                               vx=[k, 0, 0, 0], vy=[0] * 4, vz=[0] * 4, rho=[1000] * 4, p=[0] * 4))
              for k in range(3)]
    anim = MechanicsVisualizer().animate_fluid(solution(frames, dim=3), color="speed", view=view)
    written = MechanicsVisualizer().save_animation_to_file(anim, tmp_path / "c.gif", fps=10)
    assert gif_frames(written) == 3


def test_bad_inputs_say_what_is_wrong(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("time,x,y\n0,1,2\n")
    with pytest.raises(ValueError, match="t,id,x,y"):
        MechanicsVisualizer().animate_fluid_from_csv(bad)
    csv = write_csv(tmp_path / "r.csv", [(0.0, column())])
    with pytest.raises(ValueError, match="--csv-fields"):
        MechanicsVisualizer().animate_fluid_from_csv(csv, color="p")
    with pytest.raises(ValueError, match="3D"):
        MechanicsVisualizer().animate_fluid_from_csv(csv, view="xz")
    with pytest.raises(ValueError, match="no snapshots"):
        MechanicsVisualizer().animate_fluid_from_hdf5(tmp_path)


# --- the dam break: front and height ---------------------------------------------------------------
def dam_break_csv(tmp_path):
    """Column a = 0.4, H0 = 0.8 (n^2 = 2), dx = 0.1. At t = 0.05 one particle has run out to
    x = 1.25 and the first column (x = 0.05) keeps its lowest 5 particles only (top centre
    y = 0.45); a particle of the second column at y = 0.75 is outside the wall band."""
    start = column()
    later = []
    for r in start:
        r = dict(r)
        if r["id"] == 3:                      # the bottom row's last particle runs ahead
            r["x"], r["y"] = 1.25, 0.05
        if abs(r["x"] - 0.05) < 1e-9 and r["y"] > 0.5:
            r["x"] = 0.55                     # the first column's top leaves the wall
        later.append(r)
    return write_csv(tmp_path / "dam.csv", [(0.0, start), (0.05, later)])


def test_front_and_height_by_hand(tmp_path):
    m = plots.dam_break_measures(dam_break_csv(tmp_path))
    assert m["dx"] == pytest.approx(0.1)
    assert m["x_wall"] == pytest.approx(0.0, abs=1e-12) and m["floor"] == pytest.approx(0.0, abs=1e-12)
    assert m["a"] == pytest.approx(0.4) and m["H0"] == pytest.approx(0.8) and m["n2"] == pytest.approx(2.0)
    np.testing.assert_allclose(m["front"], [0.4, 1.25 + 0.05])
    np.testing.assert_allclose(m["height"], [0.8, 0.45 + 0.05])
    np.testing.assert_allclose(m["Z"], [1.0, 1.3 / 0.4])
    np.testing.assert_allclose(m["T"], [0.0, 0.05 * math.sqrt(2 * G / 0.4)])    # T = t sqrt(2g/a), n^2 = 2
    np.testing.assert_allclose(m["tau"], [0.0, 0.05 * math.sqrt(G / 0.4)])
    np.testing.assert_allclose(m["eta"], [1.0, 0.5 / 0.8])
    # Given a and the wall, the same particles give the same front in metres.
    m2 = plots.dam_break_measures(dam_break_csv(tmp_path), a=1.0, x_wall=-0.1, spacing=0.1)
    np.testing.assert_allclose(m2["front"], [0.5, 1.4])
    np.testing.assert_allclose(m2["Z"], [0.5, 1.4])


def martin_moyce_file() -> Path:
    path = plots.find_reference()
    assert path is not None, "the package carries mechanics_dsl/data/martin_moyce_1952_front_n2.csv"
    return path


def test_martin_moyce_points_are_the_files(tmp_path):
    ref = martin_moyce_file()
    table = np.loadtxt(ref, delimiter=",", comments="#", skiprows=3)   # 2 comment lines + the header
    assert ref.read_text().splitlines()[2] == "T,Z,tau" and table.shape == (15, 3)
    fig = plots.plot_dam_break(dam_break_csv(tmp_path), path=tmp_path / "front.png")
    assert (tmp_path / "front.png").stat().st_size > 0
    ax_front = fig.axes[0]
    mm = [ln for ln in ax_front.lines if ln.get_label().startswith("Martin & Moyce")]
    assert len(mm) == 1
    np.testing.assert_array_equal(mm[0].get_xdata(), table[:, 0])
    np.testing.assert_array_equal(mm[0].get_ydata(), table[:, 1])
    sim = [ln for ln in ax_front.lines if ln.get_label() == "mdsl"][0]
    np.testing.assert_allclose(sim.get_ydata(), [1.0, 3.25])
    height = fig.axes[1].lines[0]
    np.testing.assert_allclose(height.get_ydata(), [1.0, 0.625])
    # Left off on request; a missing file is said, not silent.
    fig = plots.plot_dam_break(dam_break_csv(tmp_path), reference=False)
    assert not [ln for ln in fig.axes[0].lines if ln.get_label().startswith("Martin")]
    monkey_dir = tmp_path / "nowhere"
    monkey_dir.mkdir()
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(plots, "find_reference", lambda *a, **k: None)
        with pytest.warns(UserWarning, match="not found"):
            plots.plot_dam_break(dam_break_csv(tmp_path))


# --- energy and mass ---------------------------------------------------------------------------------
def test_energy_and_mass_of_particles_with_known_values(tmp_path):
    # Three fluid particles of 2 kg at rest at y = 0.1, 0.2, 0.5 and a wall particle that must not count.
    f0 = frame([0, 0, 0, 1], x=[0, 1, 2, 3], y=[0.1, 0.2, 0.5, 9.0], vx=[0, 0, 0, 5], vy=[0, 0, 0, 5],
               rho=[1000] * 4, p=[0] * 4)
    # Then the first moves at (1, 2) m/s, the third has left (removed), heights lower by 0.1.
    f1 = frame([0, 0, 1], x=[0, 1, 3], y=[0.0, 0.1, 9.0], vx=[1, 0, 5], vy=[2, 0, 5], rho=[1000] * 3, p=[0] * 3)
    sol = solution([(0.0, f0), (0.1, f1)], stats={"mass_initial": 6.0, "n_fluid": 3})
    e = plots.energy_measures(sol)
    assert e["particle_mass"] == 2.0
    np.testing.assert_allclose(e["potential"], [2 * G * 0.8, 2 * G * 0.1])
    np.testing.assert_allclose(e["kinetic"], [0.0, 0.5 * 2 * 5])
    np.testing.assert_allclose(e["mass"], [6.0, 4.0])
    np.testing.assert_allclose(plots.energy_measures(sol, reference_height=0.1, g=10.0)["potential"],
                               [2 * 10 * 0.5, 2 * 10 * (-0.1)])
    fig = MechanicsVisualizer().plot_energy(sol, path=tmp_path / "energy.png")
    assert (tmp_path / "energy.png").stat().st_size > 0
    lines = {ln.get_label(): ln for ln in fig.axes[0].lines}
    np.testing.assert_allclose(lines["potential"].get_ydata(), [0.0, 2 * G * (0.1 - 0.8)])
    np.testing.assert_allclose(lines["kinetic"].get_ydata(), [0.0, 5.0])
    np.testing.assert_allclose(fig.axes[1].lines[0].get_ydata(), [6.0, 4.0])


def test_energy_needs_the_particle_mass_and_says_where_velocities_are_missing(tmp_path):
    csv = write_csv(tmp_path / "r.csv", [(0.0, column()), (0.1, column())])
    with pytest.raises(ValueError, match="particle_mass"):
        plots.energy_measures(csv)
    e = plots.energy_measures(csv, particle_mass=10.0)
    assert np.all(np.isnan(e["kinetic"]))
    np.testing.assert_allclose(e["potential"], 10.0 * G * sum(r["y"] for r in column()))
    with pytest.warns(UserWarning, match="no velocities"):
        plots.plot_energy(csv, particle_mass=10.0)


# --- the final state ---------------------------------------------------------------------------------
def test_final_state_colours_the_fluid_and_greys_the_walls(tmp_path):
    f0 = frame([0, 0, 1, 1], x=[0, 1, 2, 3], y=[0] * 4, vx=[0] * 4, vy=[0] * 4, rho=[1000] * 4, p=[0] * 4)
    f1 = frame([0, 0, 1, 1], x=[0, 1, 2, 3], y=[0] * 4, vx=[3, 0, 0, 0], vy=[4, 1, 0, 0], rho=[1000] * 4,
               p=[5.0, 7.0, 1e6, 1e6])
    sol = solution([(0.0, f0), (0.5, f1)])
    fig = MechanicsVisualizer().plot_final_state(sol, "p", path=tmp_path / "p.png")
    assert (tmp_path / "p.png").stat().st_size > 0
    walls, fluid = fig.axes[0].collections[:2]
    np.testing.assert_allclose(fluid.get_array(), [5.0, 7.0])       # the walls' 1e6 Pa are not on the scale
    assert len(walls.get_offsets()) == 2 and walls.get_array() is None
    assert "t = 0.500 s" in fig.axes[0].get_title()
    fig = plots.plot_final_state(sol, "speed", time=0.4)
    np.testing.assert_allclose(fig.axes[0].collections[1].get_array(), [5.0, 1.0])


# --- a real run: the solver's CSV and its HDF5 snapshots read alike ----------------------------------
SMALL_DAM = r"""
\system{viz_dam}
\region{column}{rectangle}
\constraint{x}{0, 0.1}
\constraint{y}{0, 0.2}
\region{floor}{line}
\constraint{x}{0, 0.4}
\constraint{y}{0, 0}
\region{left_wall}{line}
\constraint{x}{0, 0}
\constraint{y}{0, 0.4}
\fluid{water}{column}
\density{1000}
\smoothing{0.013}
\spacing{0.01}
\boundary{floor}
\boundary{left_wall}
\parameter{g}{9.81}
\endtime{0.05}
\output{0.01}
"""


def test_a_solver_run_animates_and_plots_from_csv_and_hdf5(build_scene, tmp_path):
    solver = build_scene(SMALL_DAM, "viz_dam")
    _, stats = solver.run_with_stats(tmp_path, "--csv", "run.csv", "--csv-fields", "vx,vy,p", "--out", "out",
                                     "--threads", "1")
    csv, h5 = plots.load_run(tmp_path / "run.csv"), plots.load_run(tmp_path / "out")
    assert len(csv.times) == len(h5.times) == 6
    np.testing.assert_array_equal(csv.times, h5.times)
    for i in range(6):
        c, h = csv.fluid(i), h5.fluid(i)
        for k in ("x", "y", "vx", "vy", "p", "rho"):
            np.testing.assert_allclose(c[k], h[k], rtol=1e-8, atol=1e-12)
    mc = plots.dam_break_measures(csv)
    mh = plots.dam_break_measures(h5)
    np.testing.assert_allclose(mc["Z"], mh["Z"], rtol=1e-8)
    assert mc["a"] == pytest.approx(0.1) and mc["H0"] == pytest.approx(0.2) and mc["dx"] == pytest.approx(0.01)
    assert np.all(np.diff(mc["front"]) >= 0) and mc["front"][-1] > mc["front"][0]   # the surge runs out
    e = plots.energy_measures(h5, particle_mass=stats["mass_initial"] / stats["n_fluid"])
    assert e["potential"][-1] < e["potential"][0] and e["kinetic"][-1] > e["kinetic"][0] == 0.0
    assert e["mass"][-1] == pytest.approx(stats["mass_final"])
    viz = MechanicsVisualizer()
    for anim in (viz.animate_fluid_from_csv(tmp_path / "run.csv", color="p"),
                 viz.animate_fluid_from_hdf5(tmp_path / "out" / "viz_dam.xdmf")):
        assert gif_frames(viz.save_animation_to_file(anim, tmp_path / "a.gif", fps=10)) == 6


def test_3d_side_view_leaves_off_the_walls_in_front_of_the_fluid():
    # Fluid at y = 0.05 .. 0.15 (spacing 0.1 in x and y); a floor particle under it at y = 0.1 stays,
    # a side-wall particle at y = -0.05 (outside 0.05 - dx/2 .. 0.15 + dx/2) would cover it: left off.
    f = frame([0, 0, 0, 0, 1, 1], x=[0.05, 0.15, 0.05, 0.15, 0.1, 0.1], y=[0.05, 0.05, 0.15, 0.15, 0.1, -0.05],
              z=[0.05] * 4 + [-0.05, 0.05], vx=[0] * 6, vy=[0] * 6, vz=[0] * 6, rho=[1000] * 6, p=[0] * 6)
    anim = MechanicsVisualizer().animate_fluid(solution([(0.0, f)], dim=3), color="rho")
    walls = anim._fig.axes[0].collections[0]
    np.testing.assert_allclose(walls.get_offsets(), [[0.1, -0.05]])    # (x, z) of the floor particle
    top = MechanicsVisualizer().animate_fluid(solution([(0.0, f)], dim=3), color="rho", view="xy")
    assert len(top._fig.axes[0].collections[0].get_offsets()) == 1      # the one at z = 0.05


def test_gif_frames_taken_from_the_canvas_equal_those_savefig_draws(tmp_path):
    from matplotlib.animation import PillowWriter
    frames = [(0.01 * k, [{**r, "x": r["x"] + 0.03 * k, "rho": 1000.0 + 3 * k} for r in column()]) for k in range(4)]
    csv = write_csv(tmp_path / "r.csv", frames)
    got = {}
    for name, writer in (("savefig", PillowWriter), ("canvas", visualization._CanvasPillowWriter)):
        anim = MechanicsVisualizer().animate_fluid_from_csv(csv)
        assert name == "savefig" or isinstance(visualization._gif_writer(anim, 10, None), writer)
        w = writer(fps=10)
        w.finish = lambda: None          # keep the frames, write no file
        anim.save(str(tmp_path / "unused.gif"), writer=w)
        got[name] = [np.array(f.convert("RGBA")) for f in w._frames]
    assert len(got["savefig"]) == len(got["canvas"]) == 4
    for a, b in zip(got["savefig"], got["canvas"]):
        np.testing.assert_array_equal(a, b)
    assert not np.array_equal(got["canvas"][0], got["canvas"][3])      # the frames do move


def test_3d_final_state_side_view_leaves_off_the_walls_in_front():
    f = frame([0, 0, 0, 0, 1, 1], x=[0.05, 0.15, 0.05, 0.15, 0.1, 0.1], y=[0.05, 0.05, 0.15, 0.15, 0.1, -0.05],
              z=[0.05] * 4 + [-0.05, 0.05], vx=[0] * 6, vy=[0] * 6, vz=[0] * 6, rho=[1000] * 6,
              p=[1.0, 2.0, 3.0, 4.0, 9.0, 9.0])
    fig = plots.plot_final_state(solution([(0.0, f)], dim=3), "p")
    walls, fluid = fig.axes[0].collections[:2]
    np.testing.assert_allclose(walls.get_offsets(), [[0.1, -0.05]])
    np.testing.assert_allclose(fluid.get_array(), [1.0, 2.0, 3.0, 4.0])
