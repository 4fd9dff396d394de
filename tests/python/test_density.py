"""The density models: their formulas against float64 values worked out here, independently of
the C++ (numpy, the kernel and the equation of state written again from their papers), and the
hydrostatics of a column at rest, which is what Fourtakas et al. (2019) were made for.

The formula tests compile one small C++ program per dimension that builds the pair context of
every pair of a cloud of particles the way the generated solver does and calls each model's pair,
gather and finish functions; Python sums the same formulas over the same cloud.
"""
from __future__ import annotations

import csv
import math
import subprocess
from collections import defaultdict

import numpy as np
import pytest

from mdsl.backend import build

from conftest import REPO, SCENES

RHO0, C0, H_OVER_DX, DELTA, GAMMA = 1000.0, 40.0, 1.3, 0.1, 7
G = 9.81


# --- the formulas, in float64 -------------------------------------------------------------------

def wendland(r, h, dim):
    """Wendland C2 with support 2h (Dehnen & Aly 2012, Table 1): W and F = W'/r."""
    alpha = 7 / (4 * math.pi * h * h) if dim == 2 else 21 / (16 * math.pi * h ** 3)
    q = r / h
    t = np.clip(1 - q / 2, 0, None)
    w = alpha * t ** 4 * (2 * q + 1)
    # dW/dq = alpha * (-2 t^3 (2q+1) + 2 t^4) = -5 alpha q t^3, dW/dr = that / h, F = dW/dr / r
    f = -5 * alpha * t ** 3 / (h * h)
    return w, f


def tait_density(p):
    b = RHO0 * C0 * C0 / GAMMA
    return RHO0 * (1 + p / b) ** (1 / GAMMA)


def cloud(dim, n_side, seed, walls=True):
    """A jittered lattice of fluid particles (and a row of walls below it): positions, densities
    (a smooth field plus noise), velocities, kinds; spacing dx = 1."""
    rng = np.random.default_rng(seed)
    axes = [np.arange(n_side, dtype=float)] * dim
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, dim)
    pos = grid + rng.uniform(-0.2, 0.2, grid.shape)
    kind = np.zeros(len(pos), dtype=int)
    if walls:
        wall = np.stack(np.meshgrid(*([np.arange(n_side, dtype=float)] * (dim - 1)), indexing="ij"),
                        -1).reshape(-1, dim - 1)
        wall = np.concatenate([wall, np.full((len(wall), 1), -1.0)], axis=1)
        pos = np.concatenate([pos, wall])
        kind = np.concatenate([kind, np.ones(len(wall), dtype=int)])
    rho = RHO0 * (1 + 0.01 * np.sin(pos[:, 0]) + 0.005 * pos[:, -1]) + rng.uniform(-2, 2, len(pos))
    vel = rng.uniform(-0.5, 0.5, pos.shape)
    return pos, rho, vel, kind


def pairs(pos, h):
    """Every pair (i, j) within the support 2h, i itself included: (i, j, r_ij, r)."""
    out = []
    for i in range(len(pos)):
        rij = pos[i] - pos
        r = np.sqrt((rij * rij).sum(1))
        for j in np.nonzero(r < 2 * h)[0]:
            out.append((i, j, rij[j], r[j]))
    return out


