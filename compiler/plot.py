"""`mdsl-plot`: a picture of a solver's HDF5 snapshot, particles coloured by speed or pressure.

    mdsl-plot dam_break_out/ -o dam_break.png              # the last snapshot, coloured by speed
    mdsl-plot dam_break_out/ --time 0.5 --color pressure   # the snapshot nearest t = 0.5 s

The fluid is coloured, the walls are drawn in grey, so that wall pressures do not set the colour
scale. Needs numpy, h5py and matplotlib (`pip install mdsl[plot]`).
"""
from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path
from typing import List, Optional, Tuple

# BASE_NNNNN.h5, NNNNN the snapshot number (5 digits or more), as the solver writes them.
_SNAPSHOT = re.compile(r"^(?P<base>.+)_(?P<number>[0-9]{5,})\.h5$")
FIELDS = ("position", "velocity", "density", "pressure", "id", "kind")
KINDS = ("fluid", "walls")


class PlotError(Exception):
    """A problem with the user's input, reported as `mdsl-plot: error: ...`."""


def snapshot_files(path: Path) -> List[Path]:
    """The snapshot files of an output folder, of an .xdmf index (that run's only) or one .h5
    file, in order. A folder that holds the runs of several scenes needs the .xdmf to choose."""
    if path.suffix == ".h5":
        return [path]
    folder, base = (path.parent, path.stem) if path.suffix == ".xdmf" else (path, None)
    for kind in KINDS:  # BASE_fluid.xdmf and BASE_walls.xdmf index the snapshots of BASE
        if base is not None and base.endswith("_" + kind):
            base = base[: -len(kind) - 1]
    found = []
    for p in folder.glob("*.h5"):
        m = _SNAPSHOT.match(p.name)
        if m and (base is None or m["base"] == base):
            found.append((m["base"], int(m["number"]), p))
    bases = sorted({b for b, _, _ in found})
    if len(bases) > 1:
        raise PlotError(f"'{folder}' holds the snapshots of several runs ({', '.join(bases)}); "
                        f"give the .xdmf file of the one to draw")
    return [p for _, _, p in sorted(found)]


def read_snapshot(file: Path) -> dict:
    """One snapshot, the fluid's particles first, then the walls' (as the file holds them)."""
    import h5py
    import numpy as np
    try:
        f = h5py.File(file, "r")
    except OSError as e:
        raise PlotError(f"cannot read '{file}' as HDF5: {e}") from None
    with f:
        if not all(k in f for k in KINDS):
            raise PlotError(f"'{file}' has no /fluid and /walls groups: it is not an mdsl snapshot, or "
                            f"one written by an older mdsl (rerun the solver)")
        data = {name: np.concatenate([np.asarray(f[k][name]) for k in KINDS]) for name in FIELDS}
        data["time"] = float(f.attrs["time"])
        data["dim"] = int(f.attrs["dim"])
        data["n_fluid"] = int(f["fluid"]["id"].shape[0])
    return data


def pick(files: List[Path], time: Optional[float]) -> Tuple[Path, dict]:
    if time is None:
        return files[-1], read_snapshot(files[-1])
    best = min(((abs(read_snapshot(f)["time"] - time), f) for f in files), key=lambda x: x[0])[1]
    return best, read_snapshot(best)


def figure(data: dict, color: str, title: str):
    """The picture of one snapshot (`read_snapshot`'s dict) as a matplotlib Figure on the Agg
    canvas (no display and no pyplot state): the fluid coloured by `color` ('speed' or
    'pressure'), the walls grey. mechanics_dsl.plots draws its final-state plot with it."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    import numpy as np

    pos, kind = data["position"], data["kind"]
    fluid, wall = kind == 0, kind != 0
    if color == "speed":
        values, label = np.linalg.norm(data["velocity"], axis=1), "speed [m/s]"
    else:
        values, label = data["pressure"], "pressure [Pa]"
    ax_v = 1 if data["dim"] == 2 else 2      # the vertical axis: y in 2D, z in 3D
    fig = Figure(figsize=(8, 5), dpi=120)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.scatter(pos[wall, 0], pos[wall, ax_v], s=1.0, c="0.45", marker="s", linewidths=0)
    sc = ax.scatter(pos[fluid, 0], pos[fluid, ax_v], s=1.5, c=values[fluid], cmap="viridis",
                    linewidths=0)
    fig.colorbar(sc, ax=ax, label=label)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]" if data["dim"] == 2 else "z [m]")
    ax.set_title(f"{title}, t = {data['time']:.3f} s ({int(fluid.sum())} fluid particles)")
    fig.tight_layout()
    return fig


def draw(data: dict, png: Path, color: str, title: str) -> None:
    figure(data, color, title).savefig(png)


def main(argv: Optional[List[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="mdsl-plot", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("path", help="output folder of a solver run, its .xdmf file, or one .h5 snapshot")
    p.add_argument("-o", "--output", default=None, help="PNG file (default: next to the snapshot)")
    p.add_argument("--color", choices=("speed", "pressure"), default="speed")
    p.add_argument("--time", type=float, default=None, help="simulated time to show (default: last)")
    args = p.parse_args(argv)
    try:
        import h5py  # noqa: F401
        import matplotlib  # noqa: F401
    except ImportError as e:
        sys.stderr.write(f"mdsl-plot: error: {e.name} is missing; install it with "
                         f"'pip install mdsl[plot]'\n")
        return 1
    try:
        files = snapshot_files(Path(args.path))
        if not files:
            raise PlotError(f"no snapshots (*_NNNNN.h5) found at '{args.path}'")
        file, data = pick(files, args.time)
    except PlotError as e:
        sys.stderr.write(f"mdsl-plot: error: {e}\n")
        return 1
    png = Path(args.output) if args.output else file.with_suffix(".png")
    draw(data, png, args.color, file.stem.rsplit("_", 1)[0])
    print(png)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
