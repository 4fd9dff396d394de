"""`mdslc sweep` (issue 11, part 4): a parameter study built once per compile-time combination,
run here end to end, its Slurm job-array script run with stubbed Slurm commands, and the
diagnostics of bad sweep files."""
from __future__ import annotations

import csv
import json
import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import REPO, SCENES, mdslc

SCENE = SCENES / "sweep_dam.mdsl"

from mdsl import sweep


def _compiler_knows_runtime() -> bool:
    """Whether this compiler accepts `\\runtime{name}` (issue 11, part 3)."""
    from mdsl import pipeline
    from mdsl.diagnostics import DiagnosticSink, UserError
    text = SCENE.read_text() + "\\runtime{alpha}\n"
    try:
        pipeline.front_end(text, "probe.mdsl", DiagnosticSink())
    except UserError:
        return False
    return True


def _write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def _study(tmp: Path, extra: str = "", scene: Path = SCENE, parameters: str = None) -> Path:
    parameters = parameters or "g = [9.81, 4.905]\nalpha = {start = 0.01, stop = 0.1, count = 2, spacing = \"log\"}\n"
    return _write(tmp / "study.toml", f"""\
scene = "{os.path.relpath(scene, tmp)}"
output = "out"
threads = 1

[parameters]
{parameters}
[run]
t_end = 0.05
snapshots = false
{extra}""")


# --- variant scenes -------------------------------------------------------------------------------

def test_variant_replaces_only_the_value_and_keeps_every_line():
    text = "\\system{s}\r\n\\parameter{g}{ 9.81 }   % gravity\r\n\\parameter{alpha}{0.01}\r\n"
    out = sweep.variant_text(text, "s.mdsl", {"g": 4.905, "layers": 3})
    lines = out.split("\r\n")
    assert lines[0] == "\\system{s}"
    assert lines[1] == "\\parameter{g}{ 4.905 }   % gravity"      # spaces and comment kept
    assert lines[2] == "\\parameter{alpha}{0.01}"                    # not in values: untouched
    assert out.startswith(text.replace("9.81", "4.905"))             # the first lines unchanged
    assert out.endswith("\\parameter{layers}{3}   % added by mdslc sweep\n")


def test_log_and_linear_ranges():
    loc = sweep._Locator("s.toml", "")
    vals, log = sweep._values("alpha", {"start": 0.01, "stop": 1.0, "count": 3, "spacing": "log"}, loc)
    assert log and vals == (0.01, 0.1, 1.0)
    vals, log = sweep._values("g", {"start": 1, "stop": 2, "count": 5}, loc)
    assert not log and vals == (1.0, 1.25, 1.5, 1.75, 2.0)


# --- end to end, here ----------------------------------------------------------------------------

