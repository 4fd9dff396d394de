"""mdslc's command line: help, version, outputs, and exit statuses (0 ok, 1 user error, 2 bug)."""
from __future__ import annotations

import json
from pathlib import Path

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
