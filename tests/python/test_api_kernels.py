"""mechanics_dsl.domains.fluids.SPHKernels against the C++ runtime's kernels
(include/mdsl/models/Kernel_*.hpp, compiled here with g++ and printed for a grid of r/h),
against their normalisation (unit integral over the line, plane or space, numerically), and
their gradients and Laplacians against finite differences of W."""
from __future__ import annotations

import math
import shutil
import subprocess

import numpy as np
import pytest

from mdsl.models import REGISTRY
from mechanics_dsl.domains.fluids import KERNEL_NAMES, SPHKernels

from conftest import REPO

CPP_TYPES = {"wendland_c2": "WendlandC2", "wendland_c4": "WendlandC4",
             "cubic_spline": "CubicSpline", "quintic_spline": "QuinticSpline",
             "muller2003": "MullerKernels"}
H = 0.013      # an h that is not a round number, so a constant off by a power of h shows
Q = np.concatenate([np.linspace(0.0, 3.2, 161), [1e-4, 0.999999, 1.000001, 1.999999, 2.000001,
                                                 2.999999]])

CPP = r"""
#include <cstdio>
#include "mdsl/models/Kernel_MonaghanLattanzio1985.hpp"
#include "mdsl/models/Kernel_Morris1997.hpp"
#include "mdsl/models/Kernel_Muller2003.hpp"
#include "mdsl/models/Kernel_Wendland1995.hpp"

static const double qs[] = {QS};

template <class K>
void print(const char* name, double h) {
    const K k(h);
    for (double q : qs) {
        const double r = q * h;
        std::printf("%s %d %.17g %.17g %.17g %.17g\n", name, K::dim, r, k.W(r), k.F(r), k.L(r));
    }
}

template <int D>
void muller(double h) {
    const mdsl::MullerKernels<D> k(h);
    for (double q : qs) {
        const double r = q * h;
        std::printf("spiky_viscosity %d %.17g %.17g %.17g\n", D, r, k.spiky_W(r),
                    q > 0 ? k.viscosity_W(r) : 0.0);
    }
}

int main() {
    const double h = H_VALUE;
PRINTS
    muller<2>(h);
    muller<3>(h);
}
"""


@pytest.fixture(scope="module")
def cpp_values(tmp_path_factory):
    """{(name, dim): (r, W, F, L)} and {dim: (r, spiky_W, viscosity_W)} as the C++ computes them."""
    cxx = shutil.which("g++")
    if cxx is None:
        pytest.skip("g++ is not installed")
    tmp = tmp_path_factory.mktemp("kernels_cpp")
    prints = "\n".join(f'    print<mdsl::{t}<{d}>>("{n}", h);'
                       for n, t in CPP_TYPES.items() for d in (2, 3))
    src = (CPP.replace("QS", ", ".join(repr(float(q)) for q in Q))
           .replace("H_VALUE", repr(H)).replace("PRINTS", prints))
    (tmp / "k.cpp").write_text(src)
    subprocess.run([cxx, "-std=c++17", "-O0", "-I", str(REPO / "include"), str(tmp / "k.cpp"),
                    "-o", str(tmp / "k")], check=True, capture_output=True, text=True)
    out = subprocess.run([str(tmp / "k")], check=True, capture_output=True, text=True).stdout
    table, extra = {}, {}
    for line in out.splitlines():
        name, dim, *nums = line.split()
        target = extra if name == "spiky_viscosity" else table
        key = int(dim) if name == "spiky_viscosity" else (name, int(dim))
        target.setdefault(key, []).append([float(x) for x in nums])
    return ({k: np.array(v).T for k, v in table.items()}, {k: np.array(v).T for k, v in extra.items()})


def test_the_registry_kernels_are_all_here():
    assert set(KERNEL_NAMES) == set(REGISTRY.names("kernel"))
    for name in KERNEL_NAMES:
        assert SPHKernels.get(name).support_factor == REGISTRY.get("kernel", name).support