def reference(pos, rho, kind, dim, gravity):
    """Per particle: summation, Shepard, the delta-SPH gradient and the Fourtakas and delta-SPH
    diffusion rates, from the papers' formulas (fluid rows; walls: summation only)."""
    h = H_OVER_DX
    mass = RHO0 * 1.0 ** dim
    eta2 = 0.01 * h * h
    coeff = 2 * DELTA * h * C0
    n = len(pos)
    summ, num, den = np.zeros(n), np.zeros(n), np.zeros(n)
    a_mat = np.zeros((n, dim, dim))
    g_raw = np.zeros((n, dim))
    plist = pairs(pos, h)
    for i, j, rij, r in plist:
        w, f = wendland(r, h, dim)
        summ[i] += mass * w
        num[i] += mass * w
        den[i] += mass / rho[j] * w
        if kind[i] == 0 and kind[j] == 0:
            grad = f * rij                      # grad_i W_ij
            v = mass / rho[j]
            a_mat[i] += np.outer(-rij, grad) * v    # r_ji (x) grad_i W_ij V_j
            g_raw[i] += (rho[j] - rho[i]) * grad * v
    grad_l = np.zeros((n, dim))
    fallback = np.zeros(n, dtype=bool)
    for i in range(n):
        if kind[i] != 0:
            continue
        lam = np.linalg.eigvalsh(0.5 * (a_mat[i] + a_mat[i].T)).min()
        if lam >= 0.2:
            grad_l[i] = np.linalg.solve(a_mat[i], g_raw[i])
        else:
            grad_l[i], fallback[i] = g_raw[i], True
    fourtakas, antuono = np.zeros(n), np.zeros(n)
    for i, j, rij, r in plist:
        if kind[i] != 0 or kind[j] != 0 or i == j:
            continue
        w, f = wendland(r, h, dim)
        v = mass / rho[j]
        r_ji = -rij
        grad = f * rij
        # Fourtakas: psi = 2 (rho_ji^T - rho_ji^H) r_ji / (r^2 + eta^2); p^H_j - p^H_i = rho0 g.(r_j - r_i)
        rho_h = tait_density(RHO0 * np.dot(gravity, r_ji)) - RHO0
        psi = 2 * ((rho[j] - rho[i]) - rho_h) * r_ji / (r * r + eta2)
        fourtakas[i] += coeff / 2 * np.dot(psi, grad) * v
        # Antuono: psi = 2 [(rho_j - rho_i) - (G_i + G_j) . r_ji / 2] r_ji / (r^2 + eta^2)
        psi = 2 * ((rho[j] - rho[i]) - 0.5 * np.dot(grad_l[i] + grad_l[j], r_ji)) * r_ji / (r * r + eta2)
        antuono[i] += coeff / 2 * np.dot(psi, grad) * v
    summ_walls = np.where(kind == 0, summ, np.maximum(summ, RHO0))
    return {"summation": summ_walls, "shepard": num / den, "gradient": grad_l,
            "fourtakas": fourtakas, "antuono": antuono, "fallback": fallback}


# --- the same through the C++ headers -----------------------------------------------------------

