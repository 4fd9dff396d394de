"""Speed of mdsl's generated solvers, beside PySPH in the same run (issue 9).

    python bench/speed.py                      # every case, 1 and 2 threads, 3 repetitions
    python bench/speed.py --quick              # the 2D 40k case and the coarse 3D box, 1 repetition
    python bench/speed.py --cases 2d-40k,3d-50k --threads 1,2,4 --reps 5 --no-pysph

`make bench` runs the first form. Each case is a scene (the 2D dam break of
examples/dam_break.mdsl with the spacing scaled, the 3D dam break of bench/scenes/, a closed 3D
box); the harness compiles it with mdslc (timed: scene-to-binary seconds), runs it once for one
step to write the start state (its pairs inside the kernel support are counted from that
snapshot) and then for a fixed number of steps with each thread count, `--reps` times,
interleaved with PySPH's runs of the matching example where there is one. Medians are reported.

Measures, per case and thread count (docs/performance.md says more):
- particle-steps/s: (fluid + wall particles) x steps / the solver's own wall time of the time
  loop (its --stats JSON: `particle_steps_per_s`; the start-up is not in it);
- pair interactions/s: the (row, neighbour) pairs within the support that the method needs per
  step, times the steps, over the wall time. With the default integrator (position Verlet:
  one density sweep and one force sweep per step) and the default walls (DBC), these are
  2 FF + 3 FW per step, FF the ordered fluid-fluid pairs and FW the fluid-wall pairs (the
  density sweep's fluid rows see fluid and wall neighbours, its wall rows fluid neighbours;
  the force sweep's fluid rows see both); wall-wall pairs are not needed and not counted;
- peak memory per particle: the solver's peak resident set (the child's ru_maxrss) over N, and
  the same above a tiny run of the same dimension (the program, its libraries and fixed buffers);
- wall seconds per simulated second: the wall time over the simulated time the steps reached;
- scene-to-binary seconds: `python -m mdsl scene.mdsl --emit exe` (C++ compiler included).

Timings depend on what else the machine does: compare the ratios within one run, not numbers
across runs. Results: a Markdown table on standard output, bench/results/speed-<time>.json (and
latest.json), bench/results/time_per_particle_step.png (copied to docs/).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

BENCH = Path(__file__).resolve().parent
REPO = BENCH.parent
RESULTS = BENCH / "results"
SCENES = BENCH / "scenes"
DAM_2D = REPO / "examples" / "dam_break.mdsl"
DAM_3D = SCENES / "dam_break_3d.mdsl"
BOX_3D = SCENES / "closed_box_3d.mdsl"
HDX = 1.3            # h / dx of every case (the demo's, PySPH's dam break examples')
KERNEL_SUPPORT = 2.0  # support / h of the default kernel (Wendland C2); checked against the registry

# Needed (row, neighbour) interactions per step as multiples of (FF, FW): see the docstring.
SWEEPS_PER_STEP = {"position_verlet": {"ff": 2, "fw": 3}}


@dataclass
class Case:
    name: str
    dim: int
    template: Path
    dx: float
    pysph: str = ""        # "2d" or "3d": PySPH's example run beside it
    note: str = ""


CASES = [
    Case("2d-10k", 2, DAM_2D, 0.01414, note="2D dam break, 70 x 141 fluid"),
    Case("2d-40k", 2, DAM_2D, 0.00707, pysph="2d", note="2D dam break, 141 x 283 fluid"),
    Case("2d-160k", 2, DAM_2D, 0.003535, note="2D dam break, 283 x 566 fluid"),
    Case("2d-640k", 2, DAM_2D, 0.0017675, note="2D dam break, 566 x 1132 fluid"),
    Case("3d-50k", 3, DAM_3D, 0.033, pysph="3d", note="3D dam break (PySPH's dam_break_3d geometry)"),
    Case("3d-400k", 3, DAM_3D, 0.0145, note="3D dam break (PySPH's dam_break_3d geometry)"),
    Case("box-3d", 3, BOX_3D, 0.02, note="closed 3D box, coarse: walls are most particles"),
]
QUICK = ["2d-40k", "box-3d"]
TINY = {2: 0.1, 3: 0.1}  # the memory baseline's spacing, per dimension (the same scene as the cases)


# --- scenes and builds -----------------------------------------------------------------------

def scene_text(template: Path, dx: float, name: str) -> str:
    """The template scene with spacing dx, h = HDX dx, and the system renamed."""
    text = template.read_text()
    for cmd, value in (("spacing", dx), ("smoothing", HDX * dx)):
        text, n = re.subn(r"\\%s\{[^}]*\}" % cmd, lambda _m: "\\%s{%.10g}" % (cmd, value), text)
        if n != 1:
            raise ValueError(f"{template}: expected one \\{cmd}, found {n}")
    text, n = re.subn(r"\\system\{[^}]*\}", lambda _m: "\\system{%s}" % name, text)
    if n != 1:
        raise ValueError(f"{template}: expected one \\system")
    return text


def build(text: str, exe: Path, pairs: str = "float") -> float:
    """Compiles the scene to a solver with the given default pair loop (mdslc --pairs); returns
    the scene-to-binary seconds."""
    scene = exe.with_suffix(".mdsl")
    scene.write_text(text)
    start = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "mdsl", str(scene), "--emit", "exe", "--pairs", pairs, "-o", str(exe)],
                       capture_output=True, text=True)
    seconds = time.perf_counter() - start
    if r.returncode != 0:
        raise RuntimeError(f"mdslc failed for {scene}:\n{r.stderr}")
    return seconds


# --- running a child and reading what it says --------------------------------------------------

# A small launcher between the harness and the program measured. Linux carries the old address
# space's high-water mark into ru_maxrss across exec (exec_mmap: setmax_mm_hiwater_rss), and
# subprocess starts children with vfork, whose old address space is the harness's own: a solver
# started directly reports the harness's peak (hundreds of MB after counting pairs) as its own.
# Started from this launcher (a fresh Python without site, a few MB), fork + exec gives the
# program a new signal struct and the launcher's small address space to inherit from.
_LAUNCHER = """
import os, sys
pid = os.fork()
if pid == 0:
    try:
        os.execvp(sys.argv[2], sys.argv[2:])
    finally:
        os._exit(127)
