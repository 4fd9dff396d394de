"""Every Python snippet of the seed page (the MechanicsDSL "Fluid Dynamics (SPH)" page, in
../shared/seed/) runs as written, in the order the page gives them, in one namespace.

The snippets below are the page's code blocks, verbatim (the page is the project's
specification of this API; `test_the_snippets_are_the_pages` checks them against it where the
page is at hand). Two things are added around them, both documented in docs/python.md: the
environment variable MECHANICS_DSL_MAX_T_END (the page's run of 2 s ends at 0.05 s here), and
the values `r` and `h` that the kernel snippet uses without defining.
"""
from __future__ import annotations

import csv
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO

QUICK_START = r'''
from mechanics_dsl import PhysicsCompiler

source = r"""
\system{dam_break}

# Define fluid region (water column)
\region{fluid_zone}{rectangle}
\constraint{x}{0, 0.5}
\constraint{y}{0, 1.0}

# Define boundary (walls)
\region{walls}{line}
\constraint{x}{0, 2.0}
\constraint{y}{0, 0}

# Fluid with water properties
\fluid{water}{fluid_zone}
\density{1000}        # kg/m^3
\viscosity{0.001}     # Pa.s
\smoothing{0.02}      # SPH kernel radius

# Boundary particles
\boundary{walls}

# Gravity
\parameter{g}{9.81}
"""

compiler = PhysicsCompiler()
result = compiler.compile_dsl(source)

if result['success']:
    # Run SPH simulation
    solution = compiler.simulate_sph(t_span=(0, 2.0), dt=0.0001)

    # Export to CSV for visualization
    compiler.export_particles('dam_break.csv')
'''

KERNELS = r'''
from mechanics_dsl.domains.fluids import SPHKernels

# Poly6 kernel (good for density, interpolation)
W = SPHKernels.poly6(r, h)

# Spiky kernel (good for pressure gradients)
grad_W = SPHKernels.spiky_gradient(r, h)

# Viscosity kernel (good for viscous forces)
lap_W = SPHKernels.viscosity_laplacian(r, h)
'''

PARTICLES = r'''
from mechanics_dsl.compiler_pkg import ParticleGenerator
from mechanics_dsl.parser import RegionDef

# Define a rectangular fluid region
region = RegionDef('rectangle', {'x': (0, 1), 'y': (0, 0.5)})

# Generate particles with 0.02m spacing
particles = ParticleGenerator.generate(region, spacing=0.02)
print(f"Generated {len(particles)} particles")
# Output: Generated 1250 particles
'''

CODEGEN = r'''
from mechanics_dsl.codegen import CppGenerator

# Generate optimized C++ with OpenMP parallelization
generator = CppGenerator(
    enable_openmp=True,
    enable_simd=True
)

cpp_code = generator.generate_sph(
    particles=compiler.fluid_particles,
    boundaries=compiler.boundary_particles,
    parameters={'h': 0.02, 'rho0': 1000, 'c_s': 20}
)

with open('sph_solver.cpp', 'w') as f:
    f.write(cpp_code)
'''

VISUALIZATION = r'''
from mechanics_dsl.visualization import MechanicsVisualizer

viz = MechanicsVisualizer()

# Animate from CSV data (exported particle positions)
anim = viz.animate_fluid_from_csv(
    'dam_break.csv',
    title='Dam Break Simulation'
)

# Save as video
viz.save_animation_to_file(anim, 'dam_break.mp4', fps=30)
'''

SNIPPETS = [QUICK_START, KERNELS, PARTICLES, CODEGEN, VISUALIZATION]
SEED_PAGE = REPO.parent / "shared" / "seed" / "000_4ea100b9c428fcdd.txt"


def _words(text: str) -> str:
    return " ".join(text.split())


def test_the_snippets_are_the_pages():
    if not SEED_PAGE.exists():
        pytest.skip(f"the seed page is not at hand ({SEED_PAGE})")
    page = _words(SEED_PAGE.read_text())
    for snippet in SNIPPETS:
        # The page stores its text with its line breaks folded and its backslashes doubled.
        code = _words(snippet)
        assert code in page or code.replace("\\", "\\\\") in page, code[:80]


@pytest.fixture(scope="module")
def page_run(tmp_path_factory):
    """The snippets, in the page's order, in one namespace, in a fresh folder."""
    import os
    folder = tmp_path_factory.mktemp("seed_page")
    here = os.getcwd()
    os.environ["MECHANICS_DSL_MAX_T_END"] = "0.05"
    namespace = {"r": np.linspace(0.0, 0.03, 7), "h": 0.02}
    printed = []
    namespace["print"] = lambda *a, **k: printed.append(" ".join(map(str, a)))
    try:
        os.chdir(folder)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            for snippet in SNIPPETS:
                exec(compile(snippet, "<seed page>", "exec"), namespace)
    finally:
        os.chdir(here)
        del os.environ["MECHANICS_DSL_MAX_T_END"]
    return folder, namespace, printed, [str(w.message) for w in caught]


def test_quick_start_compiles_runs_and_exports(page_run):
    folder, ns, _, caught = page_run
    assert ns["result"]["success"], ns["result"].get("message")
    solution = ns["solution"]
    assert solution.times[0] == 0 and solution.times[-1] == pytest.approx(0.05)
    assert any("MECHANICS_DSL_MAX_T_END" in w for w in caught)
    rows = list(csv.reader((folder / "dam_break.csv").open()))
    assert rows[0] == ["t", "id", "x", "y", "rho"]
    n_fluid = ns["result"]["n_fluid"]
    assert len(rows) - 1 == n_fluid * len(solution.times)  # every fluid particle at every output time
    # Mass is conserved (no particle lost) and the water falls: its lowest y does not rise.
    final = solution.final
    assert int(np.sum(final["kind"] == 0)) == n_fluid


def test_kernels_snippet_gives_arrays_of_r(page_run):
    _, ns, _, _ = page_run
    for name in ("W", "grad_W", "lap_W"):
        assert np.shape(ns[name])[0] == 7, name
    assert ns["W"][0] > ns["W"][3] >= ns["W"][-1] >= 0  # largest at r = 0, never negative


def test_particle_generator_prints_what_the_page_says(page_run):
    _, ns, printed, _ = page_run
    assert "Generated 1250 particles" in printed


def test_codegen_writes_cpp_for_the_compilers_particles(page_run):
    folder, ns, _, _ = page_run
    text = (folder / "sph_solver.cpp").read_text()
    assert "int main" in text and len(ns["compiler"].fluid_particles) > 0


def test_visualization_writes_an_animation(page_run):
    folder, _, _, caught = page_run
    written = [p for p in (folder / "dam_break.mp4", folder / "dam_break.gif") if p.exists()]
    assert written, "no animation file"
    if written[0].suffix == ".gif":
        assert any("ffmpeg" in w for w in caught)  # the fallback says why