DRIVER = r"""
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>
#include "mdsl/pair.hpp"
#include "mdsl/models/Kernel_Wendland1995.hpp"
#include "mdsl/models/EOS_Tait_Monaghan1994.hpp"
#include "mdsl/models/Boundary_Crespo2007.hpp"
#include "mdsl/models/DensityDiffusion_Fourtakas2019.hpp"
#include "mdsl/models/DensityDiffusion_Antuono2010.hpp"
#include "mdsl/models/Density_Colagrossi2003.hpp"
#include "mdsl/models/Density_Monaghan1992.hpp"
using mdsl::real;
constexpr int dim = @DIM@;
constexpr real h = @H@, rho0 = @RHO0@, c0 = @C0@, mass = @MASS@, eta2 = 0.01 * @H@ * @H@, coeff = 2 * @DELTA@ * @H@ * @C0@;
const std::vector<std::array<real, dim>> pos = {@POS@};
const std::vector<real> rho = {@RHOS@};
const std::vector<std::array<real, dim>> vel = {@VEL@};
const std::vector<int> kind = {@KIND@};

int main() {
    const mdsl::WendlandC2<dim> kernel{h};
    const mdsl::TaitEOS<7> eos{rho0, c0, 7};
    const mdsl::BoundaryDynamicCrespo2007 walls{rho0};
    const mdsl::DensityDiffusionFourtakas2019<dim> fourtakas{coeff, eta2, rho0, {@GRAVITY@}};
    const mdsl::DensityDiffusionAntuono2010<dim> antuono{coeff, eta2, 0};
    const mdsl::DensityShepardColagrossi2003 shepard{1, dim};
    const mdsl::DensitySummationMonaghan1992 summation{};
    const std::size_t n = pos.size();
    std::vector<std::vector<real>> fields(dim + 1, std::vector<real>(n, 0));
    std::vector<real*> ptrs;
    for (auto& f : fields) ptrs.push_back(f.data());
    auto pair_of = [&](std::size_t i, std::size_t j) {
        mdsl::Pair<dim> p{};
        p.i = std::uint32_t(i), p.j = std::uint32_t(j);
        p.r2 = 0, p.vdotr = 0;
        for (int d = 0; d < dim; ++d) {
            p.rij[d] = pos[i][d] - pos[j][d];
            p.vij[d] = vel[i][d] - vel[j][d];
            p.r2 += p.rij[d] * p.rij[d];
            p.vdotr += p.vij[d] * p.rij[d];
        }
        p.r = std::sqrt(p.r2);
        p.W = kernel.W(p.r);
        p.F = kernel.F(p.r);
        p.fluid_j = kind[j] == 0;
        p.rho_i = rho[i], p.rho_j = rho[j];
        p.rho_ji = rho[j] - rho[i];
        p.inv_rho_i = 1 / rho[i], p.inv_rho_j = 1 / rho[j];
        p.m_j = mass;
        return p;
    };
    auto neighbours = [&](std::size_t i, auto&& f) {
        for (std::size_t j = 0; j < n; ++j) {
            real r2 = 0;
            for (int d = 0; d < dim; ++d) r2 += (pos[i][d] - pos[j][d]) * (pos[i][d] - pos[j][d]);
            if (r2 < 4 * h * h) f(pair_of(i, j));
        }
    };
    // The gather sweeps (fluid rows), as GatherRows runs them.
    for (std::size_t i = 0; i < n; ++i) {
        if (kind[i] != 0) continue;
        mdsl::DensityDiffusionAntuono2010<dim>::Gather<dim> g{};
        mdsl::DensityShepardColagrossi2003::Gather<dim> s{};
        neighbours(i, [&](const mdsl::Pair<dim>& p) { antuono.gather(p, g); shepard.gather(p, s); });
        antuono.finish(g, std::uint32_t(i), ptrs.data());
        shepard.finish(s, std::uint32_t(i), ptrs.data());
    }
    for (std::size_t i = 0; i < n; ++i) {
        mdsl::Rates<dim> sum{}, f{}, a{};
        neighbours(i, [&](const mdsl::Pair<dim>& p) {
            summation.pair(p, sum);
            if (kind[i] == 0) {
                fourtakas.pair(p, f, eos);
                antuono.pair(p, a, const_cast<const real* const*>(ptrs.data()));
            }
        });
        const real summed = kind[i] == 0 ? sum.rho : walls.limit(sum.rho);
        std::printf("%zu %.17g %.17g %.17g %.17g", i, double(summed), double(fields[dim][i]),
                    double(f.drho), double(a.drho));
        for (int d = 0; d < dim; ++d) std::printf(" %.17g", double(fields[d][i]));
        std::printf("\n");
    }
}
"""


