"""Shared fixtures: paths, the mdslc command, and solvers built once per test session."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Optional

import pytest

REPO = Path(__file__).resolve().parents[2]
SCENES = REPO / "tests" / "scenes"
EXAMPLES = REPO / "examples"


def mdslc(*args: str, cwd: Path = REPO, check: bool = False) -> subprocess.CompletedProcess:
    """Run the compiler's command line exactly as a user would (python -m mdsl)."""
    result = subprocess.run([sys.executable, "-m", "mdsl", *map(str, args)], cwd=cwd,
                            capture_output=True, text=True)
    if check and result.returncode != 0:
        raise AssertionError(f"mdslc {' '.join(map(str, args))} failed ({result.returncode}):\n"
                             f"{result.stdout}\n{result.stderr}")
    return result


class Solver:
    """A solver executable built from a scene, and a way to run it."""

    def __init__(self, exe: Path):
        self.exe = exe

    def run(self, *args: str, cwd: Path, expect: Optional[int] = 0) -> subprocess.CompletedProcess:
        """Run the solver; `expect` is the exit status it must give (None: any)."""
        result = subprocess.run([str(self.exe), *map(str, args)], cwd=cwd, capture_output=True,
                                text=True, timeout=600)
        if expect is not None and result.returncode != expect:
            raise AssertionError(f"{self.exe.name} {' '.join(map(str, args))} exited "
                                 f"{result.returncode}, expected {expect}:\n{result.stderr[-4000:]}")
        return result

    def run_with_stats(self, tmp: Path, *args: str, expect: Optional[int] = 0):
        stats = tmp / "stats.json"
        result = self.run(*args, "--stats", stats, "--quiet", cwd=tmp, expect=expect)
        return result, json.loads(stats.read_text())


@pytest.fixture(scope="session")
def build_solver(tmp_path_factory):
    """build_solver(scene) -> Solver, compiled once per session with `mdslc --emit exe`."""
    cache = {}
    out_dir = tmp_path_factory.mktemp("solvers")

    def build(scene: Path) -> Solver:
        if scene not in cache:
            exe = out_dir / scene.stem
            mdslc(scene, "--emit", "exe", "-o", exe, check=True)
            cache[scene] = Solver(exe)
        return cache[scene]

    return build


@pytest.fixture(scope="session")
def build_scene(tmp_path_factory):
    """build_scene(text, name, *options) -> Solver: a scene given as text (a variant of a scene
    file), compiled once per session and name with mdslc's `options` (e.g. "--pairs", "scalar")."""
    cache = {}
    scenes = tmp_path_factory.mktemp("scene_variants")

    def build(text: str, name: str, *options: str) -> Solver:
        if name not in cache:
            scene = scenes / f"{name}.mdsl"
            scene.write_text(text)
            exe = scenes / name
            mdslc(scene, "--emit", "exe", *options, "-o", exe, check=True)
            cache[name] = (Solver(exe), options)
        solver, built_with = cache[name]
        assert built_with == options, f"{name} was built with {built_with}, asked again with {options}"
        return solver

    return build
