"""Plots a user wants without writing them, from any of mdsl's outputs.

    from mechanics_dsl import plots
    plots.plot_final_state(solution, color='p', path='final.png')     # or a CSV path, an output folder
    plots.plot_dam_break(solution, path='front.png')                  # surge front + column height
    plots.plot_energy(solution, path='energy.png')                    # kinetic, potential, mass

Every plot accepts
  - a Solution of `PhysicsCompiler.simulate_sph` (anything with `.times` and `.frames`, the
    frames dicts of NumPy arrays 'id', 'kind', 'x', 'y'[, 'z'], 'vx', 'vy'[, 'vz'], 'rho', 'p');
  - the seed's CSV (`export_particles`, or the solver's --csv): `t,id,x,y,rho` (3D `t,id,x,y,z,rho`)
    and any extra columns (vx, vy, vz, p, speed, kind), fluid particles only, one block per time;
  - an mdsl output folder, its .xdmf index or one .h5 snapshot (HDF5 snapshots, read with the
    helpers of `mdsl.plot`, the layout of include/mdsl/io/hdf5_snapshots.hpp);
and returns a matplotlib Figure on the Agg canvas (no display needed; in a notebook the Figure
shows itself), saved to `path` when one is given. `load_run` turns any of them into a `Run`.

The vertical axis is y in 2D and z in 3D, gravity points down it (as in mdsl's scenes).
"""
from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

#: The Martin & Moyce (1952) surge-front table (n^2 = 2), in the project's reference data.
MARTIN_MOYCE_FILE = "martin_moyce_1952_front_n2.csv"
#: Environment variable naming the reference-data folder when it is not found beside the repo.
REFERENCE_ENV = "MDSL_REFERENCE_DATA"


# --- the data -----------------------------------------------------------------------------------
@dataclass
class Run:
    """A run's output times and one dict of NumPy arrays per time (the Solution's frame layout:
    'id', 'kind', 'x', 'y'[, 'z'], and whatever else the source holds of 'vx', 'vy'[, 'vz'],
    'rho', 'p', 'speed'). A CSV holds fluid particles only; the other sources hold the walls too."""
    times: np.ndarray
    frames: List[Dict[str, np.ndarray]]
    dim: int
    stats: Dict[str, Any] = field(default_factory=dict)
    name: str = "run"

    @property
    def vertical(self) -> str:
        return "y" if self.dim == 2 else "z"

    def fluid(self, i: int) -> Dict[str, np.ndarray]:
        """Frame i, fluid rows only."""
        frame = self.frames[i]
        keep = np.asarray(frame["kind"]) == 0
        return {k: np.asarray(v)[keep] for k, v in frame.items()}


Source = Union[Run, str, os.PathLike, Any]


def load_run(source: Source) -> Run:
    """A Run from a Solution, a seed-format CSV path, or an mdsl output folder / .xdmf / .h5."""
    if isinstance(source, Run):
        return source
    if hasattr(source, "frames") and hasattr(source, "times"):
        frames = list(source.frames)
        dim = int(getattr(source, "dim", 3 if frames and "z" in frames[0] else 2))
        stats = dict(getattr(source, "stats", None) or {})
        return Run(np.asarray(source.times, dtype=float), frames, dim, stats,
                   str(stats.get("scene", "solution")))
    path = Path(source)
    if path.suffix.lower() == ".csv":
        return read_csv(path)
    if path.is_dir() or path.suffix in (".xdmf", ".h5"):
        return read_hdf5(path)
    raise ValueError(f"cannot read '{path}': give a Solution, a .csv file (t,id,x,y,rho), or an mdsl "
                     f"output folder, .xdmf or .h5 snapshot")


def read_csv(path: Union[str, os.PathLike]) -> Run:
    """The seed's CSV: a header `t,id,x,y,rho` (or `t,id,x,y,z,rho`) and extra columns, one block
    of rows per output time (a block ends where t changes)."""
    path = Path(path)
    with open(path) as f:
        header = f.readline().strip()
    names = [n.strip() for n in header.split(",")]
    if names[:2] != ["t", "id"] or "x" not in names or "y" not in names:
        raise ValueError(f"'{path}': the header is {header!r}; the seed's CSV starts with t,id,x,y "
                         f"(t,id,x,y,rho in 2D, t,id,x,y,z,rho in 3D)")
    if len(set(names)) != len(names):
        raise ValueError(f"'{path}': the header {header!r} names a column twice")
    table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if table.size and table.shape[1] != len(names):
        raise ValueError(f"'{path}': {table.shape[1]} values a row for {len(names)} columns")
    dim = 3 if "z" in names else 2
    col = {n: table[:, k] for k, n in enumerate(names)}
    t = col.get("t", np.zeros(0))
    starts = np.concatenate([[0], np.flatnonzero(np.diff(t) != 0) + 1]) if t.size else np.zeros(0, int)
    ends = np.concatenate([starts[1:], [t.size]]) if t.size else np.zeros(0, int)
    frames = []
    for a, b in zip(starts, ends):
        frame = {n: col[n][a:b] for n in names if n != "t"}
        frame["id"] = frame["id"].astype(np.int64)
        frame["kind"] = frame["kind"].astype(np.uint8) if "kind" in frame else np.zeros(b - a, np.uint8)
        frames.append(frame)
    return Run(t[starts].copy(), frames, dim, {}, path.stem)