def run_driver(tmp_path, pos, rho, vel, kind, dim, gravity):
    def vecs(a):
        return ", ".join("{" + ", ".join(repr(float(x)) for x in row) + "}" for row in a)
    text = DRIVER
    for key, value in (("DIM", str(dim)), ("MASS", repr(RHO0)), ("RHO0", repr(RHO0)), ("C0", repr(C0)),
                       ("DELTA", repr(DELTA)), ("H", repr(H_OVER_DX)), ("POS", vecs(pos)),
                       ("RHOS", ", ".join(repr(float(x)) for x in rho)), ("VEL", vecs(vel)),
                       ("KIND", ", ".join(str(int(k)) for k in kind)),
                       ("GRAVITY", ", ".join(repr(float(g)) for g in gravity))):
        text = text.replace(f"@{key}@", value)
    source = tmp_path / f"driver{dim}.cpp"
    source.write_text(text)
    exe = tmp_path / f"driver{dim}"
    toolchain = build.find_toolchain(openmp=False, extra_flags=("-O1",))
    result = subprocess.run([toolchain.cxx, *toolchain.compile_flags, str(source), "-o", str(exe)],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr[-3000:]
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout
    rows = np.array([[float(x) for x in line.split()] for line in out.splitlines()])
    return {"summation": rows[:, 1], "shepard": rows[:, 2], "fourtakas": rows[:, 3],
            "antuono": rows[:, 4], "gradient": rows[:, 5:5 + dim]}


@pytest.mark.parametrize("dim", [2, 3])
def test_density_models_match_their_formulas_in_float64(dim, tmp_path):
    """Summation, Shepard, Fourtakas and delta-SPH (its renormalised gradient included, and the
    fallback where the renormalisation matrix is near singular) on a jittered cloud over a wall
    row, against numpy. Every fluid row of the cloud and every wall row is compared."""
    n_side = 7 if dim == 2 else 5
    pos, rho, vel, kind = cloud(dim, n_side, seed=dim)
    gravity = np.zeros(dim)
    gravity[-1] = -G   # rho^H of a neighbour about 15 kg/m^3 here, the noise 2
    cpp = run_driver(tmp_path, pos, rho, vel, kind, dim, gravity)
    ref = reference(pos, rho, kind, dim, gravity)
    fluid = kind == 0
    assert ref["fallback"].any() and not ref["fallback"].all()   # both branches are compared
    np.testing.assert_allclose(cpp["summation"], ref["summation"], rtol=1e-12)
    np.testing.assert_allclose(cpp["shepard"][fluid], ref["shepard"][fluid], rtol=1e-12)
    scale = np.abs(ref["gradient"][fluid]).max()
    np.testing.assert_allclose(cpp["gradient"][fluid], ref["gradient"][fluid], rtol=1e-9, atol=1e-11 * scale)
    for key in ("fourtakas", "antuono"):
        scale = np.abs(ref[key][fluid]).max()
        assert scale > 0
        np.testing.assert_allclose(cpp[key][fluid], ref[key][fluid], rtol=1e-9, atol=1e-11 * scale)


@pytest.mark.parametrize("dim", [2, 3])
def test_the_corrections_vanish_where_they_should(dim, tmp_path):
    """On a regular lattice of fluid (no walls: its bottom and top rows have cut supports, like a
    free surface): Fourtakas' term is zero for the hydrostatic density of its own gravity where
    Molteni's (the same sum without rho^H) is not, most of all where the support is cut; delta-SPH
    is zero for a linear density field (to round-off) where the support is full; Shepard returns a
    constant density exactly, and summation gives rho0 times the lattice's kernel sum (1.0105 for
    Wendland C2 at h = 1.3 dx in 2D, Python's sum)."""
    n_side = 9 if dim == 2 else 7
    axes = [np.arange(n_side, dtype=float)] * dim
    pos = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, dim)
    kind = np.zeros(len(pos), dtype=int)
    vel = np.zeros_like(pos)
    gravity = np.zeros(dim)
    gravity[-1] = -0.05 * G   # p/B up to 1.4 % at the bottom, as in a 1 m tank with c0 = 10 sqrt(2gH)
    top = pos[:, -1].max()
    hydro = tait_density(RHO0 * 0.05 * G * (top - pos[:, -1]))
    mid = (n_side - 1) / 2
    def at(z):
        return int(np.argmin(((pos[:, :-1] - mid) ** 2).sum(1) + (pos[:, -1] - z) ** 2))
    cpp = run_driver(tmp_path, pos, hydro, vel, kind, dim, gravity)
    molteni = reference(pos, hydro, kind, dim, np.zeros(dim))["fourtakas"]   # rho^H = 0: Molteni
    scale = 2 * DELTA * H_OVER_DX * C0
    for z in (0.0, mid, top):   # the bottom row, the middle, the top row
        i = at(z)
        # What is left is second order in p/B: rho(p_j) - rho(p_i) against rho(p_j - p_i) - rho0.
        assert abs(cpp["fourtakas"][i]) < 0.02 * abs(molteni[i]) + 1e-12 * scale, z
    assert abs(molteni[at(0.0)]) > 100 * abs(molteni[at(mid)])   # Molteni drains at the cut supports
    linear = RHO0 + 3.0 * pos[:, 0] - 2.0 * pos[:, -1]
    cpp = run_driver(tmp_path, pos, linear, vel, kind, dim, gravity)
    centre = at(mid)
    assert abs(cpp["antuono"][centre]) < 1e-9 * scale * 3.0
    expected = np.zeros(dim)
    expected[0], expected[-1] = 3.0, -2.0
    np.testing.assert_allclose(cpp["gradient"][centre], expected, rtol=1e-10, atol=1e-12)
    cpp = run_driver(tmp_path, pos, np.full(len(pos), 1003.0), vel, kind, dim, gravity)
    np.testing.assert_allclose(cpp["shepard"], 1003.0, rtol=1e-13)
    if dim == 2:
        assert cpp["summation"][centre] == pytest.approx(1010.47, abs=0.01)


