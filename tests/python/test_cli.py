"""mdslc's command line: help, version, outputs, and exit statuses (0 ok, 1 user error, 2 bug)."""
from __future__ import annotations

import json
import os
import pty
import re
import shlex
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from mdsl import cli, pipeline

from conftest import EXAMPLES, REPO, mdslc

SEED = EXAMPLES / "seed_dam_break.mdsl"


def test_version_and_help():
    version = mdslc("--version")
    assert version.returncode == 0
    assert version.stdout.strip() == f"mdslc {(REPO / 'VERSION').read_text().strip()}"
    help_text = mdslc("--help").stdout
    for word in ("--emit", "-o", "--depfile", "--print-include-dir", "exit status"):
        assert word in help_text


def test_help_says_the_limits_and_how_to_raise_them():
    from mdsl import limits
    from mdsl.frontend import source
    wide = dict(os.environ, COLUMNS="400")        # argparse would wrap --max-cells at its hyphen
    text = " ".join(subprocess.run([sys.executable, "-m", "mdsl", "--help"], env=wide,
                                   capture_output=True, text=True).stdout.split())
    assert f"(default: {limits.DEFAULT_MAX_PARTICLES}," in text
    assert f"raise it, e.g. --max-particles {10 * limits.DEFAULT_MAX_PARTICLES}" in text
    assert f"(default: {limits.DEFAULT_MAX_CELLS});" in text
    assert f"raise it, e.g. --max-cells {10 * limits.DEFAULT_MAX_CELLS}" in text
    assert f"at most {source.MAX_SCENE_BYTES} bytes (1 MiB)" in text
    assert "--max-errors N stop after N errors (default: 20; 0: no limit)" in text
    docs = " ".join((REPO / "docs" / "language.md").read_text().split())
    for number in (f"{limits.DEFAULT_MAX_PARTICLES:,}".replace(",", " "),
                   f"{limits.DEFAULT_MAX_CELLS:,}".replace(",", " "),
                   f"{limits.MAX_SNAPSHOTS:,}".replace(",", " ")):
        assert number in docs, number


def test_print_include_dir_has_the_runtime():
    result = mdslc("--print-include-dir", check=True)
    include = Path(result.stdout.strip())
    assert (include / "mdsl" / "config.hpp").is_file()
    assert (include / "mdsl" / "solver_support.hpp").is_file()


def test_emit_cpp_to_file_and_default_name(tmp_path):
    out = tmp_path / "sph_solver.cpp"
    mdslc(SEED, "-o", out, check=True)
    assert out.read_text().startswith("// ====")
    mdslc(SEED.resolve(), cwd=tmp_path, check=True)
    assert (tmp_path / "seed_dam_break.cpp").read_text() == out.read_text().replace(
        str(SEED), str(SEED.resolve()))


def test_scene_errors_exit_1_without_traceback(tmp_path):
    bad = tmp_path / "bad.mdsl"
    bad.write_text(SEED.read_text().replace("\\density{1000}", "\\densty{1000}"))
    result = mdslc(bad, "-o", tmp_path / "x.cpp")
    assert result.returncode == 1
    assert "Traceback" not in result.stderr
    assert f"{bad}:15:1: error: unknown command '\\densty'" in result.stderr
    assert "help: did you mean '\\density'?" in result.stderr
    assert not (tmp_path / "x.cpp").exists()


def test_missing_file_and_bad_option_exit_1():
    missing = mdslc("no_such_scene.mdsl")
    assert missing.returncode == 1 and "cannot read 'no_such_scene.mdsl'" in missing.stderr
    bad = mdslc(SEED, "--emit", "pdf")
    assert bad.returncode == 1 and "invalid choice" in bad.stderr
    assert "Traceback" not in missing.stderr + bad.stderr


def test_a_bug_in_mdslc_exits_2_and_says_so(monkeypatch, capsys):
    def broken(*_, **__):
        raise RuntimeError("simulated bug")
    monkeypatch.setattr(pipeline, "compile_to_cpp", broken)
    assert cli.main([str(SEED)]) == 2
    err = capsys.readouterr().err
    assert "internal compiler error" in err and "bug in mdslc" in err and "simulated bug" in err


