"""What float pair arithmetic costs in accuracy, and what it buys in speed: one scene, several builds.

    python bench/precision.py [--scene examples/dam_break.mdsl] [--dx 0.02] [--t-end 0.4]
                              [--every 0.05] [--threads 1] [--repeats 3] [--builds LIST] [--json FILE]

The scene (by default the demo dam break, at the spacing --dx with h/dx kept) is built once per
variant of --builds (default: all four), the first being the reference:
  scalar        the scalar pair loop in double (mdslc --pairs scalar)
  lanes-double  SIMD lanes in double (mdslc --pairs double)
  lanes-float   SIMD lanes in float on cell-relative positions, positions kept in double
                (mdslc --pairs float, the default)
  float         the whole solver in float, positions too (mdslc --precision float --pairs scalar)
All run to --t-end writing snapshots every --every; the table gives, at each snapshot time, the
surge front (largest fluid x) of the reference, and for each other build the rms distance between
the same particle in its run and the reference's (in units of dx) and the largest density
difference over rho0. Speed: --repeats interleaved short runs of each build (1/10 of --t-end),
medians, and their ratio to the reference's, measured in the same invocation.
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


#: The builds, as mdslc options.
BUILDS = {
    "scalar": ("--pairs", "scalar"),
    "lanes-double": ("--pairs", "double"),
    "lanes-float": ("--pairs", "float"),
    "float": ("--precision", "float", "--pairs", "scalar"),
}


def build(scene: Path, exe: Path, variant: str) -> None:
    r = subprocess.run([sys.executable, "-m", "mdsl", str(scene), "--emit", "exe", *BUILDS[variant],
                        "-o", str(exe)], capture_output=True, text=True, cwd=REPO)
    if r.returncode != 0:
        sys.exit(f"mdslc failed ({variant}):\n{r.stderr}")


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
    ap.add_argument("--builds", default=",".join(BUILDS),
                    help=f"comma-separated, the first the reference (default {','.join(BUILDS)})")
    ap.add_argument("--json", default="")
    a = ap.parse_args()
    variants = a.builds.split(",")
    unknown = [v for v in variants if v not in BUILDS]
    if unknown or len(variants) < 2:
        ap.error(f"--builds: two or more of {', '.join(BUILDS)}")
    ref = variants[0]
    text = Path(a.scene).read_text()
    rho0 = float(re.search(r"\\density\{([^}]*)\}", text).group(1))
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        scene = tmp / "scene.mdsl"
        scene.write_text(scaled_scene(text, a.dx))
        exes = {v: tmp / f"solver_{v}" for v in variants}
        for v, exe in exes.items():
            build(scene, exe, v)
        runs = {v: run(exe, tmp / f"out_{v}", a.t_end, a.every, a.threads) for v, exe in exes.items()}
        shots = {v: list(snapshots(tmp / f"out_{v}")) for v in variants}
        rows = []
        for k, (t, id_r, x_r, rho_r) in enumerate(shots[ref]):
            row = {"t": t, "front": float(x_r[:, 0].max())}
            for v in variants[1:]:
                _, id_v, x_v, rho_v = shots[v][k]
                common, i_r, i_v = np.intersect1d(id_r, id_v, return_indices=True)
                dist = np.linalg.norm(x_r[i_r] - x_v[i_v], axis=1)
                row[v] = {"front": float(x_v[:, 0].max()), "rms_dx": float(np.sqrt(np.mean(dist ** 2)) / a.dx),
                          "max_drho": float(np.max(np.abs(rho_r[i_r] - rho_v[i_v])) / rho0)}
            rows.append(row)
        speed = {v: [] for v in exes}
        for _ in range(a.repeats):
            for v, exe in exes.items():
                speed[v].append(run(exe, None, a.t_end / 10, a.t_end / 10, a.threads)["particle_steps_per_s"])
    med = {v: statistics.median(x) for v, x in speed.items()}
    print(f"scene {Path(a.scene).name} at dx = {a.dx:g} ({runs[ref]['n_fluid']} fluid, "
          f"{runs[ref]['n_boundary']} wall), {a.threads} thread(s); reference: {ref}\n")
    print("| t (s) | front " + ref + " (m) | " + " | ".join(
        f"{v}: front (m), rms distance (dx), max abs drho/rho0" for v in variants[1:]) + " |")
    print("|---|---|" + "---|" * (len(variants) - 1))
    for r in rows:
        cells = [f"{r[v]['front']:.4f}, {r[v]['rms_dx']:.1e}, {r[v]['max_drho']:.1e}" for v in variants[1:]]
        print(f"| {r['t']:.2f} | {r['front']:.4f} | " + " | ".join(cells) + " |")
    print("\nmass final/initial: " + ", ".join(
        f"{v} {runs[v]['mass_final'] / runs[v]['mass_initial']:.9f}" for v in variants))
    print(f"speed (median of {a.repeats}, interleaved, M particle-steps/s): " + ", ".join(
        f"{v} {med[v] / 1e6:.2f} ({med[v] / med[ref]:.2f}x)" for v in variants))
    if a.json:
        Path(a.json).write_text(json.dumps({"dx": a.dx, "threads": a.threads, "reference": ref, "snapshots": rows,
                                            "speed": speed, "ratio_vs_reference": {v: med[v] / med[ref] for v in variants}},
                                           indent=1))


if __name__ == "__main__":
    main()
