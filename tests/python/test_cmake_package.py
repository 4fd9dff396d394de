"""The installed CMake package: `cmake --install` a prefix, then build examples/cmake-project out of
tree with nothing but `find_package(mdsl CONFIG REQUIRED)` and `mdsl_add_solver`.

Checks that a scene edit regenerates and rebuilds the solver, that a broken scene fails the build
with mdslc's own diagnostic, that bad arguments fail the configure step with a message, and that
the compiler and the package agree on one version.
"""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import REPO

EXAMPLE = REPO / "examples" / "cmake-project"
VERSION = (REPO / "VERSION").read_text().strip()


def run(*cmd, cwd=None, check=True) -> subprocess.CompletedProcess:
    result = subprocess.run([str(c) for c in cmd], cwd=cwd, capture_output=True, text=True)
    if check and result.returncode != 0:
        raise AssertionError(f"{' '.join(map(str, cmd))} failed ({result.returncode}):\n"
                             f"{result.stdout[-3000:]}\n{result.stderr[-3000:]}")
    return result


@pytest.fixture(scope="module")
def prefix(tmp_path_factory) -> Path:
    """mdsl configured, built and installed into a fresh prefix (no tests, no source tree after)."""
    build = tmp_path_factory.mktemp("mdsl-build")
    prefix = tmp_path_factory.mktemp("prefix")
    run("cmake", "-S", REPO, "-B", build, "-DMDSL_BUILD_TESTS=OFF",
        f"-DPython3_EXECUTABLE={sys.executable}")
    run("cmake", "--build", build)
    run("cmake", "--install", build, "--prefix", prefix)
    return prefix


@pytest.fixture()
def project(tmp_path) -> Path:
    """A copy of the example project, so the tests can edit its scene."""
    src = tmp_path / "project"
    shutil.copytree(EXAMPLE, src)
    return src


def configure(src: Path, build: Path, prefix: Path, check=True, *extra):
    return run("cmake", "-S", src, "-B", build, f"-DCMAKE_PREFIX_PATH={prefix}", *extra,
               check=check)


def test_install_layout_and_one_version(prefix):
    assert (prefix / "include" / "mdsl" / "config.hpp").is_file()
    assert (prefix / "share" / "mdsl" / "templates" / "solver.cpp.j2").is_file()
    assert (prefix / "lib" / "cmake" / "mdsl" / "mdslConfig.cmake").is_file()
    mdslc = prefix / "bin" / "mdslc"
    assert run(mdslc, "--version").stdout.strip() == f"mdslc {VERSION}"
    # The installed mdslc uses the installed templates and headers, not this checkout.
    assert run(mdslc, "--print-include-dir", cwd="/").stdout.strip() == str(prefix / "include")
    version_file = (prefix / "lib" / "cmake" / "mdsl" / "mdslConfigVersion.cmake").read_text()
    assert f'set(PACKAGE_VERSION "{VERSION}")' in version_file


def test_example_builds_runs_and_rebuilds_on_scene_edit(prefix, project, tmp_path):
    build = tmp_path / "build"
    configure(project, build, prefix)
    run("cmake", "--build", build)
    solver = build / "column"
    cpp = build / "mdsl" / "column" / "column.cpp"
    assert cpp.is_file() and not list(project.rglob("*.cpp")), "generated code must stay in the build tree"
    result = run(solver, "--t-end", "0.02", "--every", "0.01", "--out", "", "--quiet",
                 "--stats", tmp_path / "s.json", cwd=tmp_path)
    stats = json.loads((tmp_path / "s.json").read_text())
    assert stats["status"] == "ok" and stats["n_fluid"] == 25 * 50

    # Nothing changed: nothing is regenerated.
    assert "mdslc" not in run("cmake", "--build", build).stdout
    # Editing the scene regenerates the C++ and rebuilds the solver with the new number.
    time.sleep(1.1)  # file times of a second's resolution must see the edit
    scene = project / "column.mdsl"
    scene.write_text(scene.read_text().replace("\\density{1000}", "\\density{998}"))
    rebuilt = run("cmake", "--build", build).stdout
    assert "mdslc" in rebuilt
    assert "constexpr real rho0 = 998.0;" in cpp.read_text()
    run(solver, "--t-end", "0.01", "--out", "", "--quiet", "--stats", tmp_path / "s2.json", cwd=tmp_path)
    assert json.loads((tmp_path / "s2.json").read_text())["rho0"] == 998
    del result


def test_broken_scene_fails_the_build_with_the_diagnostic(prefix, project, tmp_path):
    scene = project / "column.mdsl"
    scene.write_text(scene.read_text().replace("\\density{1000}", "\\densty{1000}"))
    build = tmp_path / "build"
    configure(project, build, prefix)
    result = run("cmake", "--build", build, check=False)
    assert result.returncode != 0
    out = result.stdout + result.stderr
    assert "column.mdsl:21:1: error: unknown command '\\densty'" in out
    assert "help: did you mean '\\density'?" in out
    assert "CMake Error" not in out


@pytest.mark.parametrize("call, message", [
    ("mdsl_add_solver(only_a_name)", "a target name and a scene file are required"),
    ("mdsl_add_solver(s column.mdsl FLAGS -x)", "unexpected arguments 'FLAGS;-x'"),
    ("mdsl_add_solver(s missing.mdsl)", "scene file 'missing.mdsl' not found"),
    ("mdsl_add_solver(s column.mdsl OUTPUT_DIR ${CMAKE_CURRENT_SOURCE_DIR}/gen)", "is in the source tree"),
])
def test_bad_arguments_fail_configure_with_a_message(prefix, project, tmp_path, call, message):
    lists = project / "CMakeLists.txt"
    lists.write_text(lists.read_text().replace("mdsl_add_solver(column column.mdsl)", call))
    result = configure(project, tmp_path / "build", prefix, False)
    assert result.returncode != 0
    assert message in result.stderr


def test_cluster_options_reach_the_build(prefix, project, tmp_path):
    build = tmp_path / "build"
    configure(project, build, prefix, True, "-DMDSL_PRECISION=float", "-DMDSL_OPENMP=OFF",
              "-DMDSL_ARCH_FLAGS=-march=x86-64 -mtune=generic")
    verbose = run("cmake", "--build", build, "--verbose").stdout
    compile_line = next(line for line in verbose.splitlines() if "column.cpp.o -c" in line)
    assert "-DMDSL_REAL=float" in compile_line
    # mdslc checks the scene for the same type the solver is compiled with.
    assert any("--precision=float" in line for line in verbose.splitlines() if "column.mdsl" in line)
    assert "-march=x86-64" in compile_line and "-mtune=generic" in compile_line
    assert "-fopenmp" not in compile_line
    run(build / "column", "--t-end", "0.01", "--out", "", "--quiet", "--stats", tmp_path / "s.json",
        cwd=tmp_path)
    stats = json.loads((tmp_path / "s.json").read_text())
    assert stats["status"] == "ok" and stats["threads"] == 1
    bad = configure(project, tmp_path / "bad", prefix, False, "-DMDSL_PRECISION=half")
    assert bad.returncode != 0 and "MDSL_PRECISION must be double or float" in bad.stderr