_, status, usage = os.wait4(pid, 0)
with open(sys.argv[1], "w") as f:
    f.write(str(usage.ru_maxrss))
sys.exit(os.waitstatus_to_exitcode(status) & 255)
"""


def run_child(cmd, env=None, cwd=None):
    """Runs cmd; returns (exit status, stdout+stderr text, peak resident set in bytes)."""
    with tempfile.TemporaryFile(mode="w+") as out, tempfile.TemporaryDirectory() as tmp:
        rss_file = Path(tmp) / "maxrss"
        proc = subprocess.run([sys.executable, "-S", "-c", _LAUNCHER, str(rss_file), *map(str, cmd)],
                              stdout=out, stderr=subprocess.STDOUT, env=env, cwd=cwd)
        out.seek(0)
        text = out.read()
        maxrss = int(rss_file.read_text()) if rss_file.exists() else 0
    # ru_maxrss is in kilobytes on Linux, bytes on macOS
    rss = maxrss * (1 if sys.platform == "darwin" else 1024)
    return proc.returncode, text, rss


def mdsl_metrics(stats: dict, rss: int, pairs: dict | None) -> dict:
    """The measures of one mdsl run from its --stats JSON, its peak RSS and the case's pair counts."""
    n = stats["n_fluid"] + stats["n_boundary"]
    steps = stats["steps"]
    wall = stats["wall_s"]
    m = {
        "n": n, "n_fluid": stats["n_fluid"], "n_wall": stats["n_boundary"], "steps": steps,
        "wall_s": wall, "threads": stats["threads"],
        "particle_steps_per_s": stats["particle_steps_per_s"],
        "ns_per_particle_step": 1e9 * wall / (n * steps),
        "t_reached": stats["t_end"],
        "wall_s_per_sim_s": wall / stats["t_end"] if stats["t_end"] > 0 else math.inf,
        "peak_rss_bytes": rss, "bytes_per_particle": rss / n, "load_average_1min": os.getloadavg()[0],
    }
    if pairs is not None:
        m["pairs_per_step"] = pairs["per_step"]
        m["pairs_per_s"] = pairs["per_step"] * steps / wall
    return m


def run_mdsl(exe: Path, threads: int, steps: int, workdir: Path, pairs: dict | None) -> dict:
    stats_path = workdir / f"{exe.name}.t{threads}.json"
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    cmd = [str(exe), "--threads", str(threads), "--max-steps", str(steps), "--quiet", "--out", "",
           "--stats", str(stats_path)]
    rc, text, rss = run_child(cmd, env=env, cwd=workdir)
    if rc != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited {rc}:\n{text[-2000:]}")
    stats = json.loads(stats_path.read_text())
    if stats["steps"] != steps:
        raise RuntimeError(f"{exe.name}: {stats['steps']} steps, not {steps} (the end time came first?)")
    return mdsl_metrics(stats, rss, pairs)