@pytest.mark.parametrize("name", sorted(CPP_TYPES))
@pytest.mark.parametrize("dim", [2, 3])
def test_same_values_as_the_cpp_runtime(cpp_values, name, dim):
    r, W, F, L = cpp_values[0][(name, dim)]
    k = SPHKernels.get(name, dim)
    scale = abs(k.W(0.0, H))
    np.testing.assert_allclose(k.W(r, H), W, rtol=1e-13, atol=1e-15 * scale)
    fscale = np.max(np.abs(F[r > 0.01 * H]))
    np.testing.assert_allclose(k.F(r, H), F, rtol=1e-12, atol=1e-14 * fscale)
    np.testing.assert_allclose(k.L(r, H), L, rtol=1e-12, atol=1e-13 * np.max(np.abs(L)))
    assert np.any(W > 0) and np.all(W[r >= k.support(H) * (1 + 1e-9)] == 0)


@pytest.mark.parametrize("dim", [2, 3])
def test_seed_names_are_the_muller_set_of_the_runtime(cpp_values, dim):
    r, W, F, L = cpp_values[0][("muller2003", dim)]
    np.testing.assert_allclose(SPHKernels.poly6(r, H, dim=dim), W, rtol=1e-13, atol=1e-300)
    np.testing.assert_allclose(SPHKernels.spiky_gradient(r, H, dim=dim), F * r, rtol=1e-12,
                               atol=1e-14 * np.max(np.abs(F * r)))
    np.testing.assert_allclose(SPHKernels.viscosity_laplacian(r, H, dim=dim), L, rtol=1e-13)
    r2, spiky, visc = cpp_values[1][dim]
    np.testing.assert_allclose(SPHKernels.spiky(r2, H, dim=dim), spiky, rtol=1e-13, atol=1e-300)
    pos = r2 > 0
    np.testing.assert_allclose(SPHKernels.viscosity(r2[pos], H, dim=dim), visc[pos], rtol=1e-12,
                               atol=1e-12 * np.max(np.abs(visc[pos])))
    # The page's call: distances only, the default dimension (2).
    assert SPHKernels.poly6(0.01, 0.02) == SPHKernels.poly6(0.01, 0.02, dim=2)


def _integral(f, h, support, dim, n=20000):
    """The integral of a radial function over the line, plane or space (midpoint rule in r)."""
    edges = np.linspace(0.0, support, n + 1)
    r = 0.5 * (edges[1:] + edges[:-1])
    shell = {1: 2.0, 2: 2 * math.pi * r, 3: 4 * math.pi * r * r}[dim]
    return np.sum(f(r, h) * shell) * (support / n)


ALL = [(n, d) for n in KERNEL_NAMES for d in (1, 2, 3)]


@pytest.mark.parametrize("name,dim", ALL)
def test_unit_integral(name, dim):
    k = SPHKernels.get(name, dim)
    assert _integral(k.W, H, k.support(H), dim) == pytest.approx(1.0, rel=1e-6)


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_the_muller_set_integrates_to_one(dim):
    """F and L of muller2003 come from the Spiky and viscosity kernels: they integrate to 1 too."""
    assert _integral(lambda r, h: SPHKernels.spiky(r, h, dim), H, 2 * H, dim) == \
        pytest.approx(1.0, rel=1e-6)
    # The 2D/3D viscosity kernels are singular (integrably) at r = 0: a fine grid.
    assert _integral(lambda r, h: SPHKernels.viscosity(r, h, dim), H, 2 * H, dim, n=400000) == \
        pytest.approx(1.0, rel=2e-4)


def _potential(name, dim):
    """The kernel whose derivatives a kernel's F and L are (muller2003: Spiky, viscosity)."""
    if name == "muller2003":
        return (lambda r, h: SPHKernels.spiky(r, h, dim)), (lambda r, h: SPHKernels.viscosity(r, h, dim))
    k = SPHKernels.get(name, dim)
    return k.W, k.W


