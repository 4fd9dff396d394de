"""Run-time parameters: `\\runtime{name}` in a scene, `--set name=VALUE` on the solver.

A solver built with a parameter at run time and given a value with --set must compute what the
solver built with that value compiled in computes. It does, bit for bit (double precision): the
run-time value is the same double (strtod of the text, the compiler's float() of it), and every
constant derived from it is computed in the generated code in the order the compiler folds it
(models/registry.py, Derived.cpp), with operations IEEE 754 rounds exactly once each. The
comparison below is therefore exact (np.array_equal), not to a tolerance.
"""
from __future__ import annotations

import json
import re

import h5py
import numpy as np
import pytest

from mdsl import pipeline
from mdsl.diagnostics import UserError
from mdsl.frontend import check
from mdsl.models import REGISTRY

from conftest import REPO

# A small dam break: 15 x 15 fluid particles in a closed tank; 0.06 s of it is ~40 steps, and
# enough motion that the artificial viscosity, the density diffusion, gravity and the time step
# each change the state.
SCENE = r"""
\system{NAME}

\region{column}{rectangle}
\constraint{x}{0, 0.3}
\constraint{y}{0, 0.3}

\region{floor}{line}
\constraint{x}{0, 0.8}
\constraint{y}{0, 0}

\region{left}{line}
\constraint{x}{0, 0}
\constraint{y}{0, 0.6}

\region{right}{line}
\constraint{x}{0.8, 0.8}
\constraint{y}{0, 0.6}

\fluid{water}{column}
\density{1000}
\smoothing{0.026}
\spacing{0.02}
\soundspeed{25}
\boundary{floor}
\boundary{left}
\boundary{right}
\endtime{0.06}
\output{0.03}
"""

#: The values the scenes compile in (as \parameter) and the run-time solver gets with --set.
VALUES = {"alpha": "0.08", "delta": "0.05", "g": "7.5", "cfl": "0.15"}
DEFAULTS = {"alpha": 0.02, "delta": 0.1, "g": 9.81, "cfl": 0.2}


def scene(name: str, params: dict, runtime=()) -> str:
    text = SCENE.replace("NAME", name)
    text += "".join(f"\\parameter{{{k}}}{{{v}}}\n" for k, v in params.items())
    text += "".join(f"\\runtime{{{k}}}\n" for k in runtime)
    return text


def snapshots(out):
    """Every array of every snapshot, by snapshot number and dataset, and the root attributes."""
    data = {}
    for path in sorted(out.glob("*.h5")):
        with h5py.File(path, "r") as f:
            data[path.stem.rsplit("_", 1)[1]] = {"attrs": dict(f.attrs),
                               **{f"{g}/{k}": np.array(f[g][k]) for g in ("fluid", "walls") for k in f[g]}}
    return data


def run(solver, tmp_path, name, *args, expect=0):
    out = tmp_path / name
    result, stats = solver.run_with_stats(tmp_path, "--out", out, *args, expect=expect)
    return snapshots(out), stats


def assert_same_state(a, b):
    assert a.keys() == b.keys() and len(a) == 3
    for snap in a:
        for key in a[snap]:
            if key == "attrs":
                continue
            assert np.array_equal(a[snap][key], b[snap][key]), f"{snap} {key} differs"


#: The compiled-in builds these tests compare with bit for bit: the scalar pair loop, as a scene
#: with \runtime parameters gets (codegen.pair_loop; tests/python/test_pair_loops.py compares the
#: loops).
SCALAR = ("--pairs", "scalar")


@pytest.fixture(scope="module")
def runtime_solver(build_scene):
    return build_scene(scene("rt_all", {"alpha": "0.02", "g": "9.81"}, VALUES), "rt_all")


def test_set_equals_compiled_in(runtime_solver, build_scene, tmp_path):
    """--set alpha, delta (diffusion_coeff = 2 delta h c0), g (the gravity vector, the
    hydrostatic start, the diffusion's hydrostatic part) and cfl (the time step): the same
    snapshots, bit for bit, as the scene with those values compiled in (with the scalar pair
    loop: a scene with \\runtime parameters has no SIMD lanes, codegen.pair_loop)."""
    compiled = build_scene(scene("rt_compiled", VALUES), "rt_compiled", *SCALAR)
    want, stats_c = run(compiled, tmp_path, "compiled")
    sets = [a for k, v in VALUES.items() for a in ("--set", f"{k}={v}")]
    got, stats_r = run(runtime_solver, tmp_path, "runtime", *sets)
    assert_same_state(want, got)
    assert stats_r["steps"] == stats_c["steps"]
    # The run-time values are recorded: stats JSON and every snapshot's attributes.
    assert stats_r["parameters"] == {k: float(v) for k, v in VALUES.items()}
    assert "parameters" not in stats_c
    for snap in got.values():
        assert {k: snap["attrs"][k] for k in VALUES} == {k: float(v) for k, v in VALUES.items()}
    # And the state differs from the defaults' (each value matters: a test that could not fail
    # would pass with --set ignored).
    default, _ = run(runtime_solver, tmp_path, "default")
    last = sorted(got)[-1]
    assert not np.array_equal(default[last]["fluid/position"], got[last]["fluid/position"])