# --- a column at rest ---------------------------------------------------------------------------

STILL_TANK = (SCENES / "still_tank.mdsl").read_text()
DX, TANK_H = 0.05, 1.0
# h/dx = 1.5 instead of the scene's 1.3: on a lattice the SPH pressure gradient of Wendland C2 has
# first moment -sum_j F y_ij^2 V_j = 0.974 at h/dx = 1.3 (0.997 at 1.5; 2D, Python's sum), so at
# 1.3 a column that keeps its density settles near 1.027 rho0 g (H - y) whatever the density
# model (measured: continuity 1.03-1.05, fourtakas2019 1.02-1.04 at dx = H/20). At 1.5 the test
# sees the density model, not the kernel's moment.
HYDROSTATIC = STILL_TANK.replace(r"\smoothing{0.065}", r"\smoothing{0.075}")
assert HYDROSTATIC != STILL_TANK


def bottom_row_ratio(csv_text: str):
    """{t: mean over the bottom fluid row of p / (rho0 g (H - y))} from the solver's CSV."""
    sums = defaultdict(lambda: [0.0, 0])
    for row in csv.DictReader(csv_text.splitlines()):
        y = float(row["y"])
        if y < DX:
            s = sums[float(row["t"])]
            s[0] += float(row["p"]) / (RHO0 * G * (TANK_H - y))
            s[1] += 1
    return {t: s[0] / s[1] for t, s in sorted(sums.items())}


def window_means(ratios, width=0.5):
    """Means over windows of `width` seconds (t = 0 left out): the snapshots sample the start-up
    acoustic wave (period 4H/c0 = 0.09 s), which is noise to a hydrostatic test."""
    out = defaultdict(list)
    for t, r in ratios.items():
        if t > 0:
            out[math.ceil(t / width - 1e-9)].append(r)
    return [sum(v) / len(v) for _, v in sorted(out.items())]


