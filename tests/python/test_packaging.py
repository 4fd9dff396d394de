"""A plain (not editable) `pip install .` gives an mdslc that works from any folder, with the
templates and the runtime headers inside the installed package."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from conftest import EXAMPLES, REPO


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    wheels = tmp_path_factory.mktemp("wheel")
    target = tmp_path_factory.mktemp("site")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheels),
                    str(REPO)], check=True, capture_output=True)
    wheel = next(wheels.glob("mdsl-*.whl"))
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target",
                    str(target), str(wheel)], check=True, capture_output=True)
    return target


def run_installed(target, *args, cwd):
    env = dict(os.environ, PYTHONPATH=str(target))
    return subprocess.run([sys.executable, "-c", "import sys; from mdsl.cli import main; "
                           "sys.exit(main())", *map(str, args)], cwd=cwd, env=env,
                          capture_output=True, text=True)


def test_installed_package_is_self_contained(installed, tmp_path):
    result = run_installed(installed, "--print-include-dir", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    include = result.stdout.strip()
    assert include.startswith(str(installed)), "headers must come from the installed package"
    assert os.path.isfile(os.path.join(include, "mdsl", "particles.hpp"))


def test_installed_compiler_generates_the_same_code(installed, tmp_path):
    scene = tmp_path / "seed.mdsl"
    scene.write_text((EXAMPLES / "seed_dam_break.mdsl").read_text())
    result = run_installed(installed, "seed.mdsl", "-o", "out.cpp", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    from mdsl import pipeline
    expected, _ = pipeline.compile_to_cpp(scene.read_text(), "seed.mdsl")
    assert (tmp_path / "out.cpp").read_text() == expected
    assert str(REPO) not in (tmp_path / "out.cpp").read_text()


def test_installed_package_has_the_sweep_template(installed):
    """`mdslc sweep` writes its Slurm script from templates/batch/ (a subfolder of the templates)."""
    assert (installed / "mdsl" / "templates" / "batch" / "sweep.sbatch.j2").is_file()


def test_installed_package_has_the_python_api_and_its_data(installed, tmp_path):
    """`import mechanics_dsl` works from the installed wheel alone, with the Martin & Moyce table
    it overlays on the dam-break plot and the header its in-process module is built with."""
    code = ("import mechanics_dsl, mechanics_dsl.plots as p, mdsl.backend.resources as r, os; "
            "print(mechanics_dsl.__file__); print(p.find_reference()); "
            "print(os.path.isfile(os.path.join(r.include_dir(), 'mdsl', 'inprocess.hpp')))")
    env = dict(os.environ, PYTHONPATH=str(installed))
    result = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    package, table, header = result.stdout.split("\n")[:3]
    assert package.startswith(str(installed)) and table.startswith(str(installed)), result.stdout
    assert table.endswith("martin_moyce_1952_front_n2.csv") and header == "True"