def test_depfile_lists_scene_templates_and_headers(tmp_path):
    out, dep = tmp_path / "s.cpp", tmp_path / "s.d"
    mdslc(SEED, "-o", out, "--depfile", dep, check=True)
    text = dep.read_text()
    assert text.startswith(f"{out}: ")
    assert str(SEED) in text and "solver.cpp.j2" in text and "rates.j2" in text
    assert "particles.hpp" in text and "codegen.py" in text


def test_warnings_do_not_fail(tmp_path):
    scene = tmp_path / "w.mdsl"
    scene.write_text(SEED.read_text() + "\\region{spare}{rectangle}\n\\constraint{x}{3, 4}\n"
                     "\\constraint{y}{0, 1}\n")
    result = mdslc(scene, "--emit", "ir")
    assert result.returncode == 0
    assert "warning: region 'spare' is never used" in result.stderr
    assert json.loads(result.stdout)["name"] == "dam_break"


# --- the options as --help shows them ------------------------------------------------------------

# A stand-in for the C++ compiler: records its arguments and writes the file -o names (or, when
# FAKE_CXX_FAIL is set, half of it and fails), so --emit exe can be tested in milliseconds.
FAKE_CXX = """
import json, os, sys
args = sys.argv[1:]
with open(os.environ["FAKE_CXX_LOG"], "a") as log:
    log.write(json.dumps(args) + "\\n")
out = args[args.index("-o") + 1]
if os.environ.get("FAKE_CXX_FAIL"):          # dies half-way through writing its output
    with open(out, "w") as f:
        f.write("half an exec")
    sys.stderr.write("fake: error: it failed\\n")
    sys.exit(1)
with open(out, "w") as f:
    f.write("#!/bin/sh\\necho built\\n")
os.chmod(out, 0o755)
"""


@pytest.fixture
def fake_cxx(tmp_path, monkeypatch):
    script = tmp_path / "fake_cxx.py"
    script.write_text(FAKE_CXX)
    log = tmp_path / "cxx.log"
    monkeypatch.setenv("CXX", f"{shlex.quote(sys.executable)} {shlex.quote(str(script))}")
    monkeypatch.setenv("FAKE_CXX_LOG", str(log))
    monkeypatch.delenv("CXXFLAGS", raising=False)

    def calls():
        return [json.loads(line) for line in log.read_text().splitlines()] if log.exists() else []
    return calls


def test_cxxflags_work_exactly_as_help_shows_them(tmp_path, fake_cxx):
    wide = dict(os.environ, COLUMNS="400")        # no line breaks inside the example
    help_text = " ".join(subprocess.run([sys.executable, "-m", "mdsl", "--help"], env=wide,
                                        capture_output=True, text=True).stdout.split())
    shown = re.search(r"--cxxflags '([^']+)'", help_text)
    assert shown, "the --cxxflags help shows an example"
    example = shown.group(1)
    assert example.startswith("-march=")
    for spelling in (["--cxxflags", example], [f"--cxxflags={example}"]):
        out = tmp_path / "solver"
        result = mdslc(SEED, "--emit", "exe", "-o", out, *spelling)
        assert result.returncode == 0, result.stderr
        assert all(flag in fake_cxx()[-1] for flag in shlex.split(example))
    # Other values that start with '-' go through too, and '--' still ends the options.
    assert mdslc(SEED, "--emit", "exe", "-o", tmp_path / "s2", "--cxxflags", "-O1").returncode == 0
    assert "-O1" in fake_cxx()[-1]


def test_precision_float_builds_with_float(tmp_path, fake_cxx):
    assert mdslc(SEED, "--emit", "exe", "-o", tmp_path / "s", "--precision", "float",
                 check=True).returncode == 0
    assert "-DMDSL_REAL=float" in fake_cxx()[-1]


@pytest.mark.parametrize("variable, value", [("CXX", "g++ '-O2"), ("CXXFLAGS", "-DX='a b"),
                                             ("--cxxflags", "'-g")])