def test_fourtakas_keeps_a_column_at_rest_hydrostatic_and_molteni_drains_it(build_scene, tmp_path):
    """The issue's hydrostatics test: with fourtakas2019 the bottom-row pressure of the still tank
    stays within 2 % of rho0 g (H - y) for 5 s with no downward trend; molteni2009, the same term
    with the hydrostatic part left in, drains the column (the measurement that motivated it).
    Measured (dx = H/20, h/dx = 1.5, 0.5 s windows): fourtakas2019 1.013 -> 1.015 over 5 s (each
    snapshot in 1.003-1.021); molteni2009 0.981, 0.955, 0.938, 0.926 in the first four windows
    (0.876 by 5 s). About 20 s of CPU for the two runs."""
    results = {}
    for name, t_end in (("fourtakas2019", 5.0), ("molteni2009", 2.0)):
        solver = build_scene(HYDROSTATIC + f"\\model{{density}}{{{name}}}\n", f"hydrostatic_{name}")
        solver.run("--out", "", "--csv", "p.csv", "--csv-fields", "p", "--every", "0.05",
                   "--t-end", str(t_end), "--threads", "1", "--quiet", cwd=tmp_path)
        results[name] = window_means(bottom_row_ratio((tmp_path / "p.csv").read_text()))
    fourtakas, molteni = results["fourtakas2019"], results["molteni2009"]
    assert len(fourtakas) == 10 and len(molteni) == 4
    assert all(abs(r - 1) < 0.02 for r in fourtakas), fourtakas
    assert fourtakas[-1] - fourtakas[1] > -0.005, fourtakas          # no downward trend after 1 s
    assert molteni[0] - molteni[-1] > 0.03, molteni                  # molteni keeps falling ...
    assert fourtakas[3] - molteni[3] > 0.05, (fourtakas, molteni)    # ... far below fourtakas


@pytest.mark.parametrize("name", ["antuono2010", "shepard"])
def test_the_other_corrected_models_keep_the_column_too(name, build_scene, tmp_path):
    """delta-SPH and the Shepard re-initialisation (every 30 steps: 100 times in the run) run end
    to end on the still tank and keep it at rest and hydrostatic over 1 s. Measured: bottom row
    within 1.0-1.025 of rho0 g (H - y), max speed 0.01 sqrt(gH)."""
    solver = build_scene(HYDROSTATIC + f"\\model{{density}}{{{name}}}\n", f"hydrostatic_{name}")
    _, stats = solver.run_with_stats(tmp_path, "--out", "", "--csv", "p.csv", "--csv-fields", "p",
                                     "--every", "0.05", "--t-end", "1", "--threads", "1")
    assert stats["status"] == "ok"
    assert stats["max_speed"] < 0.05 * math.sqrt(G * TANK_H)
    means = window_means(bottom_row_ratio((tmp_path / "p.csv").read_text()))
    assert all(abs(r - 1) < 0.03 for r in means), means


def test_summation_writes_the_summed_density_from_the_start(build_scene, tmp_path):
    """summation sums the density from the positions before the first step, fluid and walls: at
    t = 0 an interior fluid particle of the lattice has rho0 times its kernel sum (Python's, as in
    test_the_corrections_vanish_where_they_should but at the scene's h/dx = 1.3), the top row the
    deficit of a support cut by the free surface, and no wall is below rho0."""
    solver = build_scene(STILL_TANK + "\\model{density}{summation}\n", "still_summation")
    solver.run("--out", "", "--csv", "rho.csv", "--t-end", "0.01", "--every", "0.01", "--threads", "1", "--quiet",
               cwd=tmp_path)
    rows = [r for r in csv.DictReader((tmp_path / "rho.csv").read_text().splitlines())
            if float(r["t"]) == 0]
    h = 0.065
    offsets = np.arange(-4, 5) * DX
    r = np.hypot(*np.meshgrid(offsets, offsets))
    full = RHO0 * DX * DX * wendland(r, h, 2)[0].sum()
    cut = RHO0 * DX * DX * wendland(r[:5, :], h, 2)[0].sum()   # nothing above the top row
    def density_at(x, y):
        return next(float(q["rho"]) for q in rows
                    if abs(float(q["x"]) - x) < 1e-9 and abs(float(q["y"]) - y) < 1e-9)
    assert density_at(0.475, 0.475) == pytest.approx(full, rel=1e-8)   # the CSV's 9 digits
    assert density_at(0.475, 0.975) == pytest.approx(cut, rel=1e-8)
    assert full > 1.01 * RHO0 and cut < 0.8 * RHO0


# --- the scene language -------------------------------------------------------------------------