def test_local_sweep_end_to_end(tmp_path):
    """2 parameters x 2 values. g is compile-time: its 2 values are 2 solvers, each built once
    and reused by a second `mdslc sweep`. alpha is run-time where the compiler knows \\runtime
    (2 solvers in all), else compile-time too (4 solvers)."""
    runtime = _compiler_knows_runtime()
    scene = SCENE
    if runtime:
        scene = _write(tmp_path / "scene" / "sweep_dam.mdsl", SCENE.read_text() + "\\runtime{alpha}\n")
    study = _study(tmp_path, scene=scene)
    result = mdslc("sweep", study, "--run-local", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
    out = tmp_path / "out"

    n_variants = 2 if runtime else 4
    builds = (out / "bin" / "builds.log").read_text().splitlines()
    assert sorted(line.split("\t")[1] for line in builds) == [f"v{i}" for i in range(n_variants)]
    assert f"{n_variants} built, 0 reused" in result.stderr

    rows = list(csv.DictReader((out / "results.csv").open()))
    assert [(float(r["g"]), float(r["alpha"])) for r in rows] == \
        [(9.81, 0.01), (9.81, 0.1), (4.905, 0.01), (4.905, 0.1)]
    assert [int(r["index"]) for r in rows] == [0, 1, 2, 3]
    assert all(r["status"] == "ok" and r["exit_status"] == "0" for r in rows), rows
    assert all(float(r["t_end"]) == pytest.approx(0.05) for r in rows)
    assert all(int(r["steps"]) > 0 and float(r["wall_s"]) > 0 for r in rows)
    assert all(float(r["mass_final"]) == float(r["mass_initial"]) for r in rows)
    speed = {(float(r["g"]), float(r["alpha"])): float(r["max_speed"]) for r in rows}
    for alpha in (0.01, 0.1):
        # The column falls freely at first: the front's speed grows as g t, so halving g
        # halves the largest speed at t = 0.05 s (measured: 1.998 and 2.018).
        assert 1.8 < speed[(9.81, alpha)] / speed[(4.905, alpha)] < 2.2
    for g in (9.81, 4.905):
        assert speed[(g, 0.1)] < speed[(g, 0.01)]        # more artificial viscosity, slower
    assert (out / "results.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    plan = json.loads((out / "sweep.json").read_text())
    commands = [r["command"] for r in plan["runs"]]
    if runtime:
        assert [c[0] for c in commands] == ["bin/v0", "bin/v0", "bin/v1", "bin/v1"]
        assert ["--set", "alpha=0.1"] == commands[1][commands[1].index("--set"):][:2]
    else:
        assert [c[0] for c in commands] == ["bin/v0", "bin/v1", "bin/v2", "bin/v3"]
        assert "\\parameter{alpha}{0.1}" in (out / "scenes" / "v1.mdsl").read_text()
    assert "\\parameter{g}{4.905}" in (out / "scenes" / f"v{n_variants - 1}.mdsl").read_text()

    # Again: nothing is built, and the runs that ended ok with the same command are not rerun.
    again = mdslc("sweep", study, "--run-local", cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert f"0 built, {n_variants} reused" in again.stderr
    assert "4 run(s) already done" in again.stderr
    assert (out / "bin" / "builds.log").read_text().splitlines() == builds
    assert list(csv.DictReader((out / "results.csv").open())) == rows


# --- the Slurm script, with stubbed Slurm commands -----------------------------------------------

def _executable(path: Path, text: str) -> Path:
    _write(path, text)
    path.chmod(path.stat().st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)
    return path


STUB_SOLVER = """#!/bin/bash
# Records its argv (one word a line) in $STUB_LOG/argv.$SLURM_ARRAY_TASK_ID. In STUB_MODE=wait it
# waits to be sent SIGTERM and then exits 5, as the solver does after writing its checkpoint.
log="$STUB_LOG/argv.$SLURM_ARRAY_TASK_ID"
printf '%s\\n' "$(basename "$0")" "$@" > "$log"
if [ "${STUB_MODE:-}" = wait ]; then
    trap 'echo TERM >> "$log"; exit 5' TERM
    touch "$STUB_LOG/ready.$SLURM_ARRAY_TASK_ID"
    for i in $(seq 300); do sleep 0.1; done
    exit 9
fi
exit 0
"""

STUB_SRUN = """#!/bin/bash
printf '%s\\n' "$*" >> "$STUB_LOG/srun"
while [ "$#" -gt 0 ] && [ "${1#-}" != "$1" ]; do shift; done
exec "$@"
"""

STUB_SCONTROL = """#!/bin/bash
printf '%s\\n' "$*" >> "$STUB_LOG/scontrol"
"""

# Runs every task of the array in turn, as Slurm would run them on nodes.
STUB_SBATCH = """#!/bin/bash
script=$1
range=$(sed -n 's/^#SBATCH --array=\\([0-9]*-[0-9]*\\).*/\\1/p' "$script")
cpus=$(sed -n 's/^#SBATCH --cpus-per-task=//p' "$script")
for i in $(seq "${range%-*}" "${range#*-}"); do
    SLURM_ARRAY_TASK_ID=$i SLURM_JOB_ID=$((1000 + i)) SLURM_CPUS_PER_TASK=$cpus bash "$script"
done
echo "Submitted batch job 1000"
"""


@pytest.fixture
def slurm_sweep(tmp_path, monkeypatch):
    """A sweep folder written without building (stub solvers in bin/), alpha made run-time
    through `runtime_names`, and stub sbatch/srun/scontrol first on PATH."""
    study = _study(tmp_path, extra="[checkpoint]\nevery = 0.01\n\n[slurm]\ntime = \"00:10:00\"\n"
                                    "signal_s = 60\nsetup = [\"export STUB_SETUP=1\"]\n",
                   parameters="g = [9.81, 4.905]\nalpha = [0.01, 0.03]\n")
    monkeypatch.setattr(sweep, "runtime_names", lambda text, file: ("alpha",))
    plan = sweep.read_plan(study)
    variants, runs = sweep.expand(plan)
    sweep.write_folder(plan, variants, runs)
    out = plan.folder
    for v in variants:
        _executable(out / "bin" / v.name, STUB_SOLVER)
    stubs, log = tmp_path / "stubs", tmp_path / "log"
    log.mkdir()
    for name, text in (("srun", STUB_SRUN), ("scontrol", STUB_SCONTROL), ("sbatch", STUB_SBATCH)):
        _executable(stubs / name, text)
    env = dict(os.environ, PATH=f"{stubs}:{os.environ['PATH']}", STUB_LOG=str(log))
    for k in list(env):
        if k.startswith("SLURM_"):
            del env[k]
    return out, runs, log, env


def _table(out: Path):
    lines = (out / "runs.tsv").read_text().splitlines()
    assert lines[0] == "index\trun\tcheckpoint\tcommand"
    return [line.split("\t") for line in lines[1:]]


def test_slurm_script_passes_bash_n_and_asks_for_what_it_needs(slurm_sweep):
    out, runs, _, _ = slurm_sweep
    script = out / "sweep.sbatch"
    subprocess.run(["bash", "-n", str(script)], check=True)
    text = script.read_text()
    assert "#SBATCH --array=0-3\n" in text
    assert "#SBATCH --cpus-per-task=1\n" in text
    assert "#SBATCH --time=00:10:00\n" in text
    assert "#SBATCH --signal=B:TERM@60\n" in text
    assert "#SBATCH --requeue\n" in text and "#SBATCH --open-mode=append\n" in text
    assert f"#SBATCH --chdir={out}\n" in text


def test_slurm_tasks_run_their_own_command_lines(slurm_sweep):
    out, runs, log, env = slurm_sweep
    result = subprocess.run(["sbatch", str(out / "sweep.sbatch")], env=env, capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    table = _table(out)
    for run in runs:
        argv = (log / f"argv.{run.index}").read_text().splitlines()
        assert argv == [f"v{run.variant}"] + run.command[1:]
        assert table[run.index][3].split()[0] == f"bin/v{run.variant}"
        assert (out / run.folder / "exit_status").read_text() == "0\n"
    # g is compile-time (2 solvers), alpha run-time (--set), checkpoints wired in by name.
    assert [r.command[0] for r in runs] == ["bin/v0", "bin/v0", "bin/v1", "bin/v1"]
    argv1 = (log / "argv.1").read_text().splitlines()
    assert argv1[argv1.index("--set") + 1] == "alpha=0.03"
    assert argv1[argv1.index("--checkpoint") + 1] == "runs/0001/checkpoint.h5"
    assert argv1[argv1.index("--checkpoint-every") + 1] == "0.01"
    assert argv1[argv1.index("--threads") + 1] == "1"
    assert "--restart" not in argv1
    assert (log / "srun").read_text().splitlines()[0].startswith("--ntasks=1 --cpus-per-task=1 ")
    assert not (log / "scontrol").exists()


def _task(out: Path, env: dict, task: int, **extra) -> subprocess.Popen:
    env = dict(env, SLURM_ARRAY_TASK_ID=str(task), SLURM_JOB_ID=str(1000 + task),
               SLURM_CPUS_PER_TASK="1", **extra)
    return subprocess.Popen(["bash", str(out / "sweep.sbatch")], env=env, cwd="/",
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_slurm_task_restarts_from_its_checkpoint(slurm_sweep):
    out, runs, log, env = slurm_sweep
    (out / "runs" / "0002" / "checkpoint.h5").write_bytes(b"stub")
    for task in (2, 3):
        proc = _task(out, env, task)
        assert proc.wait(timeout=30) == 0, proc.stderr.read()
    argv2 = (log / "argv.2").read_text().splitlines()
    assert argv2[-2:] == ["--restart", "runs/0002/checkpoint.h5"]
    assert argv2[:-2] == ["v1"] + runs[2].command[1:]
    assert "--restart" not in (log / "argv.3").read_text().splitlines()


@pytest.mark.parametrize("restarts, requeued", [("0", True), ("20", False)])
def test_slurm_sigterm_reaches_the_solver_and_requeues(slurm_sweep, restarts, requeued):
    """Slurm's --signal=B:TERM goes to the batch shell: it passes it on; the solver's exit 5
    (checkpoint written) requeues the task, unless it was requeued max_requeues times."""
    out, runs, log, env = slurm_sweep
    proc = _task(out, dict(env, STUB_MODE="wait"), 1, SLURM_RESTART_COUNT=restarts)
    deadline = time.monotonic() + 20
    while not (log / "ready.1").exists():
        assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    status = proc.wait(timeout=20)
    stdout, stderr = proc.communicate()
    assert (log / "argv.1").read_text().splitlines()[-1] == "TERM"
    assert (out / "runs" / "0001" / "exit_status").read_text() == "5\n"
    if requeued:
        assert status == 0, stderr
        assert (log / "scontrol").read_text() == "requeue 1001\n"
    else:
        assert status == 5
        assert not (log / "scontrol").exists()
        assert "requeued 20 times already" in stderr


def test_slurm_script_outside_slurm_says_so(slurm_sweep):
    out, _, _, env = slurm_sweep
    result = subprocess.run(["bash", str(out / "sweep.sbatch")], env=env, capture_output=True,
                            text=True, timeout=30)
    assert result.returncode != 0 and "submit it with sbatch" in result.stderr


# --- bad sweep files -----------------------------------------------------------------------------

def _fails(tmp_path: Path, study: Path, *args: str) -> str:
    result = mdslc("sweep", study, *args, cwd=tmp_path)
    assert result.returncode == 1, result.stderr
    assert "Traceback" not in result.stderr and "internal compiler error" not in result.stderr
    assert not (tmp_path / "out" / "bin").exists()       # refused before any build
    return result.stderr


def test_unknown_parameter_names_the_line_and_the_known_names(tmp_path):
    study = _study(tmp_path, parameters="g = [9.81, 4.905]\ngravity = [1, 2]\n")
    err = _fails(tmp_path, study)
    assert f"{study}:7:1: error: scene 'sweep_dam.mdsl' has no parameter 'gravity'" in err
    assert "its parameters are: g, layers" in err and "alpha" in err


def test_toml_syntax_error_has_line_and_column(tmp_path):
    study = _study(tmp_path, parameters="g = [9.81, 4.905\n")
    err = _fails(tmp_path, study)
    assert f"{study}:" in err and "not valid TOML" in err
    line = int(err.split(f"{study}:")[1].split(":")[0])
    assert line in (6, 7, 8)


@pytest.mark.parametrize("parameters, message, line", [
    ("g = {start = 0, stop = 1, count = 3, spacing = \"log\"}\n", "above 0", 6),
    ("g = {start = 1, stop = 2}\n", "the range has no 'count'", 6),
    ("g = [9.81, \"x\"]\n", "'x' is not a number", 6),
    ("g = []\n", "empty list", 6),
    ("g = [1.0, 1.0]\n", "lists a value twice", 6),
])
def test_bad_values(tmp_path, parameters, message, line):
    study = _study(tmp_path, parameters=parameters)
    err = _fails(tmp_path, study)
    assert f"{study}:{line}:1: error:" in err and message in err


def test_unknown_key_and_missing_scene(tmp_path):
    err = _fails(tmp_path, _study(tmp_path, extra="tend = 1\n"))
    assert "unknown key 'tend' in [run]" in err and ":12:1:" in err and "t_end" in err
    err = _fails(tmp_path, _study(tmp_path, scene=tmp_path / "nope.mdsl"))
    assert "nope.mdsl" in err and ":1:1:" in err


def test_value_outside_the_rule_is_refused_before_any_build(tmp_path):
    study = _study(tmp_path, parameters="alpha = [0.01, 0.1]\ng = [9.81, -1]\n")
    err = _fails(tmp_path, study)
    assert err.startswith(f"{study}:7:1: error: the scene with alpha = 0.01, g = -1 has errors")
    assert "v1.mdsl:" in err and "must be 0 or more, found -1" in err


def test_a_command_is_not_a_parameter(tmp_path):
    err = _fails(tmp_path, _study(tmp_path, parameters="spacing = [0.02, 0.01]\n"))
    assert "has no parameter 'spacing'" in err and "a command of its own (\\spacing)" in err


def test_too_many_jobs_and_collect_without_a_sweep(tmp_path):
    err = _fails(tmp_path, _study(tmp_path), "--run-local", "-j", "1000")
    assert "-j 1000" in err and "cores" in err
    err = _fails(tmp_path, _study(tmp_path), "--collect")
    assert "run 'mdslc sweep FILE' first" in err


# --- the local runner, with a stub solver ----------------------------------------------------------

LOCAL_STUB = """#!/bin/bash
# Writes its argv to RUN/argv and a --stats file whose max_speed is 10 x the --set alpha value.
# In STUB_MODE=wait it waits for SIGTERM, then exits 5 as the solver does after a checkpoint.
while [ "$#" -gt 0 ]; do
    all+=("$1")
    case "$1" in
        --stats) stats=$2 ;;
        --set) alpha=${2#alpha=} ;;
    esac
    shift
done
run=$(dirname "$stats")
printf '%s\\n' "${all[@]}" > "$run/argv"
if [ "${STUB_MODE:-}" = wait ]; then
    trap 'echo TERM >> "$run/argv"; exit 5' TERM
    touch "$run/ready"
    for i in $(seq 300); do sleep 0.1; done
    exit 9
fi
speed=$(awk -v a="$alpha" 'BEGIN { print 10 * a }')
printf '{"status": "ok", "exit_status": 0, "steps": 7, "max_speed": %s}\\n' "$speed" > "$stats"
"""


@pytest.fixture
def local_sweep(tmp_path, monkeypatch):
    study = _study(tmp_path, extra="[checkpoint]\nwall = 600\n",
                   parameters="g = [9.81, 4.905]\nalpha = [0.01, 0.03]\n")
    monkeypatch.setattr(sweep, "runtime_names", lambda text, file: ("alpha",))
    plan = sweep.read_plan(study)
    variants, runs = sweep.expand(plan)
    sweep.write_folder(plan, variants, runs)
    for v in variants:
        _executable(plan.folder / "bin" / v.name, LOCAL_STUB)
    return plan, runs


def test_local_runner_restarts_and_collects(local_sweep):
    plan, runs = local_sweep
    out = plan.folder
    (out / "runs" / "0003" / "checkpoint.h5").write_bytes(b"stub")
    assert sweep.run_local(plan, runs, jobs=2) == 0
    for run in runs:
        argv = (out / run.folder / "argv").read_text().splitlines()
        restart = ["--restart", run.checkpoint] if run.index == 3 else []
        assert argv == run.command[1:] + restart
        assert (out / run.folder / "exit_status").read_text() == "0\n"
    csv_path, png, n, ok = sweep.collect(out)
    rows = list(csv.DictReader(csv_path.open()))
    assert (n, ok) == (4, 4) and png is not None
    assert [(r["g"], r["alpha"], r["variant"]) for r in rows] == \
        [("9.81", "0.01", "v0"), ("9.81", "0.03", "v0"), ("4.905", "0.01", "v1"), ("4.905", "0.03", "v1")]
    assert [float(r["max_speed"]) for r in rows] == pytest.approx([0.1, 0.3, 0.1, 0.3])
    # Done runs with the same command are not run again; a changed command is.
    (out / "runs" / "0000" / "argv").unlink()
    assert sweep.run_local(plan, runs, jobs=2) == 0
    assert not (out / "runs" / "0000" / "argv").exists()
    runs[0].command.append("--max-steps=9")
    assert sweep.run_local(plan, runs, jobs=2) == 0
    assert (out / "runs" / "0000" / "argv").read_text().splitlines()[-1] == "--max-steps=9"


def test_local_runner_interrupted_sends_sigterm(local_sweep, tmp_path):
    """Ctrl-C: every running solver gets SIGTERM (it checkpoints and exits 5); the runs not yet
    started stay not run."""
    plan, runs = local_sweep
    code = (f"import sys; sys.path[:0] = {sys.path!r}\n"
            "from mdsl import sweep\n"
            "sweep.runtime_names = lambda text, file: ('alpha',)\n"
            f"plan = sweep.read_plan(__import__('pathlib').Path({str(plan.file)!r}))\n"
            "variants, runs = sweep.expand(plan)\n"
            "try:\n    sweep.run_local(plan, runs, jobs=2)\n"
            "except KeyboardInterrupt:\n    sys.exit(130)\n")
    proc = subprocess.Popen([sys.executable, "-c", code], env=dict(os.environ, STUB_MODE="wait"),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    out = plan.folder
    deadline = time.monotonic() + 30
    while not all((out / f"runs/000{i}/ready").exists() for i in (0, 1)):
        assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=30) == 130, proc.communicate()
    for i in (0, 1):
        assert (out / f"runs/000{i}/argv").read_text().splitlines()[-1] == "TERM"
        assert (out / f"runs/000{i}/exit_status").read_text() == "5\n"
    assert not (out / "runs/0002/argv").exists()
    rows = list(csv.DictReader(sweep.collect(out)[0].open()))
    assert [r["exit_status"] for r in rows] == ["5", "5", "", ""]
    assert [r["status"] for r in rows] == ["no stats", "no stats", "not run", "not run"]


def test_the_worked_example_of_docs_batch_md(tmp_path):
    """examples/dam_break_sweep.toml is a valid study: 2 x 2 values, 4 solvers, and run 1's
    command is the one docs/batch.md shows."""
    plan = sweep.read_plan(REPO / "examples" / "dam_break_sweep.toml", str(tmp_path / "study"))
    variants, runs = sweep.expand(plan)
    assert [p.name for p in plan.parameters] == ["alpha", "cfl"]
    assert [r.values for r in runs] == [{"alpha": a, "cfl": c} for a in (0.01, 0.05) for c in (0.1, 0.2)]
    assert len(variants) == 4 and plan.threads == 2
    doc = (REPO / "docs" / "batch.md").read_text()
    shown = doc.split("this is run 1 (alpha = 0.01, cfl = 0.2):\n\n```text\n")[1].split("```")[0]
    assert shown.replace("\\\n  ", "").split() == runs[1].command
    plan.folder.mkdir()
    sweep.write_folder(plan, variants, runs)
    script = (plan.folder / "sweep.sbatch").read_text()
    for line in doc.split("The script asks for the following:\n\n```text\n")[1].split("```")[0].splitlines():
        directive = line.split("#", 2)[1].strip() if line.startswith("#SBATCH") else None
        if directive and "<" not in directive:
            assert "#" + directive + "\n" in script, directive