@pytest.mark.parametrize("name", ["alpha", "delta"])
def test_each_parameter_alone_matters_and_matches(runtime_solver, build_scene, tmp_path, name):
    """One parameter at a time (the others at their defaults): equal to the scene compiled with
    it, different from the default run."""
    compiled = build_scene(scene(f"rt_only_{name}", {"alpha": "0.02", "g": "9.81", name: VALUES[name]}),
                           f"rt_only_{name}", *SCALAR)
    want, _ = run(compiled, tmp_path, "compiled")
    got, _ = run(runtime_solver, tmp_path, "runtime", "--set", f"{name}={VALUES[name]}")
    assert_same_state(want, got)
    default, _ = run(runtime_solver, tmp_path, "default")
    last = sorted(got)[-1]
    assert not np.array_equal(default[last]["fluid/density"], got[last]["fluid/density"])


def test_defaults_equal_the_scene_without_runtime(runtime_solver, build_scene, tmp_path):
    """Without --set, the run-time solver is the scene's solver (its scalar pair loop): the same
    bits."""
    plain = build_scene(scene("rt_plain", {"alpha": "0.02", "g": "9.81"}), "rt_plain", *SCALAR)
    want, _ = run(plain, tmp_path, "plain")
    got, stats = run(runtime_solver, tmp_path, "runtime")
    assert_same_state(want, got)
    assert stats["parameters"] == DEFAULTS


def test_last_set_wins_and_banner_shows_values(runtime_solver, tmp_path):
    r = runtime_solver.run("--set", "alpha=0.5", "--set=alpha=0.03", "--out", "", "--max-steps", "1",
                           cwd=tmp_path)
    assert "run-time parameters (--set): alpha = 0.03, delta = 0.1, g = 9.81, cfl = 0.2" in r.stderr


def test_help_lists_the_runtime_parameters(runtime_solver, tmp_path):
    text = runtime_solver.run("--help", cwd=tmp_path).stdout
    assert "--set cfl=X        greater than 0 and at most 1 (default 0.2 (no \\parameter{cfl}))" in text
    assert "--set alpha=X      0 or more (default 0.02: \\parameter{alpha}{0.02}" in text


@pytest.mark.parametrize("args, message", [
    (["--set", "alhpa=0.1"], "--set: 'alhpa' is not a run-time parameter of this solver; did you mean "
                             "'alpha'? (run-time parameters: alpha, delta, g, cfl;"),
    (["--set", "gamma=7"], "'gamma' is not a run-time parameter of this solver"),
    (["--set", "alpha"], "--set expects NAME=VALUE, got 'alpha' (run-time parameters: alpha, delta, g, cfl)"),
    (["--set", "alpha=abc"], "--set alpha expects a finite number, got 'abc'"),
    (["--set", "alpha=1e999"], "--set alpha expects a finite number, got '1e999'"),
    (["--set", "alpha=-0.1"], "--set alpha must be 0 or more, got -0.1"),
    (["--set", "cfl=1.5"], "--set cfl must be greater than 0 and at most 1, got 1.5"),
    (["--set", "cfl=0"], "--set cfl must be greater than 0 and at most 1, got 0"),
    (["--set"], "--set needs a value: --set NAME=VALUE"),
])
def test_bad_set_is_a_usage_error(runtime_solver, tmp_path, args, message):
    r = runtime_solver.run(*args, "--out", "", cwd=tmp_path, expect=1)
    assert message in r.stderr, r.stderr


def test_solver_without_runtime_parameters_refuses_set(build_scene, tmp_path):
    plain = build_scene(scene("rt_plain", {"alpha": "0.02", "g": "9.81"}), "rt_plain", *SCALAR)
    r = plain.run("--set", "alpha=0.1", cwd=tmp_path, expect=1)
    assert "--set: this solver has no run-time parameters" in r.stderr
    assert "Run-time parameters" not in plain.run("--help", cwd=tmp_path).stdout


# --- every parameter that may be run-time, in solvers that run -----------------------------------

