"""What float pair arithmetic costs in accuracy, and what it buys in speed: one scene built twice.

    python bench/precision.py [--scene examples/dam_break.mdsl] [--dx 0.02] [--t-end 0.4]
                              [--every 0.05] [--threads 1] [--repeats 3] [--json FILE]

The scene (by default the demo dam break, at the spacing --dx with h/dx kept) is built with
`mdslc --precision double` and `--precision float` (-DMDSL_REAL=float: positions and every pair
term in float; snapshots stay double). Both run to --t-end writing snapshots every --every; the
table gives, at each snapshot time, the surge front (largest fluid x) of each build, the rms
distance between the same particle in the two runs (in units of dx) and the largest density
difference over rho0. Speed: --repeats interleaved short runs of each build (1/10 of --t-end),
medians and their ratio float/double, measured in the same invocation.
"""
from __future__ import annotations

import argparse
import json
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import h5py
import numpy as np

REPO = Path(__file__).resolve().parents[1]


def scaled_scene(text: str, dx: float) -> str:
    old_dx = float(re.search(r"\\spacing\{([^}]*)\}", text).group(1))
    old_h = float(re.search(r"\\smoothing\{([^}]*)\}", text).group(1))
    text = re.sub(r"\\spacing\{[^}]*\}", f"\\\\spacing{{{dx:.6g}}}", text)
    return re.sub(r"\\smoothing\{[^}]*\}", f"\\\\smoothing{{{old_h / old_dx * dx:.6g}}}", text)


def build(scene: Path, exe: Path, precision: str) -> None:
    r = subprocess.run([sys.executable, "-m", "mdsl", str(scene), "--emit", "exe", "--precision", precision,
                        "-o", str(exe)], capture_output=True, text=True, cwd=REPO)
    if r.returncode != 0:
        sys.exit(f"mdslc failed ({precision}):\n{r.stderr}")


def run(exe: Path, out: Path | None, t_end: float, every: float, threads: int) -> dict:
    stats = exe.with_suffix(".json")
    args = [str(exe), "--t-end", repr(t_end), "--every", repr(every), "--threads", str(threads), "--quiet",
            "--out", str(out) if out else "", "--stats", str(stats)]
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{exe.name} failed (exit {r.returncode}):\n{r.stderr[-2000:]}")
    return json.loads(stats.read_text())


def snapshots(out: Path):
    for f in sorted(out.glob("*_[0-9][0-9][0-9][0-9][0-9].h5")):
        with h5py.File(f, "r") as h:
            g = h["fluid"]
            yield float(h.attrs["time"]), g["id"][()], g["position"][()], g["density"][()]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scene", default=str(REPO / "examples" / "dam_break.mdsl"))
    ap.add_argument("--dx", type=float, default=0.02)
    ap.add_argument("--t-end", type=float, default=0.4)
    ap.add_argument("--every", type=float, default=0.05)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", default="")
    a = ap.parse_args()
    text = Path(a.scene).read_text()
    rho0 = float(re.search(r"\\density\{([^}]*)\}", text).group(1))
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        scene = tmp / "scene.mdsl"
        scene.write_text(scaled_scene(text, a.dx))
        exes = {p: tmp / f"solver_{p}" for p in ("double", "float")}
        for p, exe in exes.items():
            build(scene, exe, p)
        runs = {p: run(exe, tmp / f"out_{p}", a.t_end, a.every, a.threads) for p, exe in exes.items()}
        rows = []
        for (t, id_d, x_d, rho_d), (_, id_f, x_f, rho_f) in zip(snapshots(tmp / "out_double"),
                                                               snapshots(tmp / "out_float")):
            common, i_d, i_f = np.intersect1d(id_d, id_f, return_indices=True)
            dist = np.linalg.norm(x_d[i_d] - x_f[i_f], axis=1)
            rows.append({"t": t, "front_double": float(x_d[:, 0].max()), "front_float": float(x_f[:, 0].max()),
                         "rms_dx": float(np.sqrt(np.mean(dist ** 2)) / a.dx),
                         "max_drho": float(np.max(np.abs(rho_d[i_d] - rho_f[i_f])) / rho0)})
        speed = {p: [] for p in exes}
        for _ in range(a.repeats):
            for p, exe in exes.items():
                speed[p].append(run(exe, None, a.t_end / 10, a.t_end / 10, a.threads)["particle_steps_per_s"])
    med = {p: statistics.median(v) for p, v in speed.items()}
    print(f"scene {Path(a.scene).name} at dx = {a.dx:g} ({runs['double']['n_fluid']} fluid, "
          f"{runs['double']['n_boundary']} wall), {a.threads} thread(s)\n")
    print("| t (s) | front double (m) | front float (m) | rms distance (dx) | max abs drho/rho0 |")
    print("|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['t']:.2f} | {r['front_double']:.4f} | {r['front_float']:.4f} | {r['rms_dx']:.2e} | {r['max_drho']:.2e} |")
    print(f"\nmass final/initial: double {runs['double']['mass_final'] / runs['double']['mass_initial']:.9f}, "
          f"float {runs['float']['mass_final'] / runs['float']['mass_initial']:.9f}")
    print(f"speed (median of {a.repeats}, interleaved): double {med['double'] / 1e6:.2f} M, float "
          f"{med['float'] / 1e6:.2f} M particle-steps/s; float/double = {med['float'] / med['double']:.2f}")
    if a.json:
        Path(a.json).write_text(json.dumps({"dx": a.dx, "threads": a.threads, "snapshots": rows,
                                            "speed": speed, "ratio_float_vs_double": med["float"] / med["double"]},
                                           indent=1))


if __name__ == "__main__":
    main()