def read_snapshot(path: Path):
    """(fluid positions, wall positions, dim) of a solver's HDF5 snapshot."""
    import h5py
    with h5py.File(path, "r") as f:
        dim = int(f.attrs["dim"])
        fluid = np.asarray(f["fluid/position"])[:, :dim]
        walls = np.asarray(f["walls/position"])[:, :dim] if "walls" in f else np.zeros((0, dim))
    return fluid, walls, dim


# --- pairs inside the support --------------------------------------------------------------------

def count_pairs(a: np.ndarray, b: np.ndarray, radius: float, same: bool, chunk: int = 1 << 21) -> int:
    """Ordered pairs (i in a, j in b) with |a_i - b_j| < radius; with same (b is a) not i = j.
    A cell list of cell size radius: each point of a looks into its 3^dim cells of b."""
    if len(a) == 0 or len(b) == 0:
        return 0
    dim = a.shape[1]
    lo = np.minimum(a.min(axis=0), b.min(axis=0))
    ca = np.floor((a - lo) / radius).astype(np.int64)
    cb = np.floor((b - lo) / radius).astype(np.int64)
    span = np.maximum(ca.max(axis=0), cb.max(axis=0)) + 3
    strides = np.cumprod(np.concatenate(([1], span[:-1])))
    kb = ((cb + 1) * strides).sum(axis=1)  # +1: neighbours of the first cell stay >= 0
    order = np.argsort(kb, kind="stable")
    kb_sorted, b_sorted = kb[order], b[order]
    ka = ((ca + 1) * strides).sum(axis=1)
    r2 = radius * radius
    total = 0
    offsets = np.array(np.meshgrid(*[[-1, 0, 1]] * dim, indexing="ij")).reshape(dim, -1).T
    for off in offsets:
        key = ka + (off * strides).sum()
        first = np.searchsorted(kb_sorted, key, side="left")
        last = np.searchsorted(kb_sorted, key, side="right")
        counts = last - first
        # expand in chunks of about `chunk` candidates
        cum = np.cumsum(counts)
        starts = 0
        while starts < len(a):
            base = cum[starts - 1] if starts > 0 else 0
            stop = int(np.searchsorted(cum, base + chunk, side="right"))
            stop = max(stop, starts + 1)
            sel = slice(starts, stop)
            c = counts[sel]
            if c.sum() > 0:
                rows = np.repeat(np.arange(starts, stop), c)
                pos_in = np.arange(c.sum()) - np.repeat(np.cumsum(c) - c, c)
                cols = np.repeat(first[sel], c) + pos_in
                d = a[rows] - b_sorted[cols]
                inside = (d * d).sum(axis=1) < r2
                if same:
                    inside &= order[cols] != rows
                total += int(inside.sum())
            starts = stop
    return total


def pair_counts(fluid: np.ndarray, walls: np.ndarray, support: float, integrator: str = "position_verlet") -> dict:
    ff = count_pairs(fluid, fluid, support, same=True)
    fw = count_pairs(fluid, walls, support, same=False)
    ww = count_pairs(walls, walls, support, same=True) if len(walls) < 2_000_000 else None
    w = SWEEPS_PER_STEP[integrator]
    return {"ff_ordered": ff, "fw": fw, "ww_ordered": ww, "support": support,
            "per_step": w["ff"] * ff + w["fw"] * fw,
            "neighbours_per_fluid": (ff + fw) / len(fluid) if len(fluid) else 0.0}


def check_kernel_support():
    """The harness's scenes use the default kernel; its support / h is KERNEL_SUPPORT."""
    try:
        from mdsl.models import DEFAULTS, REGISTRY
    except ImportError:
        return
    kernel = REGISTRY.get("kernel", DEFAULTS["kernel"])
    if kernel is not None and getattr(kernel, "support", KERNEL_SUPPORT) != KERNEL_SUPPORT:
        raise SystemExit(f"the default kernel's support is {kernel.support} h, the harness assumes "
                         f"{KERNEL_SUPPORT} h: update KERNEL_SUPPORT")
    if DEFAULTS["integrator"] not in SWEEPS_PER_STEP:
        raise SystemExit(f"the default integrator {DEFAULTS['integrator']}: add its sweeps to SWEEPS_PER_STEP")


# --- PySPH ----------------------------------------------------------------------------------------

def pysph_command(python: Path, which: str, dx: float, steps: int, outdir: Path):
    return [str(python), str(BENCH / "pysph_dam_break.py"), which, "--dx", "%.10g" % dx, "--hdx", str(HDX),
            "--openmp", "--max-steps", str(steps + 1), "--disable-output", "-d", str(outdir), "-q"]