@pytest.mark.parametrize("name,dim", ALL)
def test_gradient_and_laplacian_against_finite_differences(name, dim):
    k = SPHKernels.get(name, dim)
    grad_of, lap_of = _potential(name, dim)
    # Away from r = 0 (the viscosity kernel is singular there) and off the branch points.
    r = np.linspace(0.07, 0.97 * k.support_factor, 57) * H
    e = 1e-5 * H
    dW = (grad_of(r + e, H) - grad_of(r - e, H)) / (2 * e)
    np.testing.assert_allclose(k.dWdr(r, H), dW, rtol=1e-6, atol=1e-8 * np.max(np.abs(dW)))
    e = 1e-4 * H
    d2 = (lap_of(r + e, H) - 2 * lap_of(r, H) + lap_of(r - e, H)) / (e * e)
    d1 = (lap_of(r + e, H) - lap_of(r - e, H)) / (2 * e)
    lap = d2 + (dim - 1) * d1 / r
    np.testing.assert_allclose(k.L(r, H), lap, rtol=1e-4, atol=1e-5 * np.max(np.abs(lap)))


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_vector_gradient(dim):
    rng = np.random.default_rng(dim)
    rij = rng.uniform(-2.2 * H, 2.2 * H, size=(7, 5, dim))
    k = SPHKernels.get("wendland_c2", dim)
    g = SPHKernels.wendland_c2_gradient(rij, H, dim=dim, vectors=True)
    assert g.shape == rij.shape
    # Against the finite difference of W(|x|) along each axis.
    e = 1e-6 * H
    for d in range(dim):
        step = np.zeros(dim)
        step[d] = e
        fd = (k.W(np.linalg.norm(rij + step, axis=-1), H)
              - k.W(np.linalg.norm(rij - step, axis=-1), H)) / (2 * e)
        np.testing.assert_allclose(g[..., d], fd, rtol=1e-6, atol=1e-9 * np.max(np.abs(fd)))
    # Spiky with vectors: the gradient is dW/dr along the unit vector.
    s = SPHKernels.spiky_gradient(rij, H, dim=dim, vectors=True)
    dist = np.linalg.norm(rij, axis=-1)
    np.testing.assert_allclose(s, (SPHKernels.spiky_gradient(dist, H, dim=dim) / dist)[..., None] * rij,
                               rtol=1e-12)


def test_shapes_and_bad_input():
    r = np.linspace(0, 0.05, 12).reshape(3, 4)
    assert SPHKernels.poly6(r, 0.02).shape == (3, 4)
    assert np.ndim(SPHKernels.cubic_spline(0.01, 0.02)) == 0
    with pytest.raises(ValueError, match="dim must be 1, 2 or 3"):
        SPHKernels.poly6(r, 0.02, dim=4)
    with pytest.raises(ValueError, match="positive"):
        SPHKernels.poly6(r, -0.02)
    with pytest.raises(ValueError, match=">= 0"):
        SPHKernels.poly6(-r, 0.02)
    with pytest.raises(ValueError, match="trailing axis of length dim = 3"):
        SPHKernels.spiky_gradient(np.zeros((4, 2)), 0.02, dim=3, vectors=True)
    with pytest.raises(ValueError, match="did you mean 'cubic_spline'"):
        SPHKernels.get("cubic_splin")


# --- RegionDef and ParticleGenerator against include/mdsl/geometry.hpp -----------------------

from mechanics_dsl import compiler_pkg  # noqa: E402
from mechanics_dsl.compiler_pkg import ParticleGenerator  # noqa: E402
from mechanics_dsl.parser import RegionDef  # noqa: E402

#: (case, generator, args, dx, layers): each lattice function of geometry.hpp, 2D and 3D, with
#: spacings that do not divide the extents.
LATTICES = [
    ("box2", "fill_box", {"lo": (0.0, 0.0), "hi": (0.3, 0.2)}, 0.02, 0),
    ("box2_odd", "fill_box", {"lo": (0.013, -0.1), "hi": (0.41, 0.177)}, 0.0137, 0),
    ("box3", "fill_box", {"lo": (0.0, -0.02, 0.01), "hi": (0.1, 0.07, 0.05)}, 0.0093, 0),
    ("ball2", "fill_ball", {"center": (0.1, -0.3), "radius": 0.077}, 0.01, 0),
    ("ball3", "fill_ball", {"center": (0.1, 0.2, 0.3), "radius": 0.05}, 0.011, 0),
    ("segment", "wall_segment", {"a": (0.0, 0.01), "b": (0.6, 0.1), "away": (0.1, -1.0)}, 0.02, 3),
    ("flat2", "wall_flat_box", {"lo": (0.0, -0.01), "hi": (0.5, -0.01), "away": (0.0, -1.0)}, 0.02, 3),
    ("flat3", "wall_flat_box", {"lo": (0.0, 0.0, -0.01), "hi": (0.2, 0.13, -0.01),
                                "away": (0.0, 0.0, -1.0)}, 0.017, 2),
    ("flat3_periodic", "wall_flat_box_periodic",
     {"lo": (0.0, 0.0, -0.01), "hi": (0.2, 0.13, -0.01), "away": (0.0, 0.0, -1.0),
      "periodic": (True, False, False)}, 0.02, 2),
    ("solid2", "wall_solid_box", {"lo": (0.33, 0.02), "hi": (0.4, 0.13)}, 0.0123, 2),
    ("solid3", "wall_solid_box", {"lo": (0.0, 0.0, 0.0), "hi": (0.1, 0.06, 0.09)}, 0.01, 2),
    ("shell2", "wall_solid_ball", {"center": (0.5, 0.3), "radius": 0.05}, 0.01, 3),
    ("shell3", "wall_solid_ball", {"center": (0.0, 0.01, 0.0), "radius": 0.04}, 0.0097, 2),
]


