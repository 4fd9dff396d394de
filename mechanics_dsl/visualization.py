"""`MechanicsVisualizer`: the seed page's animations, and the plots of `mechanics_dsl.plots`.

    from mechanics_dsl.visualization import MechanicsVisualizer
    viz = MechanicsVisualizer()
    anim = viz.animate_fluid_from_csv('dam_break.csv', title='Dam Break Simulation')
    viz.save_animation_to_file(anim, 'dam_break.mp4', fps=30)   # dam_break.gif without ffmpeg

Three sources, one picture: `animate_fluid_from_csv` (the seed's CSV, `t,id,x,y,rho` and any
extra columns, fluid only), `animate_fluid_from_hdf5` (mdsl's HDF5 snapshots: an output folder,
its .xdmf or one .h5; fluid and walls) and `animate_fluid` (a Solution of `simulate_sph`, or
anything `mechanics_dsl.plots.load_run` reads). Each returns a matplotlib FuncAnimation with one
frame per output time, drawn on the Agg canvas: nothing needs a display, and nothing changes
pyplot's state or backend (in a notebook, `HTML(anim.to_jshtml())` shows it inline).

The picture: the fluid coloured by `color` (any column the source holds: 'rho', 'p', 'speed',
'vx', ...; None for one colour) on a colour scale fixed for the whole animation (the 1st to 99th
percentile of the fluid's values over all frames, so that one spike does not wash out the rest;
`clim=(lo, hi)` sets it), the walls grey, axes fixed to everything the run ever occupies, equal
scales, markers about one particle spacing wide.

3D: by default a side view, the particles projected onto the x-z plane (z is vertical in 3D
scenes, as in `mdsl-plot`); `view='xy'` or `'yz'` projects onto another plane, `view='3d'` draws
them on a 3D axis instead (slower, and the inner particles are hidden behind the outer ones).
"""
from __future__ import annotations

import warnings
from pathlib import Path
from typing import Optional, Sequence, Tuple

import numpy as np
from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter
from matplotlib.backends.backend_agg import FigureCanvasAgg
from PIL import Image

from . import plots
from .plots import Run, load_run


class FFmpegMissingWarning(UserWarning):
    """save_animation_to_file wrote a GIF because ffmpeg is not installed."""


class _CanvasPillowWriter(PillowWriter):
    """Pillow's GIF writer taking each frame from the canvas as FuncAnimation has just drawn it,
    instead of drawing the figure once more through savefig (a third of the time). Only for
    MechanicsVisualizer's animations: their own Agg canvas, drawn at once by draw_idle."""

    def grab_frame(self, **savefig_kwargs):
        self._frames.append(Image.fromarray(np.array(self.fig.canvas.buffer_rgba())))


def _gif_writer(anim, fps: int, dpi) -> PillowWriter:
    fig = getattr(anim, "_fig", None)
    if (getattr(anim, "_mdsl_agg", False) and fig is not None and type(fig.canvas) is FigureCanvasAgg
            and (dpi is None or dpi == fig.dpi)):
        return _CanvasPillowWriter(fps=fps)
    return PillowWriter(fps=fps)


def _ffmpeg_available() -> bool:
    return bool(FFMpegWriter.isAvailable())


