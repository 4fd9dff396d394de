"""mechanics_dsl.PhysicsCompiler without a run: compile_dsl's answers for good and bad scenes (the
diagnostics as data and as the text mdslc prints), and the errors of calls out of order or with a
bad t_span. The runs themselves: test_inprocess.py and test_seed_api.py."""
from __future__ import annotations

import pytest

from conftest import EXAMPLES, mdslc
from mechanics_dsl import MechanicsDSLError, PhysicsCompiler

BROKEN = "\\system{x}\n\\region{a}{rectangl}\n"


def test_a_good_scene_compiles_with_its_counts():
    result = PhysicsCompiler().compile_dsl((EXAMPLES / "seed_dam_break.mdsl").read_text())
    assert result["success"] and result["system"] == "dam_break" and result["dim"] == 2
    # The counts mdslc reports in the generated header (passes.count_particles).
    assert "particles: 2 145 fluid" in result["cpp"] and result["n_fluid"] == 2145
    assert result["n_boundary"] > 0 and "int main" in result["cpp"]


def test_a_broken_scene_answers_with_the_diagnostics_mdslc_prints(tmp_path):
    (tmp_path / "broken.mdsl").write_text(BROKEN)
    printed = mdslc("broken.mdsl", "-o", "x.cpp", cwd=tmp_path)
    assert printed.returncode == 1
    result = PhysicsCompiler().compile_dsl(BROKEN, name="broken.mdsl")
    assert result["success"] is False
    assert result["message"].strip() == printed.stderr.strip()
    first = result["diagnostics"][0]
    assert (first["severity"], first["line"], first["col"], first["end_col"]) == ("error", 2, 12, 20)
    assert first["message"] == "unknown shape 'rectangl'" and first["helps"] == ["did you mean 'rectangle'?"]
    assert [d["message"] for d in result["diagnostics"][1:]] == [
        "missing '\\fluid'", "missing '\\density'", "missing '\\smoothing'"]
    assert all(d["line"] is None for d in result["diagnostics"][1:])  # about the file as a whole


def test_what_needs_a_good_scene_raises_with_the_diagnostics():
    compiler = PhysicsCompiler()
    with pytest.raises(MechanicsDSLError, match="call compile_dsl"):
        compiler.simulate_sph(t_span=(0, 0.1))
    compiler.compile_dsl(BROKEN)
    with pytest.raises(MechanicsDSLError, match="did not compile") as e:
        compiler.simulate_sph(t_span=(0, 0.1))
    assert e.value.diagnostics[0]["message"] == "unknown shape 'rectangl'"
    with pytest.raises(MechanicsDSLError, match="no run yet"):
        compiler.export_particles("x.csv")
    with pytest.raises(TypeError, match="as a str"):
        compiler.compile_dsl(b"\\system{x}")


@pytest.mark.parametrize("t_span, why", [
    ((0,), "a pair"), ("ab", "a pair"), ((0, float("nan")), "finite"), ((0.5, 1.0), "start at t0 = 0"),
    ((0, 0), "after its start"), ((0, -1), "after its start"),
])
def test_a_bad_t_span_is_a_value_error_before_anything_is_built(t_span, why):
    compiler = PhysicsCompiler()
    compiler.compile_dsl((EXAMPLES / "seed_dam_break.mdsl").read_text())
    with pytest.raises(ValueError, match=why):
        compiler.simulate_sph(t_span=t_span)


def test_export_particles_writes_what_the_standalone_solvers_csv_holds(build_solver, tmp_path):
    """The in-process run and the page's CSV against the standalone solver of the same scene:
    the same text, byte for byte (the same run, and the same number formats)."""
    scene = EXAMPLES / "seed_dam_break.mdsl"
    compiler = PhysicsCompiler(threads=1)
    assert compiler.compile_dsl(scene.read_text(), name=str(scene))["success"]
    compiler.simulate_sph(t_span=(0, 0.01), every=0.0025, progress=False)
    exported = compiler.export_particles(str(tmp_path / "api.csv"), fields=("vx", "vy", "p", "speed", "kind"))
    build_solver(scene).run("--t-end", "0.01", "--every", "0.0025", "--threads", "1", "--out", "", "--quiet",
                            "--csv", "solver.csv", "--csv-fields", "vx,vy,p,speed,kind", cwd=tmp_path)
    ours, theirs = (tmp_path / "api.csv").read_text(), (tmp_path / "solver.csv").read_text()
    assert exported == str(tmp_path / "api.csv")
    assert ours.count("\n") == theirs.count("\n") > 2145 * 4
    assert ours == theirs