def test_quotes_that_do_not_close_are_a_message(variable, value, tmp_path, monkeypatch):
    extra = []
    if variable == "--cxxflags":
        extra = ["--cxxflags", value]
    else:
        monkeypatch.setenv(variable, value)
    result = mdslc(SEED, "--emit", "exe", "-o", tmp_path / "s", *extra)
    assert result.returncode == 1 and "Traceback" not in result.stderr
    assert f"cannot split {variable} into words: No closing quotation" in result.stderr


def _run_on_a_terminal(args, env):
    """Run mdslc with its standard error on a pseudo-terminal; returns (exit, what it printed)."""
    main, sub = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-m", "mdsl", *map(str, args)], stderr=sub,
                            stdout=subprocess.DEVNULL, env=env, cwd=REPO)
    os.close(sub)
    chunks = []
    while True:
        try:
            chunk = os.read(main, 4096)
        except OSError:
            break
        if not chunk:
            break
        chunks.append(chunk)
    os.close(main)
    return proc.wait(timeout=120), b"".join(chunks).decode()


def test_emit_exe_says_what_it_builds_on_a_terminal_only(tmp_path, fake_cxx):
    env = dict(os.environ)
    code, said = _run_on_a_terminal([SEED, "--emit", "exe", "-o", tmp_path / "s"], env)
    assert code == 0
    assert "mdslc: building solver 'dam_break' with " in said
    assert "(this takes a few seconds)" in said
    quiet = mdslc(SEED, "--emit", "exe", "-o", tmp_path / "s")      # stderr is a pipe
    assert quiet.returncode == 0 and quiet.stderr == ""
    verbose = mdslc(SEED, "--emit", "exe", "-o", tmp_path / "s", "-v")
    assert "mdslc: building solver 'dam_break'" in verbose.stderr
    assert "mdslc: particles: 2 145 fluid + 402 wall" in verbose.stderr
    assert re.search(r"mdslc: wrote .*/s in [0-9.]+ s", verbose.stderr)


# --- standard output and build environment -------------------------------------------------------

@pytest.mark.parametrize("redirect", [">&-", ">/dev/full"])
@pytest.mark.parametrize("emit", ["ir", "cpp"])
def test_a_closed_or_full_stdout_is_a_message(redirect, emit):
    command = (f"exec {shlex.quote(sys.executable)} -m mdsl {shlex.quote(str(SEED))} "
               f"--emit {emit} -o - {redirect}")
    result = subprocess.run(["sh", "-c", command], capture_output=True, text=True, cwd=REPO)
    assert result.returncode == 1, result.stderr
    assert result.stderr.startswith("mdslc: error: cannot write to standard output: ")
    assert "Traceback" not in result.stderr and "Exception ignored" not in result.stderr


# --- outputs ---------------------------------------------------------------------------------------

def _spellings(path: Path, cwd: Path):
    """Ways to name one existing file: as given, with ./, absolute, a symlink, a hard link."""
    link, hard = cwd / f"link_{path.name}", cwd / f"hard_{path.name}"
    if not link.exists():
        link.symlink_to(path)
    if not hard.exists():
        os.link(path, hard)
    return {"same": path.name, "dot": f"./{path.name}", "absolute": str(path.resolve()),
            "symlink": link.name, "hardlink": hard.name}


@pytest.mark.parametrize("how", ["same", "dot", "absolute", "symlink", "hardlink"])
@pytest.mark.parametrize("option", ["-o", "--depfile"])
@pytest.mark.parametrize("emit", ["cpp", "ir", "exe"])
def test_no_output_may_be_the_scene(how, option, emit, tmp_path):
    scene = tmp_path / "scene.mdsl"
    scene.write_bytes(SEED.read_bytes())
    name = _spellings(scene, tmp_path)[how]
    args = ["scene.mdsl", "--emit", emit, option, name]
    if option == "--depfile":
        args += ["-o", "out"]
    result = mdslc(*args, cwd=tmp_path)
    assert result.returncode == 1
    assert "is the scene file itself; writing it would overwrite the scene" in result.stderr
    assert scene.read_bytes() == SEED.read_bytes()