def parse_pysph(text: str) -> dict:
    lines = [ln for ln in text.splitlines() if ln.startswith("PYSPH_BENCH ")]
    if not lines:
        raise RuntimeError("PySPH printed no PYSPH_BENCH line:\n" + text[-3000:])
    return json.loads(lines[-1][len("PYSPH_BENCH "):])


def pysph_metrics(info: dict, threads: int, rss: int) -> dict:
    n, steps, wall = info["n"], info["steps_timed"], info["wall_s"]
    return {"n": n, "n_fluid": info["n_fluid"], "steps": steps, "wall_s": wall, "threads": threads,
            "particle_steps_per_s": n * steps / wall, "ns_per_particle_step": 1e9 * wall / (n * steps),
            "peak_rss_bytes": rss, "bytes_per_particle": rss / n, "h_fluid": info["h_fluid"],
            "m_fluid": info["m_fluid"], "integrator": info["integrator"], "kernel": info["kernel"],
            "counts": info["counts"]}


def run_pysph(python: Path, which: str, dx: float, threads: int, steps: int, outdir: Path) -> dict:
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    env.pop("PYTHONPATH", None)
    rc, text, rss = run_child(pysph_command(python, which, dx, steps, outdir), env=env, cwd=outdir)
    if rc != 0:
        raise RuntimeError(f"PySPH dam_break_{which} exited {rc}:\n{text[-3000:]}")
    return pysph_metrics(parse_pysph(text), threads, rss)


DIFFERENCES = {
    "2d": [
        "kernel: mdsl Wendland C2 (support 2h); PySPH WendlandQuintic (Wendland C2 in 2D, support 2h); h = 1.3 dx both",
        "density: mdsl continuity with Fourtakas et al. 2019 diffusion; PySPH continuity (WCSPHScheme), no diffusion",
        "EOS: Tait gamma = 7 both; c0: mdsl {c0:.3g} m/s (its default for the scene), PySPH 10 sqrt(2 g H) = 62.6 m/s",
        "viscosity: mdsl artificial alpha = 0.01 (the scene's); PySPH artificial alpha = 0.1",
        "walls: mdsl DBC, 3 layers (they cover 2h), floor and two side walls 4 m high; PySPH WCSPHScheme "
        "boundary particles (continuity + Tait like DBC), 4 layers, the same 4 x 4 m tank",
        "integrator: mdsl position Verlet, 2 pair sweeps per step (density, forces); PySPH PECIntegrator, "
        "1 evaluation per step: 1 pair sweep (continuity, momentum with artificial viscosity, XSPH) "
        "plus the EOS and an h update (update_h), and a neighbour search per evaluation",
        "time step: both adaptive (CFL); steps are a fixed count, so dt differences do not enter particle-steps/s",
        "particles: counted as fluid + wall in both (the table gives each)",
        "PySPH times steps 2..N (post_step hook, no compile/start); mdsl times its whole time loop",
    ],
    "3d": [
        "geometry: both PySPH's dam_break_3d tank (3.22 x 1 x 1 m, column 1.228 x 1 x 0.55 m, obstacle "
        "0.16 x 0.4 x 0.161 m at x = 2.5 m), open top; same dx, h = 1.3 dx",
        "walls: mdsl DBC with 3 layers (they cover 2h); PySPH boundary particles (continuity + Tait) from "
        "its lattice with nboundary_layers = 1: the wall face and one row outside, about half mdsl's wall "
        "particles at the same dx (the table gives N)",
        "fluid: PySPH leaves out the lattice rows on the column's faces (0 < x, |y| < 0.5), mdsl fills it "
        "cell-centred: about 6 % more fluid particles in mdsl",
        "kernel: mdsl Wendland C2; PySPH WendlandQuintic (Wendland C2 in 3D)",
        "viscosity: mdsl artificial alpha = 0.01 (the scene's); PySPH alpha = 0.25",
        "integrator: mdsl position Verlet, 2 pair sweeps per step; PySPH EPECIntegrator (evaluate-predict-"
        "evaluate-correct): 2 evaluations per step, each a pair sweep (continuity, momentum, XSPH) and a "
        "neighbour search",
        "c0: mdsl {c0:.3g} m/s (its default for the scene); PySPH 10 sqrt(2 g 0.55 m) = 32.9 m/s",
        "steps: PySPH runs a third of mdsl's steps in 3D (it is slower; particle-steps/s is per step)",
        "PySPH times steps 2..N (post_step hook, no compile/start); mdsl times its whole time loop",
    ],
}


# --- the machine -------------------------------------------------------------------------------