class MechanicsVisualizer:
    """Animations and plots of mdsl runs. `figsize` and `dpi` are the animation's frame size
    (inches, dots per inch), `cmap` its colour map."""

    def __init__(self, figsize: Tuple[float, float] = (8.0, 5.0), dpi: int = 100, cmap: str = "viridis"):
        self.figsize = figsize
        self.dpi = dpi
        self.cmap = cmap

    # --- animations -----------------------------------------------------------------------------
    def animate_fluid_from_csv(self, path, title: Optional[str] = None, color: Optional[str] = "rho", **options):
        """The seed's CSV (`t,id,x,y,rho` / `t,id,x,y,z,rho`, extra columns allowed, one block per
        output time) as an animation; see `animate_fluid` for the options."""
        return self.animate_fluid(plots.read_csv(path), title=title, color=color, **options)

    def animate_fluid_from_hdf5(self, path, title: Optional[str] = None, color: Optional[str] = "speed", **options):
        """mdsl's HDF5 snapshots (an output folder, its BASE.xdmf / BASE_fluid.xdmf, or one .h5)
        as an animation, walls included; see `animate_fluid` for the options."""
        return self.animate_fluid(plots.read_hdf5(path), title=title, color=color, **options)

    def animate_fluid(self, solution, title: Optional[str] = None, color: Optional[str] = "speed", *,
                      walls: bool = True, view: Optional[str] = None,
                      clim: Optional[Tuple[float, float]] = None, interval: float = 50.0):
        """A FuncAnimation of a run (a Solution, or what `plots.load_run` reads), one frame per
        output time. `walls=False` leaves the walls off; `view` (3D): 'xz' (default), 'xy', 'yz'
        or '3d'; `clim` the colour range; `interval` ms between frames on screen (a saved file
        takes its rate from `fps`)."""
        run = load_run(solution)
        if not len(run.frames):
            raise ValueError("the run holds no output times: nothing to animate")
        title = title if title is not None else run.name
        axes = _view_axes(run.dim, view)
        fig = plots._new_figure(figsize=self.figsize, dpi=self.dpi)
        three_d = len(axes) == 3
        ax = fig.add_subplot(projection="3d") if three_d else fig.add_subplot()

        fluid_values = None
        if color is not None:
            fluid_values = [plots.quantity(run.fluid(i), color, run.dim) for i in range(len(run.frames))]
            lo, hi = clim if clim is not None else _robust_range(fluid_values)
        try:
            dx = plots.lattice_spacing(run.frames[0], run.dim)
        except ValueError:
            dx = None
        # Fixed limits over every frame, fluid and walls.
        lims = []
        for a in axes:
            vals = np.concatenate([np.asarray(f[a], dtype=float) for f in run.frames])
            lo_a, hi_a = (float(vals.min()), float(vals.max())) if vals.size else (0.0, 1.0)
            pad = 0.03 * max(hi_a - lo_a, 1e-9)
            lims.append((lo_a - pad, hi_a + pad))

        # A 3D run projected onto a plane: the walls one looks through (their depth outside the
        # depth range the fluid ever has, widened by half a spacing) would hide the fluid; they are
        # left off, and the walls' cut through the fluid's depth range stays.
        depth = next((a for a in "xyz" if a not in axes), None) if run.dim == 3 else None
        depth_range = None
        if depth is not None:
            d = np.concatenate([np.asarray(f[depth], dtype=float)[np.asarray(f["kind"]) == 0] for f in run.frames])
            if d.size:
                depth_range = (float(d.min()), float(d.max()))

        def coords(i: int, kind_is_fluid: bool):
            frame = run.frames[i]
            keep = (np.asarray(frame["kind"]) == 0) == kind_is_fluid
            if not kind_is_fluid and depth_range is not None:
                keep &= plots.front_walls_off(frame, depth, 0.5 * (dx or 0.0), depth_range)
            return [np.asarray(frame[a], dtype=float)[keep] for a in axes]

        wall_sc = None
        has_walls = walls and any(np.any(np.asarray(f["kind"]) != 0) for f in run.frames)
        kw = {"linewidths": 0}
        if has_walls:
            wall_sc = ax.scatter(*coords(0, False), s=1.0, c="0.45", marker="s", **kw)
        if color is not None:
            sc = ax.scatter(*coords(0, True), s=1.5, c=fluid_values[0], cmap=self.cmap, vmin=lo, vmax=hi, **kw)
            fig.colorbar(sc, ax=ax, label=plots.label(color), shrink=0.8 if three_d else 1.0)
        else:
            sc = ax.scatter(*coords(0, True), s=1.5, c="C0", **kw)
        setters = (ax.set_xlim, ax.set_ylim, getattr(ax, "set_zlim", None))
        for setter, lim in zip(setters, lims):
            setter(*lim)
        labels = (ax.set_xlabel, ax.set_ylabel, getattr(ax, "set_zlabel", None))
        for setter, a in zip(labels, axes):
            setter(f"{a} [m]")
        text = ax.set_title(_frame_title(title, run, 0))
        if three_d:
            ax.set_box_aspect([hi - lo for lo, hi in lims])
        else:
            ax.set_aspect("equal")
            fig.tight_layout()
            if dx is not None:  # markers about one spacing wide (in points: scatter's s is points^2)
                ax.apply_aspect()
                box = ax.get_window_extent()
                px_per_m = min(box.width / (lims[0][1] - lims[0][0]), box.height / (lims[1][1] - lims[1][0]))
                size = (0.9 * dx * px_per_m * 72.0 / fig.dpi) ** 2
                sc.set_sizes([max(size, 0.5)])
                if wall_sc is not None:
                    wall_sc.set_sizes([max(size, 0.5)])

        def update(i: int):
            xyz = coords(i, True)
            if three_d:
                sc._offsets3d = tuple(xyz)
            else:
                sc.set_offsets(np.column_stack(xyz) if xyz[0].size else np.zeros((0, 2)))
            if fluid_values is not None:
                sc.set_array(fluid_values[i])
            artists = [sc, text]
            if wall_sc is not None:
                w = coords(i, False)
                if three_d:
                    wall_sc._offsets3d = tuple(w)
                else:
                    wall_sc.set_offsets(np.column_stack(w) if w[0].size else np.zeros((0, 2)))
                artists.append(wall_sc)
            text.set_text(_frame_title(title, run, i))
            return artists

        anim = FuncAnimation(fig, update, frames=len(run.frames), interval=interval, blit=False, repeat=False)
        anim.times = run.times     # the output time of each frame
        anim.run = run
        anim._mdsl_agg = True      # drawn on its own Agg canvas (see _gif_writer)
        return anim

    # --- files ----------------------------------------------------------------------------------
    def save_animation_to_file(self, anim, path, fps: int = 30, dpi: Optional[int] = None) -> str:
        """Writes the animation and returns the path written. '.gif' is written by Pillow; any
        other name (.mp4, .mkv, ...) by ffmpeg (matplotlib's FFMpegWriter) when ffmpeg is
        installed, otherwise as a GIF beside it (x.mp4 -> x.gif) with an FFmpegMissingWarning
        that says so and how to get the mp4."""
        path = Path(path)
        if fps <= 0:
            raise ValueError(f"fps must be positive, got {fps}")
        if path.parent and not path.parent.exists():
            raise FileNotFoundError(f"cannot write '{path}': the folder '{path.parent}' does not exist")
        if path.suffix.lower() == ".gif":
            anim.save(str(path), writer=_gif_writer(anim, fps, dpi), dpi=dpi)
            return str(path)
        if _ffmpeg_available():
            anim.save(str(path), writer=FFMpegWriter(fps=fps), dpi=dpi)
            return str(path)
        gif = path.with_suffix(".gif")
        warnings.warn(f"ffmpeg is not installed, so '{path}' cannot be written: the animation went to "
                      f"'{gif}' (GIF) instead. For {path.suffix or 'video'} files install ffmpeg "
                      f"(`apt-get install ffmpeg`, or `conda install ffmpeg`) and save again.",
                      FFmpegMissingWarning, stacklevel=2)
        anim.save(str(gif), writer=_gif_writer(anim, fps, dpi), dpi=dpi)
        return str(gif)

    # --- plots (mechanics_dsl.plots) ------------------------------------------------------------
    def plot_final_state(self, source, color: str = "p", **options):
        """The last output time coloured by pressure ('p') or speed, walls grey
        (`plots.plot_final_state`)."""
        return plots.plot_final_state(source, color, **options)

    def plot_dam_break(self, source, **options):
        """Surge front and column height against time with Martin & Moyce (1952)
        (`plots.plot_dam_break`)."""
        return plots.plot_dam_break(source, **options)

    def plot_energy(self, source, **options):
        """Kinetic and potential energy and fluid mass against time (`plots.plot_energy`)."""
        return plots.plot_energy(source, **options)