WIDE = [
    # antuono2010's delta, the SPS constants, Verlet's interval, the fixed step and its cfl,
    # Sun's shifting, g (with the dummy wall model's wall_acceleration)
    ("rt_wide_a", "\\model{density}{antuono2010}\n\\model{viscosity}{artificial+laminar_sps}\n"
                  "\\viscosity{0.001}\n\\model{integrator}{verlet}\n\\model{timestep}{fixed}\n"
                  "\\parameter{dt}{0.0002}\n\\model{shifting}{sun2017}\n\\model{wall}{dummy}\n",
     ["delta", "alpha", "sps_smagorinsky", "sps_blending", "verlet_every", "dt", "cfl", "shift_r",
      "shift_n", "lambda_surface", "shift_max", "g"],
     ["delta=0.2", "sps_smagorinsky=0.1", "verlet_every=20", "dt=0.0001", "shift_n=3"]),
    # Shepard's interval, Lind's shifting
    ("rt_wide_b", "\\model{density}{shepard}\n\\model{shifting}{lind2012}\n",
     ["shepard_every", "shift_a", "shift_max", "alpha"],
     ["shepard_every=10", "shift_a=3", "alpha=0.05"]),
]


@pytest.mark.parametrize("name, models, names, sets", WIDE, ids=[w[0] for w in WIDE])
def test_every_runtime_parameter_builds_and_runs(build_scene, tmp_path, name, models, names, sets):
    text = scene(name, {"alpha": "0.02", "g": "9.81"}, names) + models
    solver = build_scene(text, name)
    args = [a for s in sets for a in ("--set", s)]
    _, stats = solver.run_with_stats(tmp_path, "--out", "", "--max-steps", "20", *args)
    assert set(stats["parameters"]) == set(names)
    for s in sets:
        key, value = s.split("=")
        assert stats["parameters"][key] == float(value)
    # A count must be a whole number.
    count = next((n for n in names if n.endswith("_every")), None)
    r = solver.run("--set", f"{count}=2.5", "--out", "", cwd=tmp_path, expect=1)
    assert f"--set {count} must be a whole number, 1 or more, got 2.5" in r.stderr


def test_pipeline_lists_runtime_parameters(tmp_path):
    path = tmp_path / "s.mdsl"
    path.write_text(scene("s", {"alpha": "0.03", "g": "9.81"}, ["cfl", "alpha"]))
    assert pipeline.runtime_parameters(path) == {"cfl": 0.2, "alpha": 0.03}
    path.write_text(scene("s", {"g": "9.81"}))
    assert pipeline.runtime_parameters(path) == {}


def test_codegen_keeps_everything_else_constexpr():
    cpp, _ = pipeline.compile_to_cpp(scene("s", {"alpha": "0.03", "g": "9.81"}, ["alpha"]), "s.mdsl")
    assert "constexpr real alpha" not in cpp
    assert "real alpha = 0.03;  // \\parameter{alpha}{0.03} (line " in cpp
    assert "mdsl::ArtificialViscosityMonaghan1992 artificial_viscosity{alpha};" in cpp
    assert "constexpr mdsl::ArtificialViscosityMonaghan1992" not in cpp
    assert "source.run.artificial_viscosity.pair(p, s);" in cpp
    # delta is not run-time: its diffusion model stays a constexpr, folded.
    assert re.search(r"constexpr real diffusion_coeff = [0-9.e-]+;", cpp)
    assert "constexpr mdsl::DensityDiffusionFourtakas2019<dim> density_diffusion" in cpp


# --- the diagnostics of \runtime ------------------------------------------------------------------

@pytest.mark.parametrize("extra, message", [
    ("\\runtime{spacing}", "the particle spacing (\\spacing) cannot be a run-time parameter: it changes "
                           "the geometry"),
    ("\\runtime{layers}", "the number of wall layers (\\parameter{layers}) cannot be a run-time parameter"),
    ("\\runtime{column}", "region 'column' cannot be a run-time parameter: it changes the geometry"),
    ("\\runtime{gamma}", "parameter 'gamma' cannot be a run-time parameter: it chooses the equation of "
                         "state's power code"),
    ("\\runtime{alhpa}", "unknown parameter 'alhpa' in '\\runtime'"),
    ("\\runtime{alpha}\n\\runtime{alpha}", "'\\runtime{alpha}' is given more than once"),
    ("\\runtime{verlet_every}", "parameter 'verlet_every' is not used by this scene's models"),
    ("\\runtime{endtime}", "the end time is a solver option already: --t-end T"),
])
def test_runtime_diagnostics(extra, message):
    text = scene("s", {"g": "9.81"}) + extra + "\n"
    with pytest.raises(UserError) as e:
        pipeline.compile_program(text, "s.mdsl")
    messages = [d.message for d in e.value.diagnostics]
    assert any(message in m for m in messages), messages
    # Each points at the name inside \runtime{...}, on its line.
    d = next(d for d in e.value.diagnostics if message in d.message)
    line = text.splitlines()[d.span.line - 1]
    assert line.startswith("\\runtime{") and d.span.col == len("\\runtime{") + 1