def _cpp_vec(v):
    return f"mdsl::Vec<{len(v)}>({', '.join(repr(float(x)) for x in v)})"


def _cpp_call(generator, args, dx, layers):
    dim = len(next(iter(args.values())))
    parts = []
    for key, value in args.items():
        if key == "periodic":
            parts.append(f"std::array<bool, {dim}>{{{', '.join('true' if p else 'false' for p in value)}}}")
        else:
            parts.append(_cpp_vec(value) if isinstance(value, tuple) else repr(float(value)))
    parts.append(repr(dx))
    if generator.startswith("wall"):
        parts.append(str(layers))
    template = "" if generator == "wall_segment" else f"<{dim}>"
    return dim, f"mdsl::{generator}{template}({', '.join(parts)}, pts)"


@pytest.fixture(scope="module")
def cpp_lattices(tmp_path_factory):
    """{case: (n, dim) array} of the points geometry.hpp's functions make."""
    cxx = shutil.which("g++")
    if cxx is None:
        pytest.skip("g++ is not installed")
    from mdsl.backend import build
    import os
    eigen = build._find_eigen(os.environ)
    body = []
    for case, generator, args, dx, layers in LATTICES:
        dim, call = _cpp_call(generator, args, dx, layers)
        body.append(f'    {{ mdsl::Points<{dim}> pts; {call}; dump("{case}", pts); }}')
    # The merge of overlapping walls: the rows of two flat walls meeting at a corner.
    body.append('    { mdsl::Points<2> pts; '
                + _cpp_call("wall_flat_box", LATTICES[6][2], 0.02, 3)[1] + "; "
                + _cpp_call("wall_flat_box", {"lo": (-0.01, -0.01), "hi": (-0.01, 0.3),
                                              "away": (-1.0, 0.0)}, 0.02, 3)[1] + "; "
                + 'mdsl::remove_near_duplicates<2>(pts, 0.01); dump("merged", pts); }')
    src = ("#include <cstdio>\n#include \"mdsl/geometry.hpp\"\n"
           "template <int D> void dump(const char* c, const mdsl::Points<D>& pts) {\n"
           "    for (const auto& p : pts) { std::printf(\"%s\", c);\n"
           "        for (int d = 0; d < D; ++d) std::printf(\" %.17g\", double(p[d]));\n"
           "        std::printf(\"\\n\"); } }\n"
           "int main() {\n" + "\n".join(body) + "\n}\n")
    tmp = tmp_path_factory.mktemp("lattices_cpp")
    (tmp / "l.cpp").write_text(src)
    subprocess.run([cxx, "-std=c++17", "-O0", "-I", str(REPO / "include"), *eigen, str(tmp / "l.cpp"),
                    "-o", str(tmp / "l")], check=True, capture_output=True, text=True)
    out = subprocess.run([str(tmp / "l")], check=True, capture_output=True, text=True).stdout
    table = {}
    for line in out.splitlines():
        case, *nums = line.split()
        table.setdefault(case, []).append([float(x) for x in nums])
    return {k: np.array(v) for k, v in table.items()}


@pytest.mark.parametrize("case,generator,args,dx,layers", LATTICES, ids=[c[0] for c in LATTICES])
def test_lattices_are_geometry_hpp_bit_for_bit(cpp_lattices, case, generator, args, dx, layers):
    mine = compiler_pkg.evaluate(generator, args, dx, layers)
    theirs = cpp_lattices[case]
    assert mine.shape == theirs.shape and len(mine) > 0
    np.testing.assert_array_equal(mine, theirs)