def read_hdf5(path: Union[str, os.PathLike]) -> Run:
    """mdsl's HDF5 snapshots (a folder, its .xdmf, or one .h5) with mdsl.plot's readers."""
    from mdsl import plot as mdsl_plot

    files = mdsl_plot.snapshot_files(Path(path))
    if not files:
        raise ValueError(f"no snapshots (*_NNNNN.h5) found at '{path}'")
    times, frames, dim = [], [], 2
    for file in files:
        s = mdsl_plot.read_snapshot(file)
        dim = s["dim"]
        axes = "xyz"[:dim]
        frame = {"id": s["id"].astype(np.int64), "kind": s["kind"].astype(np.uint8),
                 "rho": s["density"], "p": s["pressure"]}
        for k, a in enumerate(axes):
            frame[a] = s["position"][:, k]
            frame["v" + a] = s["velocity"][:, k]
        frames.append(frame)
        times.append(s["time"])
    name = files[0].stem.rsplit("_", 1)[0]
    return Run(np.asarray(times, dtype=float), frames, dim, {}, name)


_ALIASES = {"pressure": "p", "density": "rho", "velocity": "speed"}
_LABELS = {"p": "pressure [Pa]", "rho": "density [kg/m³]", "speed": "speed [m/s]",
           "vx": "vx [m/s]", "vy": "vy [m/s]", "vz": "vz [m/s]", "x": "x [m]", "y": "y [m]",
           "z": "z [m]", "id": "particle id"}


def quantity(frame: Dict[str, np.ndarray], name: str, dim: int) -> np.ndarray:
    """One per-particle quantity of a frame: a column it holds, or 'speed' from its velocities."""
    key = _ALIASES.get(name, name)
    if key in frame:
        return np.asarray(frame[key], dtype=float)
    vel = ["v" + a for a in "xyz"[:dim]]
    if key == "speed" and all(v in frame for v in vel):
        return np.sqrt(sum(np.asarray(frame[v], dtype=float) ** 2 for v in vel))
    have = sorted(k for k in frame if k not in ("kind",)) + (["speed"] if all(v in frame for v in vel) else [])
    hint = ""
    if key in ("p", "speed", "vx", "vy", "vz"):
        hint = (f"; a CSV has it when written with extra columns (solver: --csv-fields "
                f"{'vx,vy' if dim == 2 else 'vx,vy,vz'},p; export_particles(path, fields=...)), the "
                f"HDF5 snapshots and the Solution always have it")
    raise ValueError(f"no '{name}' in this output (it has {', '.join(have)}){hint}")


def label(name: str) -> str:
    return _LABELS.get(_ALIASES.get(name, name), name)


def lattice_spacing(frame: Dict[str, np.ndarray], dim: int) -> float:
    """The particle spacing of a lattice state (mdsl's start): the smallest gap between the
    distinct coordinate values along any axis of the fluid rows."""
    fluid = np.asarray(frame["kind"]) == 0
    gaps = []
    for a in "xyz"[:dim]:
        v = np.unique(np.round(np.asarray(frame[a], dtype=float)[fluid], 12))
        d = np.diff(v)
        d = d[d > 1e-12 * max(1.0, float(np.abs(v).max()) if v.size else 1.0)]
        if d.size:
            gaps.append(float(d.min()))
    if not gaps:
        raise ValueError("cannot tell the particle spacing from the first output time (fewer than two "
                         "distinct positions along every axis); give spacing=")
    return min(gaps)


def _new_figure(figsize=(8, 5), dpi=120):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=figsize, dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


def _save(fig, path) -> None:
    if path is not None:
        fig.savefig(path)


def _frame_index(run: Run, time: Optional[float]) -> int:
    if not len(run.times):
        raise ValueError("the output holds no output times")
    if time is None:
        return len(run.times) - 1
    return int(np.argmin(np.abs(run.times - float(time))))


