"""`mdsl-plot`: a picture of a solver's HDF5 snapshot, particles coloured by speed or pressure.

    mdsl-plot dam_break_out/ -o dam_break.png              # the last snapshot, coloured by speed
    mdsl-plot dam_break_out/ --time 0.5 --color pressure   # the snapshot nearest t = 0.5 s

Needs numpy, h5py and matplotlib (`pip install mdsl[plot]`).
"""
from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path
from typing import List, Optional, Tuple


def snapshot_files(path: Path) -> List[Path]:
    """The snapshot files of an output folder (or of the folder of an .xdmf file), in order."""
    folder = path.parent if path.suffix in (".xdmf", ".h5") else path
    if path.suffix == ".h5":
        return [path]
    files = sorted(folder.glob("*_[0-9][0-9][0-9][0-9][0-9].h5"),
                   key=lambda p: int(re.search(r"_([0-9]+)\.h5$", p.name).group(1)))
    return files


def read_snapshot(file: Path):
    import h5py
    import numpy as np
    with h5py.File(file, "r") as f:
        data = {name: np.asarray(f[name]) for name in ("position", "velocity", "density", "pressure",
                                                         "id", "kind")}
        data["time"] = float(f.attrs["time"])
        data["dim"] = int(f.attrs["dim"])
    return data


def pick(files: List[Path], time: Optional[float]) -> Tuple[Path, dict]:
    if time is None:
        return files[-1], read_snapshot(files[-1])
    best = min(((abs(read_snapshot(f)["time"] - time), f) for f in files), key=lambda x: x[0])[1]
    return best, read_snapshot(best)


def draw(data: dict, png: Path, color: str, title: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    pos, kind = data["position"], data["kind"]
    fluid, wall = kind == 0, kind != 0
    if color == "speed":
        values, label = np.linalg.norm(data["velocity"], axis=1), "speed [m/s]"
    else:
        values, label = data["pressure"], "pressure [Pa]"
    ax_v = 1 if data["dim"] == 2 else 2      # the vertical axis: y in 2D, z in 3D
    fig, ax = plt.subplots(figsize=(8, 5), dpi=120)
    ax.scatter(pos[wall, 0], pos[wall, ax_v], s=1.0, c="0.45", marker="s", linewidths=0)
    sc = ax.scatter(pos[fluid, 0], pos[fluid, ax_v], s=1.5, c=values[fluid], cmap="viridis",
                    linewidths=0)
    fig.colorbar(sc, ax=ax, label=label)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]" if data["dim"] == 2 else "z [m]")
    ax.set_title(f"{title}, t = {data['time']:.3f} s ({int(fluid.sum())} fluid particles)")
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)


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
    files = snapshot_files(Path(args.path))
    if not files:
        sys.stderr.write(f"mdsl-plot: error: no snapshots (*_NNNNN.h5) found at '{args.path}'\n")
        return 1
    file, data = pick(files, args.time)
    png = Path(args.output) if args.output else file.with_suffix(".png")
    draw(data, png, args.color, file.stem.rsplit("_", 1)[0])
    print(png)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