def test_merged_walls_are_geometry_hpp(cpp_lattices):
    pts = np.concatenate([compiler_pkg.evaluate("wall_flat_box", LATTICES[6][2], 0.02, 3),
                          compiler_pkg.evaluate("wall_flat_box", {"lo": (-0.01, -0.01), "hi": (-0.01, 0.3),
                                                                  "away": (-1.0, 0.0)}, 0.02, 3)])
    merged = compiler_pkg.remove_near_duplicates(pts, 0.01)
    assert len(merged) < len(pts)           # the corner overlaps, so something was merged
    np.testing.assert_array_equal(merged, cpp_lattices["merged"])


def test_seed_particle_generator_example():
    region = RegionDef('rectangle', {'x': (0, 1), 'y': (0, 0.5)})
    particles = ParticleGenerator.generate(region, spacing=0.02)
    assert f"Generated {len(particles)} particles" == "Generated 1250 particles"
    assert particles.shape == (1250, 2)
    np.testing.assert_allclose(particles[0], (0.01, 0.01))
    np.testing.assert_allclose(particles[-1], (0.99, 0.49))
    assert np.all(np.diff(particles[:50, 0]) > 0)          # x fastest, the solver's id order


def test_particle_counts_agree_with_the_compilers_lattice_counts():
    from mdsl.ir import lattice
    ball = RegionDef("sphere", {"center": (0, 0, 0.5), "radius": 0.1})
    n = len(ParticleGenerator.generate(ball, 0.013))
    assert n == lattice.fill_ball((0, 0, 0.5), 0.1, 0.013)
    shell = ParticleGenerator.generate_boundary(ball, 0.013, layers=2)
    assert len(shell) == lattice.wall_solid_ball((0, 0, 0.5), 0.1, 0.013, 2)
    assert np.all(np.linalg.norm(shell - (0, 0, 0.5), axis=1) < 0.1)


def test_region_errors():
    with pytest.raises(ValueError, match="did you mean 'rectangle'"):
        RegionDef("rectangel", {"x": (0, 1), "y": (0, 1)})
    with pytest.raises(ValueError, match="needs a constraint on 'y'"):
        RegionDef("rectangle", {"x": (0, 1)})
    with pytest.raises(ValueError, match="a > b"):
        RegionDef("box", {"x": (1, 0), "y": (0, 1)})
    with pytest.raises(ValueError, match="a line has no z"):
        RegionDef("line", {"x": (0, 1), "y": (0, 0), "z": (0, 0)})
    with pytest.raises(ValueError, match="ends coincide"):
        RegionDef("line", {"x": (1, 1), "y": (0, 0)})
    with pytest.raises(ValueError, match="radius must be > 0"):
        RegionDef("circle", {"center": (0, 0), "radius": 0})
    with pytest.raises(ValueError, match="'center' and 'radius', not axis constraints"):
        RegionDef("circle", {"x": (0, 1)})
    with pytest.raises(ValueError, match="needs 2 numbers"):
        RegionDef("rectangle", {"x": (0, 1, 2), "y": (0, 1)})
    with pytest.raises(ValueError, match="finite"):
        RegionDef("rectangle", {"x": (0, float("inf")), "y": (0, 1)})
    with pytest.raises(ValueError, match="cannot hold fluid"):
        ParticleGenerator.generate(RegionDef("line", {"x": (0, 1), "y": (0, 0)}), 0.1)
    with pytest.raises(ValueError, match="no particle fits"):
        ParticleGenerator.generate(RegionDef("rectangle", {"x": (0, 1), "y": (0, 0.01)}), 0.1)
    with pytest.raises(ValueError, match="spacing must be positive"):
        ParticleGenerator.generate(RegionDef("rectangle", {"x": (0, 1), "y": (0, 1)}), 0)
    with pytest.raises(ValueError, match="pass fluid="):
        ParticleGenerator.generate_boundary(RegionDef("line", {"x": (0, 1), "y": (0, 0)}), 0.1)
    # A wall through the fluid: the compiler's own diagnostic.
    with pytest.raises(ValueError, match="wall1|interior"):
        ParticleGenerator.generate_walls(
            [RegionDef("line", {"x": (0, 1), "y": (0, 0)}), RegionDef("line", {"x": (0, 1), "y": (0.5, 0.5)})],
            0.05, fluid=RegionDef("rectangle", {"x": (0, 1), "y": (0, 1)}))
    box = RegionDef("rectangle", {"x": (0, 1), "y": (0, 0.5)})
    assert box.to_mdsl("tank") == "\\region{tank}{rectangle}\n\\constraint{x}{0.0, 1.0}\n\\constraint{y}{0.0, 0.5}\n"