def _spacing_or_zero(run: Run) -> float:
    try:
        return lattice_spacing(run.frames[0], run.dim)
    except ValueError:
        return 0.0


def front_walls_off(frame: Dict[str, np.ndarray], depth: str, margin: float, fluid_depth=None) -> np.ndarray:
    """The rows to draw in a projection along `depth`: every fluid row, and the wall rows whose
    depth lies within the fluid's depth range (`fluid_depth`, default this frame's) widened by
    `margin`."""
    kind = np.asarray(frame["kind"])
    d = np.asarray(frame[depth], dtype=float)
    if fluid_depth is None:
        fd = d[kind == 0]
        if not fd.size:
            return np.ones(len(kind), dtype=bool)
        fluid_depth = (float(fd.min()), float(fd.max()))
    return (kind == 0) | ((d >= fluid_depth[0] - margin) & (d <= fluid_depth[1] + margin))


# --- (a) the state at one time ------------------------------------------------------------------
def plot_final_state(source: Source, color: str = "p", *, time: Optional[float] = None,
                     title: Optional[str] = None, path=None):
    """The particles at the last output time (or the one nearest `time`): the fluid coloured by
    pressure (`color='p'`) or speed (`'speed'`), the walls grey (so that wall pressures do not
    set the colour scale). Drawn by `mdsl.plot.figure`, the picture `mdsl-plot` makes."""
    from mdsl import plot as mdsl_plot

    key = _ALIASES.get(color, color)
    if key not in ("p", "speed"):
        raise ValueError(f"color must be 'p' (pressure) or 'speed', got {color!r}")
    run = load_run(source)
    i = _frame_index(run, time)
    frame = run.frames[i]
    if run.dim == 3:
        # A side view (x, z) of a 3D run: the walls one looks through (y outside the fluid's y
        # range, widened by half a spacing) would cover the fluid; they are left off.
        keep = front_walls_off(frame, "y", 0.5 * _spacing_or_zero(run))
        frame = {k: np.asarray(v)[keep] for k, v in frame.items()}
    n = len(frame["id"])
    axes = "xyz"[:run.dim]
    position = np.zeros((n, 3))
    velocity = np.zeros((n, 3))
    for k, a in enumerate(axes):
        position[:, k] = frame[a]
    data = {"position": position, "kind": np.asarray(frame["kind"]), "time": float(run.times[i]),
            "dim": run.dim}
    if key == "speed":
        data["velocity"] = velocity
        if all("v" + a in frame for a in axes):
            for k, a in enumerate(axes):
                velocity[:, k] = frame["v" + a]
        else:  # a CSV written with a 'speed' column only
            velocity[:, 0] = quantity(frame, "speed", run.dim)
    else:
        data["pressure"] = quantity(frame, "p", run.dim)
    fig = mdsl_plot.figure(data, "speed" if key == "speed" else "pressure", title or run.name)
    _save(fig, path)
    return fig


# --- (b) the dam break: surge front and column height --------------------------------------------
def find_reference(name: str = MARTIN_MOYCE_FILE, folder=None) -> Optional[Path]:
    """A file of the project's reference data: in `folder`, in $MDSL_REFERENCE_DATA, in the
    copy this package carries (mechanics_dsl/data: the Martin & Moyce table, with its source in
    its header), or in a `shared/reference-data` folder beside (or above) the current directory
    or this package."""
    candidates = []
    if folder is not None:
        candidates.append(Path(folder))
    if os.environ.get(REFERENCE_ENV):
        candidates.append(Path(os.environ[REFERENCE_ENV]))
    candidates.append(Path(__file__).resolve().parent / "data")
    for start in (Path.cwd(), Path(__file__).resolve().parent):
        for up in (start, *start.parents):
            candidates += [up / "shared" / "reference-data", up / "reference-data"]
    for c in candidates:
        if (c / name).is_file():
            return c / name
    return None


def read_reference(path) -> Dict[str, np.ndarray]:
    """A reference-data CSV: `#` comment lines, one header line, numbers; a dict of columns."""
    lines = [ln for ln in Path(path).read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    names = [n.strip() for n in lines[0].split(",")]
    rows = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]], dtype=float)
    return {n: rows[:, k] for k, n in enumerate(names)}