def test_runtime_g_needs_gravity_and_a_written_sound_speed():
    with pytest.raises(UserError) as e:
        pipeline.compile_program(scene("s", {}, ["g"]), "s.mdsl")
    assert e.value.diagnostics[0].message == "'\\runtime{g}' in a scene without gravity"
    text = scene("s", {"g": "9.81"}, ["g"]).replace("\\soundspeed{25}\n", "")
    with pytest.raises(UserError) as e:
        pipeline.compile_program(text, "s.mdsl")
    assert "'\\runtime{g}' needs the scene's speed of sound written" in e.value.diagnostics[0].message


def test_runtime_coefficient_zero_keeps_its_model():
    """alpha = 0 would drop the artificial viscosity (prune_unused_models); at run time the
    solver keeps it, so that --set alpha=0.05 has a term to act on."""
    cpp, _ = pipeline.compile_to_cpp(scene("s", {"alpha": "0", "g": "9.81"}, ["alpha"]), "s.mdsl")
    assert "artificial_viscosity{alpha};" in cpp
    cpp, _ = pipeline.compile_to_cpp(scene("s", {"alpha": "0", "g": "9.81"}), "s.mdsl")
    assert "artificial_viscosity" not in cpp


# --- 3D ------------------------------------------------------------------------------------------

SCENE_3D = (REPO / "tests" / "scenes" / "column_3d.mdsl").read_text() \
    .replace("\\system{column_3d}", "\\system{NAME}") \
    .replace("\\endtime{0.1}\n\\output{0.05}", "\\endtime{0.02}\n\\output{0.01}\n\\soundspeed{20}")


def test_set_equals_compiled_in_3d(build_scene, tmp_path):
    """3D (gravity along -z, the laminar viscosity's time-step limit beside cfl): g and cfl
    through --set give the bits of the scene with them compiled in."""
    values = {"g": "6", "cfl": "0.1"}
    compiled = build_scene(SCENE_3D.replace("NAME", "rt3_compiled").replace("\\parameter{g}{9.81}", "")
                           + "".join(f"\\parameter{{{k}}}{{{v}}}\n" for k, v in values.items()),
                           "rt3_compiled", *SCALAR)
    runtime = build_scene(SCENE_3D.replace("NAME", "rt3_runtime") + "\\runtime{g}\n\\runtime{cfl}\n",
                          "rt3_runtime")
    want, _ = run(compiled, tmp_path, "compiled")
    got, stats = run(runtime, tmp_path, "runtime", "--set", "g=6", "--set", "cfl=0.1")
    assert_same_state(want, got)
    assert stats["parameters"] == {"g": 6.0, "cfl": 0.1}
    default, _ = run(runtime, tmp_path, "default")
    assert not np.array_equal(default["00002"]["fluid/position"], got["00002"]["fluid/position"])


# --- the registry's C++ forms --------------------------------------------------------------------

def test_every_runtime_parameter_is_covered_above():
    covered = {n for _, _, names, _ in WIDE for n in names}
    assert covered == set(check.runtime_names())


def test_derived_cpp_forms_compute_what_the_compiler_folds():
    """Each Derived.cpp, read as Python (real(x) = float(x): a double build), gives the same bits
    as the Derived.compute the compiler folds with, for every model; and every parameter that may
    be run-time has a C++ form for each constant derived from it."""
    runtime = set(check.runtime_names())
    env = {"h": 0.026, "dx": 0.02, "rho0": 1000.0, "c0": 23.7, "dim": 2, "mu": 0.001, "g": 9.81}
    for m in REGISTRY.models:
        for p in m.params:
            env.setdefault(p.name, p.default if p.default is not None else 1e-4)
    env.update(delta=0.137, sps_smagorinsky=0.113, sps_blending=0.0071, shift_a=2.3, shift_max=0.17)
    for m in REGISTRY.models:
        for dc in m.derives:
            if any(i in runtime for i in dc.inputs):
                assert dc.cpp, f"{m.name}: {dc.name} comes from a run-time parameter but has no Derived.cpp"
            if dc.cpp:
                got = eval(dc.cpp, {"real": float}, dict(env))
                assert got == dc.compute(env), (m.name, dc.name, got, dc.compute(env))