# A pool without gravity (c0 given), no walls: nothing hydrostatic for fourtakas2019 to remove.
POOL = r"""
\system{still}
\region{pool}{rectangle}
\constraint{x}{0, 1}
\constraint{y}{0, 0.5}
\fluid{water}{pool}
\density{1000}
\smoothing{0.02}
\soundspeed{20}
"""


def diagnostics(text):
    from mdsl.diagnostics import DiagnosticSink
    from mdsl.frontend.check import check
    from mdsl.frontend.parser import parse
    sink = DiagnosticSink()
    scene = check(parse(text, "scene.mdsl", sink), sink)
    return scene, [(d.severity, d.message, d.span.line, d.span.col) for d in sink.items]


def test_fourtakas_without_gravity_is_molteni_and_says_so():
    text = POOL + "\\model{density}{fourtakas2019}\n"
    scene, items = diagnostics(text)
    assert scene is not None
    assert items == [("warning", "density model 'fourtakas2019' without gravity is 'molteni2009'", 10, 17)]
    from mdsl import pipeline
    cpp, compiled = pipeline.compile_to_cpp(text, "scene.mdsl")
    assert compiled.program.uses("density", "molteni2009")
    assert "DensityDiffusionMolteni2009 density_diffusion" in cpp and "Fourtakas" not in cpp
    # With gravity it is itself, and the scene's g reaches its constructor through `gravity`.
    cpp, _ = pipeline.compile_to_cpp((SCENES / "still_tank.mdsl").read_text().replace(
        r"\parameter{g}{9.81}", r"\parameter{g}{9.5}") + "\\model{density}{fourtakas2019}\n", "s.mdsl")
    assert "constexpr std::array<real, dim> gravity = {0.0, -9.5};" in cpp
    assert "DensityDiffusionFourtakas2019<dim> density_diffusion{diffusion_coeff, eta2, rho0, gravity};" in cpp
    assert "density_diffusion.pair(p, s, eos);" in cpp


@pytest.mark.parametrize("value, ok", [("30", True), ("1", True), ("0", False), ("2.5", False)])
def test_shepard_every_is_a_whole_number_of_steps(value, ok):
    text = POOL + "\\model{density}{shepard}\n\\parameter{shepard_every}{" + value + "}\n"
    scene, items = diagnostics(text)
    if ok:
        assert scene is not None and items == []
        from mdsl import pipeline
        cpp, _ = pipeline.compile_to_cpp(text, "scene.mdsl")
        assert f"constexpr int shepard_every = {value};" in cpp
        assert "if (shepard.due(ev.step)) after_step(ev, shepard);" in cpp
    else:
        assert scene is None
        assert items == [("error", f"parameter 'shepard_every' must be a whole number, 1 or more, "
                                   f"found {value}", 11, 27)]


def test_only_the_chosen_density_model_leaves_code():
    """The gather sweep, the after-step hook, the kernel value of the pair and the summed-density
    paths appear only with the models that use them."""
    from mdsl import pipeline
    base = (SCENES / "still_tank.mdsl").read_text()
    code = {m: pipeline.compile_to_cpp(base + f"\\model{{density}}{{{m}}}\n", "s.mdsl")[0]
            for m in ("molteni2009", "antuono2010", "shepard", "summation")}
    assert "gather(grid, particles, source, density_gradient);" in code["antuono2010"]
    assert "after_step(ev, shepard)" in code["shepard"]
    assert "particles.rho.swap(particles.drho);" in code["summation"]
    assert "walls.balance(" not in code["summation"] and "walls.balance(" in code["shepard"]
    for m, cpp in code.items():
        assert ("p.W = kernel.W(p.r);" in cpp) == (m in ("shepard", "summation")), m
        assert ("gather(grid, particles, source, density_gradient);" in cpp) == (m == "antuono2010"), m
        assert ("after_step(ev," in cpp) == (m == "shepard"), m
        assert ("rho.swap" in cpp) == (m == "summation"), m