def dam_break_measures(source: Source, *, a: Optional[float] = None, g: float = 9.81,
                       spacing: Optional[float] = None, x_wall: Optional[float] = None,
                       floor: Optional[float] = None) -> Dict[str, Any]:
    """The surge front and the column height of a dam break at every output time, in metres and
    as Martin & Moyce (1952) plot them. Each fluid particle stands for a cell one spacing dx wide,
    so the fluid's edge lies dx/2 beyond the outermost particle's centre:

      front(t)  = max over fluid particles of x + dx/2 - x_wall
      height(t) = max of (vertical + dx/2 - floor) over the fluid particles within one spacing of
                  the left wall (x - x_wall < dx: at the start, the first column of particles)

    Defaults, from the first output time (the column at rest against the left wall): dx the lattice
    spacing, x_wall the column's left edge (smallest x - dx/2), floor its bottom (smallest vertical
    - dx/2), `a` the column width (front at t = 0) and the column height H0 = height at t = 0,
    n^2 = H0 / a. Non-dimensional (Martin & Moyce): Z = front / a against T = n t sqrt(g/a)
    (= t sqrt(2g/a) for the standard n^2 = 2 column of their Table 2 and of
    martin_moyce_1952_front_n2.csv), and the height eta = height / H0 against tau = t sqrt(g/a).
    A frame with no fluid particle near the wall gives height 0."""
    run = load_run(source)
    if not len(run.frames):
        raise ValueError("the output holds no output times")
    v = run.vertical
    first = run.fluid(0)
    if not len(first["id"]):
        raise ValueError("the first output time holds no fluid particles")
    dx = float(spacing) if spacing is not None else lattice_spacing(run.frames[0], run.dim)
    xw = float(x_wall) if x_wall is not None else float(np.min(first["x"])) - dx / 2
    yf = float(floor) if floor is not None else float(np.min(first[v])) - dx / 2
    front = np.zeros(len(run.frames))
    height = np.zeros(len(run.frames))
    for i in range(len(run.frames)):
        fl = run.fluid(i)
        x, y = np.asarray(fl["x"], dtype=float), np.asarray(fl[v], dtype=float)
        if x.size == 0:
            front[i] = height[i] = np.nan
            continue
        front[i] = float(x.max()) + dx / 2 - xw
        near = (x - xw) < dx
        height[i] = float(y[near].max()) + dx / 2 - yf if near.any() else 0.0
    width = float(a) if a is not None else float(front[0])
    h0 = float(height[0])
    n = math.sqrt(h0 / width)
    t = run.times
    return {"t": t, "front": front, "height": height, "a": width, "H0": h0, "n2": h0 / width,
            "g": g, "dx": dx, "x_wall": xw, "floor": yf,
            "T": n * t * math.sqrt(g / width), "Z": front / width,
            "tau": t * math.sqrt(g / width), "eta": height / h0 if h0 > 0 else height * np.nan}


def plot_dam_break(source: Source, *, a: Optional[float] = None, g: float = 9.81,
                   spacing: Optional[float] = None, x_wall: Optional[float] = None,
                   floor: Optional[float] = None, reference=True, title: Optional[str] = None,
                   path=None):
    """Surge front Z = x/a against T = n t sqrt(g/a) and column height h/H0 against
    tau = t sqrt(g/a) (`dam_break_measures` defines them), with the measured surge front of
    Martin & Moyce (1952, Table 2, n^2 = 2) on the first: `reference=True` finds
    martin_moyce_1952_front_n2.csv (`find_reference`), a path names the file, False leaves it off.
    The experiment's points only describe a column with n^2 = 2: for another, the plot says so.
    Martin & Moyce's height data are not in the reference data, so the height is drawn alone."""
    run = load_run(source)
    m = dam_break_measures(run, a=a, g=g, spacing=spacing, x_wall=x_wall, floor=floor)
    fig = _new_figure(figsize=(10, 4.2))
    ax_front, ax_height = fig.subplots(1, 2)
    ax_front.plot(m["T"], m["Z"], "-", color="C0", label="mdsl")
    ref_path = None
    if reference is True:
        ref_path = find_reference(MARTIN_MOYCE_FILE)
        if ref_path is None:
            warnings.warn(f"plot_dam_break: {MARTIN_MOYCE_FILE} not found (looked in ${REFERENCE_ENV} and "
                          f"shared/reference-data beside the current directory); the experiment is left "
                          f"off. Give reference='path/to/{MARTIN_MOYCE_FILE}'", stacklevel=2)
    elif reference:
        ref_path = Path(reference)
    if ref_path is not None:
        ref = read_reference(ref_path)
        ax_front.plot(ref["T"], ref["Z"], "o", color="k", markersize=4, fillstyle="none",
                      label="Martin & Moyce (1952), n² = 2")
        if abs(m["n2"] - 2.0) > 0.05:
            ax_front.text(0.02, 0.02, f"this column has n² = {m['n2']:.3g}; the experiment's n² = 2",
                          transform=ax_front.transAxes, fontsize=8, color="C3")
    ax_front.set_xlabel("T = n t √(g/a)")
    ax_front.set_ylabel("Z = front / a")
    ax_front.set_title("surge front")
    ax_front.legend(loc="upper left")
    ax_front.grid(True, alpha=0.3)
    ax_height.plot(m["tau"], m["eta"], "-", color="C1", label="mdsl")
    ax_height.set_xlabel("τ = t √(g/a)")
    ax_height.set_ylabel("height / H0")
    ax_height.set_title("column height at the left wall")
    ax_height.grid(True, alpha=0.3)
    fig.suptitle(f"{title or run.name}: a = {m['a']:.4g} m, H0 = {m['H0']:.4g} m, dx = {m['dx']:.4g} m, "
                 f"g = {g:g} m/s²")
    fig.tight_layout()
    _save(fig, path)
    return fig


