"""ParticleGenerator against a solver's own particles, and CppGenerator's solvers: they build
(with and without OpenMP), run, keep their mass and particle count, and compute what the solver
of the equivalent scene computes.

The builds use CXXFLAGS=-O1 (after mdslc's -O3: the last -O wins) to keep this file near a minute
on a loaded machine; both solvers of a comparison are built with the same flags."""
from __future__ import annotations

import json
import os

import numpy as np
import pytest

from mechanics_dsl.codegen import CppGenerator
from mechanics_dsl.compiler_pkg import ParticleGenerator
from mechanics_dsl.parser import RegionDef

h5py = pytest.importorskip("h5py")

DX, H, C0, G = 0.02, 0.026, 15.0, 9.81
DOMAIN = ((-0.2, -0.2), (0.8, 0.6))
FLUID = RegionDef("rectangle", {"x": (0, 0.3), "y": (0, 0.2)})
# Every kind of wall a 2D scene has: a line (floor), a flat box (the left side), a slanted line,
# a solid box and a circle.
WALLS = [RegionDef("line", {"x": (-0.05, 0.6), "y": (0, 0)}),
         RegionDef("rectangle", {"x": (0, 0), "y": (0, 0.4)}),
         RegionDef("line", {"x": (0.45, 0.62), "y": (0, 0.1)}),
         RegionDef("rectangle", {"x": (0.33, 0.4), "y": (0.02, 0.13)}),
         RegionDef("circle", {"center": (0.52, 0.3), "radius": 0.05})]


def _scene() -> str:
    text = ["\\system{api_walls}", FLUID.to_mdsl("water_zone")]
    for k, w in enumerate(WALLS):
        text += [w.to_mdsl(f"wall{k}"), f"\\boundary{{wall{k}}}"]
    text += [RegionDef("rectangle", {"x": (DOMAIN[0][0], DOMAIN[1][0]),
                                     "y": (DOMAIN[0][1], DOMAIN[1][1])}).to_mdsl("box"),
             "\\domain{box}", "\\fluid{water}{water_zone}", "\\density{1000}",
             f"\\smoothing{{{H}}}", f"\\spacing{{{DX}}}", f"\\soundspeed{{{C0}}}",
             f"\\parameter{{g}}{{{G}}}", "\\parameter{layers}{3}"]
    return "\n".join(text) + "\n"


@pytest.fixture(scope="module")
def quick_builds():
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("CXXFLAGS", "-O1")
        yield


def _snapshot(folder, name, index):
    with h5py.File(folder / f"{name}_{index:05d}.h5", "r") as f:
        return {g: {k: f[g][k][()] for k in ("position", "density", "velocity", "id")}
                for g in ("fluid", "walls")}


@pytest.fixture(scope="module")
def reference(quick_builds, build_scene, tmp_path_factory):
    """The scene's solver, run for 8 steps: (snapshot 0, the last snapshot, csv text, stats)."""
    solver = build_scene(_scene(), "api_walls")
    tmp = tmp_path_factory.mktemp("api_reference")
    _, stats = solver.run_with_stats(tmp, "--max-steps", "8", "--out", "out", "--csv", "run.csv",
                                     "--every", "1e-4", "--t-end", "0.01")
    last = max(int(p.stem.rsplit("_", 1)[1]) for p in (tmp / "out").glob("api_walls_*.h5"))
    return (_snapshot(tmp / "out", "api_walls", 0), _snapshot(tmp / "out", "api_walls", last),
            (tmp / "run.csv").read_text(), stats, last)


def test_fluid_and_walls_are_the_solvers_own(reference):
    start, _, csv, stats, _ = reference
    fluid = ParticleGenerator.generate(FLUID, DX)
    walls = ParticleGenerator.generate_walls(WALLS, DX, layers=3, fluid=FLUID)
    assert stats["n_fluid"] == len(fluid) and stats["n_boundary"] == len(walls)
    # The snapshot's rows are in id order; fluid ids first, then the walls in scene order.
    np.testing.assert_array_equal(start["fluid"]["position"][:, :2], fluid)
    np.testing.assert_array_equal(start["walls"]["position"][:, :2], walls)
    # The CSV's first block (t = 0): the fluid at %.9g.
    rows = np.array([[float(x) for x in line.split(",")] for line in csv.splitlines()[1:]])
    first = rows[rows[:, 0] == 0.0]
    np.testing.assert_allclose(first[:, 2:4], fluid, rtol=1e-8, atol=1e-12)
    # One wall alone is its own rows (the merge only removes where walls meet).
    floor = ParticleGenerator.generate_boundary(WALLS[0], DX, 3, fluid=FLUID)
    np.testing.assert_array_equal(floor, walls[:len(floor)])


@pytest.fixture(scope="module")
def generated(quick_builds, tmp_path_factory):
    """A CppGenerator solver for the scene's particles, built and run as the reference."""
    tmp = tmp_path_factory.mktemp("api_generated")
    fluid = ParticleGenerator.generate(FLUID, DX)
    walls = ParticleGenerator.generate_walls(WALLS, DX, layers=3, fluid=FLUID)
    generator = CppGenerator(enable_openmp=True, enable_simd=True)
    cpp = generator.generate_sph(particles=fluid, boundaries=walls,
                                 parameters={"h": H, "rho0": 1000, "c_s": C0, "g": G, "dx": DX,
                                             "domain": DOMAIN, "name": "api_points"})
    (tmp / "sph_solver.cpp").write_text(cpp)
    exe = generator.build(tmp / "sph_solver.cpp", tmp / "sph_solver")
    from conftest import Solver
    _, stats = Solver(exe).run_with_stats(tmp, "--max-steps", "8", "--out", "out", "--every", "1e-4",
                                          "--t-end", "0.01")
    return cpp, fluid, walls, tmp, stats