@pytest.mark.parametrize("how", ["same", "dot", "absolute", "symlink", "hardlink"])
def test_two_outputs_may_not_be_one_file(how, tmp_path):
    target = tmp_path / "out.cpp"
    target.write_text("keep me")
    name = _spellings(target, tmp_path)[how]
    result = mdslc(SEED.resolve(), "-o", "out.cpp", "--depfile", name, cwd=tmp_path)
    assert result.returncode == 1 and "are the same file" in result.stderr
    assert target.read_text() == "keep me"


@pytest.mark.parametrize("scene_name, emit", [("x.cpp", "cpp"), ("solver", "exe")])
def test_the_default_output_may_not_be_the_scene(scene_name, emit, tmp_path):
    scene = tmp_path / scene_name
    scene.write_bytes(SEED.read_bytes())
    result = mdslc(scene_name, "--emit", emit, cwd=tmp_path)
    assert result.returncode == 1 and "is the scene file itself" in result.stderr
    assert scene.read_bytes() == SEED.read_bytes()


def test_a_write_that_fails_leaves_the_old_file_whole(tmp_path):
    """A file-size limit makes the write fail after its first kilobyte (as a full disk does):
    the earlier output must survive whole, and no temporary file may be left behind."""
    out = tmp_path / "solver.cpp"
    out.write_text("the previous solver\n")
    command = (f"trap '' XFSZ; ulimit -f 8; exec {shlex.quote(sys.executable)} -m mdsl "
               f"{shlex.quote(str(SEED))} -o {shlex.quote(str(out))}")
    result = subprocess.run(["sh", "-c", command], capture_output=True, text=True, cwd=REPO)
    assert result.returncode == 1 and "Traceback" not in result.stderr
    assert result.stderr.startswith(f"mdslc: error: cannot write '{out}': File too large")
    assert out.read_text() == "the previous solver\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["solver.cpp"]


def test_a_failed_build_keeps_the_old_executable(tmp_path, fake_cxx, monkeypatch):
    exe = tmp_path / "solver"
    exe.write_text("#!/bin/sh\necho old\n")
    monkeypatch.setenv("FAKE_CXX_FAIL", "1")
    result = mdslc(SEED, "--emit", "exe", "-o", exe)
    assert result.returncode == 1 and "building the solver failed" in result.stderr
    assert exe.read_text() == "#!/bin/sh\necho old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cxx.log", "fake_cxx.py", "solver"]
    monkeypatch.delenv("FAKE_CXX_FAIL")
    assert mdslc(SEED, "--emit", "exe", "-o", exe).returncode == 0
    assert exe.read_text() == "#!/bin/sh\necho built\n" and os.access(exe, os.X_OK)


def test_written_files_get_the_usual_permissions(tmp_path):
    out = tmp_path / "s.cpp"
    mdslc(SEED, "-o", out, "--depfile", tmp_path / "s.d", check=True)
    mask = os.umask(0)
    os.umask(mask)
    for path in (out, tmp_path / "s.d"):
        assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~mask


@pytest.mark.parametrize("emit", ["cpp", "ir", "exe"])
def test_an_output_that_is_a_link_or_a_device_stays_one(emit, tmp_path, fake_cxx):
    """Atomic writes rename a temporary file onto the output. Onto a symlink that would replace
    the link with a file, and onto a device (`-o /dev/null`) a regular file would take the device's
    place (as root, /dev/null itself). So a link is followed and a device is written into; the
    device here is reached through a link, so that a regression replaces the link, not /dev/null."""
    real = tmp_path / "real_output"
    real.write_text("old\n")
    link = tmp_path / "link_to_file"
    link.symlink_to(real)
    device = tmp_path / "link_to_null"
    device.symlink_to(os.devnull)
    for out in (link, device):
        result = mdslc(SEED, "--emit", emit, "-o", out)
        assert result.returncode == 0, result.stderr
        assert out.is_symlink(), f"-o {out.name}: the link was replaced by a file"
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode)
    assert real.read_text() != "old\n"  # the link's target got the output
    # No temporary file left behind, and nothing else written (cxx.log: the stand-in compiler's).
    expected = {"real_output", "link_to_file", "link_to_null", "fake_cxx.py"}
    assert {p.name for p in tmp_path.iterdir()} == expected | ({"cxx.log"} if emit == "exe" else set())