def machine() -> dict:
    info = {"platform": platform.platform(), "python": platform.python_version(),
            "nproc": os.cpu_count(), "load_average_at_start": os.getloadavg()}
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        keep = ("Architecture", "Model name", "CPU(s)", "Thread(s) per core", "Core(s) per socket",
                "Socket(s)", "CPU max MHz", "L1d cache", "L2 cache", "L3 cache", "Hypervisor vendor")
        info["lscpu"] = {k.strip(): v.strip() for k, v in (ln.split(":", 1) for ln in out.splitlines() if ":" in ln)
                         if k.strip() in keep}
    except OSError:
        pass
    try:
        mem = Path("/proc/meminfo").read_text().split("\n", 1)[0]
        info["memory"] = mem.split(":", 1)[1].strip()
    except OSError:
        pass
    try:
        info["cxx"] = subprocess.run(["c++", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    except (OSError, IndexError):
        pass
    try:
        info["mdsl_commit"] = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"],
                                             capture_output=True, text=True).stdout.strip()
    except OSError:
        pass
    return info


# --- the run -----------------------------------------------------------------------------------

def median_of(runs: list, key: str):
    vals = [r[key] for r in runs if r.get(key) is not None]
    return statistics.median(vals) if vals else None


def summarise(runs: list) -> dict:
    keys = ("particle_steps_per_s", "ns_per_particle_step", "pairs_per_s", "wall_s", "wall_s_per_sim_s",
            "bytes_per_particle", "peak_rss_bytes")
    out = {k: median_of(runs, k) for k in keys}
    out["runs"] = runs
    for k in ("n", "n_fluid", "n_wall", "steps", "pairs_per_step"):
        if runs and k in runs[0]:
            out[k] = runs[0][k]
    return out


def steps_for(n: int, budget: float) -> int:
    return int(min(2000, max(10, round(budget / n))))


def fmt(v, scale=1.0, digits=3):
    if v is None:
        return "-"
    return f"{v / scale:.{digits}g}"


def table(results: dict) -> str:
    rows = ["| case | N (fluid + wall) | threads | steps | M particle-steps/s | ns / particle-step | "
            "G pairs/s | bytes/particle (above tiny run) | wall s / sim s | build s | PySPH N | "
            "PySPH M particle-steps/s | mdsl / PySPH | x baseline |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, case in results["cases"].items():
        for t, r in case["threads"].items():
            p = r.get("pysph")
            rows.append("| " + " | ".join([
                name, f"{r['n']} ({r['n_fluid']} + {r['n_wall']})", str(t), str(r["steps"]),
                fmt(r["particle_steps_per_s"], 1e6), fmt(r["ns_per_particle_step"]), fmt(r["pairs_per_s"], 1e9),
                f"{fmt(r['bytes_per_particle'], 1, 4)} ({fmt(r.get('bytes_per_particle_above_tiny'), 1, 3)})",
                fmt(r["wall_s_per_sim_s"], 1, 4), fmt(case["build_s"], 1, 3),
                str(p["n"]) if p else "-", fmt(p["particle_steps_per_s"], 1e6) if p else "-",
                fmt(r.get("ratio_vs_pysph"), 1, 3), fmt(r.get("ratio_vs_baseline"), 1, 3)]) + " |")
    return "\n".join(rows)


def plot(results: dict, path: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    series = [("mdsl 2D dam break", lambda n, c: c["dim"] == 2, "tab:blue", "o"),
              ("mdsl 3D dam break", lambda n, c: c["dim"] == 3 and n.startswith("3d-"), "tab:purple", "s"),
              ("mdsl closed 3D box", lambda n, c: n == "box-3d", "tab:green", "D")]
    for label, keep, colour, marker in series:
        for threads in results["threads"]:
            key = str(threads)
            pts = sorted((c["threads"][key]["n"], c["threads"][key]["ns_per_particle_step"], name)
                         for name, c in results["cases"].items() if keep(name, c) and key in c["threads"])
            if not pts:
                continue
            first = threads == results["threads"][0]
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=marker, color=colour,
                    linestyle="-" if first else "--", markerfacecolor=colour if first else "white",
                    label=f"{label}, {threads} thread{'s' if threads > 1 else ''}")
            for n, v, name in pts:
                ax.annotate(name, (n, v), textcoords="offset points", xytext=(4, 4), fontsize=7)
    for dim, colour in ((2, "tab:red"), (3, "tab:gray")):
        for threads in results["threads"]:
            key = str(threads)
            pts = [(c["threads"][key]["pysph"]["n"], c["threads"][key]["pysph"]["ns_per_particle_step"])
                   for c in results["cases"].values()
                   if c["dim"] == dim and key in c["threads"] and c["threads"][key].get("pysph")]
            if pts:
                first = threads == results["threads"][0]
                ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="x" if first else "+", color=colour,
                        linestyle="none", markersize=9,
                        label=f"PySPH dam_break_{dim}d, {threads} thread{'s' if threads > 1 else ''}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ticks = [t for t in (3e3, 1e4, 2e4, 5e4, 1e5, 2e5, 5e5, 1e6, 2e6, 5e6)]
    ax.set_xticks(ticks, [f"{t / 1e6:g}M" if t >= 1e6 else f"{t / 1e3:g}k" for t in ticks])
    ax.xaxis.set_minor_formatter(NullFormatter())
    ns = [ln.get_xdata() for ln in ax.get_lines()]
    if ns:
        lo, hi = min(min(x) for x in ns), max(max(x) for x in ns)
        ax.set_xlim(lo / 1.4, hi * 1.6)
    ax.set_xlabel("particles N (fluid + wall)")
    ax.set_ylabel("wall time per particle-step (ns)")
    m = results["machine"]
    ax.set_title(f"{results['when']}, {m.get('lscpu', {}).get('Model name', '')}, {m.get('nproc')} CPUs, "
                 f"medians of {results['reps']}", fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=6.5, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", help="comma-separated subset of: " + ", ".join(c.name for c in CASES))
    ap.add_argument("--threads", default=None, help="comma-separated thread counts (default 1,2; 1 on one core)")
    ap.add_argument("--reps", type=int, default=3, help="repetitions per case and thread count (default 3)")
    ap.add_argument("--budget", type=float, default=6e6,
                    help="particle-steps per run: steps = budget / N, within 10..2000 (default 6e6)")
    ap.add_argument("--quick", action="store_true", help=f"cases {','.join(QUICK)}, 1 repetition, budget 2e6")
    ap.add_argument("--no-pysph", action="store_true", help="mdsl only")
    ap.add_argument("--work", type=Path, default=None, help="build/run folder (default: a temporary one)")
    ap.add_argument("--out", type=Path, default=RESULTS, help="results folder (default bench/results)")
    ap.add_argument("--no-docs-plot", action="store_true", help="do not copy the plot to docs/")
    ap.add_argument("--replot", type=Path, metavar="JSON",
                    help="only redraw the plot and the table of an earlier run's JSON")
    ap.add_argument("--pairs", default="float", choices=("float", "double", "scalar"),
                    help="the pair loop of the timed solvers (mdslc --pairs; default float: SIMD lanes)")
    ap.add_argument("--baseline", default="scalar", choices=("scalar", "double", "float", "none"),
                    help="a second build with this pair loop, timed in the same interleaved runs: the "
                         "table's 'x baseline' column (default scalar; none: skip it)")
    ap.add_argument("--busy", type=int, default=0, metavar="K",
                    help="run K CPU-bound processes beside the timed runs (a busy node; default 0)")
    args = ap.parse_args(argv)

    if args.replot:
        results = json.loads(args.replot.read_text())
        png = args.out / "time_per_particle_step.png"
        plot(results, png)
        if not args.no_docs_plot and args.out == RESULTS:
            shutil.copy(png, REPO / "docs" / "performance_time_per_particle_step.png")
        print(table(results))
        return 0
    if args.quick:
        args.cases = args.cases or ",".join(QUICK)
        args.reps = 1 if args.reps == 3 else args.reps
        args.budget = 2e6 if args.budget == 6e6 else args.budget
    names = args.cases.split(",") if args.cases else [c.name for c in CASES]
    unknown = [n for n in names if n not in {c.name for c in CASES}]
    if unknown:
        ap.error(f"unknown case(s) {', '.join(unknown)}; choose from {', '.join(c.name for c in CASES)}")
    cases = [c for c in CASES if c.name in names]
    threads = [int(t) for t in args.threads.split(",")] if args.threads else ([1, 2] if (os.cpu_count() or 1) > 1 else [1])
    check_kernel_support()

    pysph_python, pysph_why = None, "not asked (--no-pysph)"
    if not args.no_pysph and any(c.pysph for c in cases):
        sys.path.insert(0, str(BENCH))
        import pysph_env
        pysph_python, pysph_why = pysph_env.ensure()
        if pysph_python is None:
            print(f"\n*** PySPH is not available: {pysph_why}\n*** mdsl runs alone; no ratios.\n",
                  file=sys.stderr, flush=True)

    work = args.work or Path(tempfile.mkdtemp(prefix="mdsl-bench-"))
    work.mkdir(parents=True, exist_ok=True)
    results = {"when": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "machine": machine(),
               "threads": threads, "reps": args.reps, "budget": args.budget,
               "pysph": {"available": pysph_python is not None, "why_not": "" if pysph_python else pysph_why,
                         "version": "1.0b2"},
               "definitions": {
                   "particle_steps_per_s": "(fluid + wall particles) x steps / wall seconds of the time loop",
                   "pairs_per_s": "needed (row, neighbour) interactions within the support per step "
                                  "(2 FF + 3 FW for position Verlet with DBC), x steps / wall seconds",
                   "bytes_per_particle": "peak RSS of the solver process / N",
                   "bytes_per_particle_above_tiny": "(peak RSS - peak RSS of a tiny run of the same dimension) / N",
                   "wall_s_per_sim_s": "wall seconds / simulated seconds reached"},
               "cases": {}}
    log = lambda *a: print(*a, file=sys.stderr, flush=True)  # noqa: E731

    # The memory baselines: a tiny scene per dimension.
    tiny_rss = {}
    for dim in sorted({c.dim for c in cases}):
        template = DAM_2D if dim == 2 else DAM_3D
        exe = work / f"tiny_{dim}d"
        build(scene_text(template, TINY[dim], exe.name), exe)
        r = run_mdsl(exe, 1, 10, work, None)
        tiny_rss[dim] = r["peak_rss_bytes"]
        log(f"tiny {dim}D run ({r['n']} particles): peak RSS {r['peak_rss_bytes'] / 2**20:.1f} MiB")
    results["tiny_rss_bytes"] = {str(k): v for k, v in tiny_rss.items()}
    # what the launcher itself hands down (run_child of /bin/true): a floor under every peak RSS
    results["launcher_rss_bytes"] = run_child(["true"])[2]

    busy = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(args.busy)]
    results["busy_processes"] = args.busy
    try:
        run_cases(cases, args, threads, work, results, tiny_rss, pysph_python, log)
    finally:
        for proc in busy:  # only the processes started here, each by its own handle
            proc.kill()
            proc.wait()
    finish(results, cases, args)
    if args.work is None:  # the temporary build folder: solvers, scenes, stats
        shutil.rmtree(work, ignore_errors=True)
    return 0


def run_cases(cases, args, threads, work, results, tiny_rss, pysph_python, log):
    for case in cases:
        exe = work / ("case_" + case.name.replace("-", "_"))
        log(f"{case.name}: building ({case.note}, dx = {case.dx} m)")
        build_s = build(scene_text(case.template, case.dx, exe.name), exe, args.pairs)
        base_exe = None
        if args.baseline != "none" and args.baseline != args.pairs:
            base_exe = work / (exe.name + "_" + args.baseline)
            build(scene_text(case.template, case.dx, exe.name), base_exe, args.baseline)
        # the start state, for the pair count and N
        snap_dir = work / (exe.name + "_start")
        rc, text, _ = run_child([str(exe), "--threads", "1", "--max-steps", "1", "--quiet", "--out", str(snap_dir),
                                 "--stats", str(work / (exe.name + ".start.json"))], cwd=work)
        if rc != 0:
            raise RuntimeError(f"{exe.name} (start) exited {rc}:\n{text[-2000:]}")
        snap = sorted(snap_dir.glob(f"{exe.name}_00000.h5"))[0]
        fluid, walls, dim = read_snapshot(snap)
        pairs = pair_counts(fluid, walls, KERNEL_SUPPORT * HDX * case.dx)
        shutil.rmtree(snap_dir, ignore_errors=True)
        n = len(fluid) + len(walls)
        steps = steps_for(n, args.budget)
        log(f"  built in {build_s:.1f} s; {len(fluid)} fluid + {len(walls)} wall; "
            f"{pairs['neighbours_per_fluid']:.1f} neighbours per fluid particle; {steps} steps per run")
        start_stats = json.loads((work / (exe.name + ".start.json")).read_text())
        entry = {"c0": start_stats["c0"], "dim": dim, "dx": case.dx, "h": HDX * case.dx, "note": case.note, "build_s": build_s,
                 "pairs": pairs, "pair_loop": args.pairs, "baseline": args.baseline if base_exe else None,
                 "threads": {}}
        use_pysph = case.pysph and pysph_python is not None
        pysph_dir = work / (exe.name + "_pysph")
        if use_pysph:
            pysph_dir.mkdir(exist_ok=True)
            log(f"  PySPH dam_break_{case.pysph}: warm-up (builds its extension once)")
            t0 = time.perf_counter()
            try:
                warm = run_pysph(pysph_python, case.pysph, case.dx, threads[0], 3, pysph_dir)
                log(f"    {time.perf_counter() - t0:.0f} s; {warm['n']} particles {warm['counts']}, "
                    f"h = {warm['h_fluid']:.5g} m, m = {warm['m_fluid']:.5g} kg")
            except RuntimeError as e:
                log(f"*** PySPH failed, mdsl runs alone for this case: {e}")
                entry["pysph_error"] = str(e)[-2000:]
                use_pysph = False
        # 2D: the same steps; 3D: a third of them (PySPH is several times slower there)
        pysph_steps = steps if case.pysph == "2d" else max(10, steps // 3)
        runs = {t: [] for t in threads}
        pruns = {t: [] for t in threads}
        bruns = {t: [] for t in threads}
        for rep in range(args.reps):
            for t in threads:
                r = run_mdsl(exe, t, steps, work, pairs)
                runs[t].append(r)
                msg = f"  rep {rep + 1} threads {t}: mdsl {r['particle_steps_per_s'] / 1e6:.3g} M p-steps/s"
                if base_exe:
                    b = run_mdsl(base_exe, t, steps, work, pairs)
                    bruns[t].append(b)
                    msg += f" ({args.baseline} {b['particle_steps_per_s'] / 1e6:.3g} M)"
                if use_pysph:
                    try:
                        p = run_pysph(pysph_python, case.pysph, case.dx, t, pysph_steps, pysph_dir)
                    except RuntimeError as e:  # one failed run: the case goes on without PySPH
                        log(f"*** PySPH failed; the case goes on with mdsl alone: {e}")
                        entry["pysph_error"] = str(e)[-2000:]
                        use_pysph = False
                        pruns = {k: [] for k in threads}
                    else:
                        pruns[t].append(p)
                        msg += f", PySPH {p['particle_steps_per_s'] / 1e6:.3g} M ({p['n']} particles)"
                log(msg)
        for t in threads:
            s = summarise(runs[t])
            s["bytes_per_particle_above_tiny"] = (s["peak_rss_bytes"] - tiny_rss[dim]) / s["n"]
            if bruns[t]:
                s["baseline"] = summarise(bruns[t])
                s["ratio_vs_baseline"] = s["particle_steps_per_s"] / s["baseline"]["particle_steps_per_s"]
            if pruns[t]:
                ps = summarise(pruns[t])
                ps.update({k: pruns[t][0][k] for k in ("h_fluid", "m_fluid", "integrator", "kernel", "counts")})
                s["pysph"] = ps
                # the ratio of the medians of the interleaved runs
                s["ratio_vs_pysph"] = s["particle_steps_per_s"] / ps["particle_steps_per_s"]
            entry["threads"][str(t)] = s
        if use_pysph:
            entry["differences_vs_pysph"] = [d.format(c0=entry["c0"]) for d in DIFFERENCES[case.pysph]]
        results["cases"][case.name] = entry


def finish(results, cases, args):
    def ratio(case, t):
        try:
            return results["cases"][case]["threads"][str(t)]["ratio_vs_pysph"]
        except KeyError:
            return None
    results["ratio_vs_pysph"] = ratio("2d-40k", 2)
    results["ratio_vs_pysph_3d"] = ratio("3d-50k", 2)

    args.out.mkdir(parents=True, exist_ok=True)
    stamp = time.strftime("%Y%m%d-%H%M%S", time.gmtime())
    for p in (args.out / f"speed-{stamp}.json", args.out / "latest.json"):
        p.write_text(json.dumps(results, indent=1) + "\n")
    png = args.out / "time_per_particle_step.png"
    plot(results, png)
    if not args.no_docs_plot and args.out == RESULTS:
        shutil.copy(png, REPO / "docs" / "performance_time_per_particle_step.png")

    print(f"\n## mdsl speed ({results['when']}, {results['machine'].get('lscpu', {}).get('Model name', '?')}, "
          f"medians of {args.reps})\n")
    print(table(results))
    print(f"\nratio_vs_pysph (2D 40k, 2 threads): {fmt(results['ratio_vs_pysph'])}; "
          f"3D (3d-50k, 2 threads): {fmt(results['ratio_vs_pysph_3d'])}")
    if not results["pysph"]["available"]:
        print(f"\nPySPH was not run: {results['pysph']['why_not']}")
    for which in sorted({c.pysph for c in cases if c.pysph and results['cases'][c.name].get('differences_vs_pysph')}):
        print(f"\nWhat differs from PySPH's dam_break_{which}:")
        case = next(c for c in results["cases"].values() if c.get("differences_vs_pysph") and c["dim"] == int(which[0]))
        for d in case["differences_vs_pysph"]:
            print(f"- {d}")
    print(f"\nJSON: {args.out / 'latest.json'}; plot: {png}")


if __name__ == "__main__":
    sys.exit(main())