def test_generated_solver_runs_the_given_particles(generated, reference):
    cpp, fluid, walls, tmp, stats = generated
    assert "static constexpr double table[" in cpp and "enable_simd" in cpp
    assert stats["status"] == "ok" and stats["steps"] == 8
    assert stats["n_fluid"] == len(fluid) and stats["n_boundary"] == len(walls)
    assert stats["n_removed"] == 0 and stats["mass_final"] == stats["mass_initial"]
    assert stats["mass_initial"] == pytest.approx(len(fluid) * 1000 * DX ** 2, rel=1e-12)
    start = _snapshot(tmp / "out", "api_points", 0)
    np.testing.assert_array_equal(start["fluid"]["position"][:, :2], fluid)
    np.testing.assert_array_equal(start["walls"]["position"][:, :2], walls)


def test_generated_solver_computes_what_the_scene_solver_does(generated, reference):
    """The same particles, numbers and domain: the same run, to round-off (the free surface of
    the hydrostatic start is the particles' top + dx/2 here, the region's top there)."""
    _, _, _, tmp, stats = generated
    _, ref_last, _, ref_stats, last = reference
    mine = _snapshot(tmp / "out", "api_points", last)
    assert stats["steps"] == ref_stats["steps"] and stats["t_end"] == pytest.approx(ref_stats["t_end"], rel=1e-12)
    moved = np.max(np.abs(ref_last["fluid"]["position"] - _snapshot(tmp / "out", "api_points", 0)["fluid"]["position"]))
    assert moved > 1e-7                           # the comparison is of a run that did something
    for group in ("fluid", "walls"):
        np.testing.assert_allclose(mine[group]["position"], ref_last[group]["position"], rtol=0, atol=1e-12)
        np.testing.assert_allclose(mine[group]["density"], ref_last[group]["density"], rtol=1e-12)
        np.testing.assert_allclose(mine[group]["velocity"], ref_last[group]["velocity"], rtol=0, atol=1e-10)


def test_seed_call_without_openmp_in_3d(quick_builds, tmp_path):
    """The page's call (h, rho0, c_s; the spacing measured) on 3D particles, built without
    -fopenmp: it runs on one thread and keeps every particle and its mass."""
    fluid_region = RegionDef("box", {"x": (0, 0.1), "y": (0, 0.08), "z": (0, 0.1)})
    fluid = ParticleGenerator.generate(fluid_region, 0.01)
    floor = ParticleGenerator.generate_boundary(
        RegionDef("box", {"x": (-0.02, 0.12), "y": (-0.02, 0.1), "z": (0, 0)}), 0.01, 3, fluid=fluid_region)
    generator = CppGenerator(enable_openmp=False, enable_simd=False)
    cpp_code = generator.generate_sph(particles=fluid, boundaries=floor,
                                      parameters={"h": 0.013, "rho0": 1000, "c_s": 20})
    assert "OpenMP off" in cpp_code and "-fopenmp" not in cpp_code.split("\n", 3)[2]
    with open(tmp_path / "sph_solver.cpp", "w") as f:
        f.write(cpp_code)
    exe = generator.build(tmp_path / "sph_solver.cpp", tmp_path / "sph_solver")
    from conftest import Solver
    _, stats = Solver(exe).run_with_stats(tmp_path, "--max-steps", "5", "--out", "")
    assert stats["dim"] == 3 and stats["threads"] == 1 and stats["steps"] == 5
    assert stats["n_fluid"] == len(fluid) == 800 and stats["n_boundary"] == len(floor)
    assert stats["n_removed"] == 0 and stats["mass_final"] == stats["mass_initial"]
    assert stats["mass_initial"] == pytest.approx(800 * 1000 * 0.01 ** 3, rel=1e-9)


def test_bad_parameters():
    fluid = ParticleGenerator.generate(FLUID, DX)
    g = CppGenerator()
    with pytest.raises(ValueError, match="did you mean 'rho0'"):
        g.generate_sph(particles=fluid, parameters={"h": H, "rho": 1000})
    with pytest.raises(ValueError, match="smoothing length 'h'"):
        g.generate_sph(particles=fluid, parameters={"rho0": 1000})
    with pytest.raises(ValueError, match="'c_s' must be > 0"):
        g.generate_sph(particles=fluid, parameters={"h": H, "c_s": -1})
    with pytest.raises(ValueError, match="without gravity"):
        g.generate_sph(particles=fluid, parameters={"h": H, "g": 0})
    with pytest.raises(ValueError, match=r"\(n, 2\) or \(n, 3\)"):
        g.generate_sph(particles=fluid[:, 0], parameters={"h": H, "c_s": 20})
    with pytest.raises(ValueError, match="are 3D but the fluid particles are 2D"):
        g.generate_sph(particles=fluid, boundaries=np.zeros((4, 3)), parameters={"h": H, "c_s": 20})
    with pytest.raises(ValueError, match="did you mean 'cubic_spline'"):
        g.generate_sph(particles=fluid, parameters={"h": H, "c_s": 20, "kernel": "cubic_splin"})
    # What the compiler refuses comes back with its diagnostics: a wall outside the domain.
    with pytest.raises(ValueError, match="outside the domain"):
        g.generate_sph(particles=fluid, boundaries=np.array([[5.0, 0.0]]),
                       parameters={"h": H, "c_s": 20, "domain": DOMAIN})


def test_a_scene_cannot_make_a_points_source():
    """The explicit-points source exists for this API only: the scene language has no way to it."""
    from mdsl.pipeline import compile_program
    from conftest import EXAMPLES
    program = compile_program((EXAMPLES / "seed_dam_break.mdsl").read_text(), "seed").program
    assert all(s.generator != "points" for s in program.sources)