def _view_axes(dim: int, view: Optional[str]) -> Sequence[str]:
    if dim == 2:
        if view not in (None, "xy"):
            raise ValueError(f"view={view!r} is for 3D runs; a 2D run is drawn in its x-y plane")
        return ("x", "y")
    view = view or "xz"
    if view == "3d":
        return ("x", "y", "z")
    if view not in ("xz", "xy", "yz"):
        raise ValueError(f"view must be 'xz', 'xy', 'yz' or '3d', got {view!r}")
    return (view[0], view[1])


def _robust_range(values) -> Tuple[float, float]:
    allv = np.concatenate([np.asarray(v, dtype=float).ravel() for v in values]) if values else np.zeros(0)
    allv = allv[np.isfinite(allv)]
    if not allv.size:
        return 0.0, 1.0
    lo, hi = (float(v) for v in np.percentile(allv, [1.0, 99.0]))
    if hi <= lo:
        lo, hi = float(allv.min()), float(allv.max())
        if hi <= lo:
            hi = lo + (abs(lo) * 1e-6 or 1.0)
    return lo, hi


def _frame_title(title: str, run: Run, i: int) -> str:
    n = int(np.sum(np.asarray(run.frames[i]["kind"]) == 0))
    return f"{title}, t = {run.times[i]:.3f} s ({n} fluid particles)"