# --- (c) energy and mass ------------------------------------------------------------------------
def particle_mass_of(run: Run, particle_mass: Optional[float] = None) -> float:
    if particle_mass is not None:
        return float(particle_mass)
    s = run.stats
    if s.get("mass_initial") and s.get("n_fluid"):
        return float(s["mass_initial"]) / float(s["n_fluid"])
    raise ValueError("the mass of a particle is not known for this output: give particle_mass= (mdsl gives "
                     "each fluid particle rho0 * dx**dim; the solver's --stats JSON has mass_initial / "
                     "n_fluid), or pass the Solution, whose stats hold both")


def energy_measures(source: Source, *, particle_mass: Optional[float] = None, g: float = 9.81,
                    reference_height: float = 0.0) -> Dict[str, np.ndarray]:
    """Per output time, over the fluid particles (all of equal mass m):
    kinetic = sum m |v|^2 / 2, potential = sum m g (vertical - reference_height), mass = m * count.
    Kinetic energy needs the velocities: NaN for a CSV without vx, vy (vz) columns."""
    run = load_run(source)
    m = particle_mass_of(run, particle_mass)
    v = run.vertical
    vel = ["v" + a for a in "xyz"[:run.dim]]
    n = len(run.frames)
    ke, pe, count = np.zeros(n), np.zeros(n), np.zeros(n, dtype=np.int64)
    for i in range(n):
        fl = run.fluid(i)
        count[i] = len(fl["id"])
        pe[i] = m * g * float(np.sum(np.asarray(fl[v], dtype=float) - reference_height))
        if all(c in fl for c in vel):
            ke[i] = 0.5 * m * float(sum(np.sum(np.asarray(fl[c], dtype=float) ** 2) for c in vel))
        else:
            ke[i] = np.nan
    return {"t": run.times, "kinetic": ke, "potential": pe, "total": ke + pe, "mass": m * count,
            "count": count, "particle_mass": m}


def plot_energy(source: Source, *, particle_mass: Optional[float] = None, g: float = 9.81,
                reference_height: float = 0.0, title: Optional[str] = None, path=None):
    """Kinetic, potential and total energy of the fluid, and its mass (particle count times the
    particle mass), against time (`energy_measures`). The energies are changes from the first
    output time, so that the exchange between them reads at a glance: E(t) - E(0)."""
    run = load_run(source)
    e = energy_measures(run, particle_mass=particle_mass, g=g, reference_height=reference_height)
    fig = _new_figure(figsize=(10, 4.2))
    ax_e, ax_m = fig.subplots(1, 2)
    t = e["t"]
    if np.all(np.isnan(e["kinetic"])):
        warnings.warn("plot_energy: the output has no velocities (a CSV without vx, vy columns): "
                      "kinetic energy is left off", stacklevel=2)
    for key, style in (("kinetic", "C0"), ("potential", "C1"), ("total", "k")):
        if not np.all(np.isnan(e[key])):
            ax_e.plot(t, e[key] - e[key][0], "-", color=style, label=key)
    ax_e.set_xlabel("t [s]")
    ax_e.set_ylabel("E(t) − E(0) [J]" + (" per m" if run.dim == 2 else ""))
    ax_e.set_title("energy of the fluid")
    ax_e.legend()
    ax_e.grid(True, alpha=0.3)
    ax_m.plot(t, e["mass"], "-", color="C2")
    ax_m.set_xlabel("t [s]")
    ax_m.set_ylabel("mass [kg]" + (" per m" if run.dim == 2 else ""))
    ax_m.set_title(f"fluid mass ({e['particle_mass']:.4g} kg a particle)")
    ax_m.grid(True, alpha=0.3)
    fig.suptitle(title or run.name)
    fig.tight_layout()
    _save(fig, path)
    return fig
