"""The README's commands, run as a newcomer runs them: in a fresh checkout, from its top folder.

What they must do: work, write what they say they write, and leave the checkout clean (everything
they write is ignored by git), so that a newcomer never has to wonder which files are theirs.
"""
from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from conftest import REPO


def readme_block(heading: str) -> str:
    """The first ```sh block under the README section `heading`."""
    text = (REPO / "README.md").read_text()
    section = text.split(f"## {heading}\n", 1)
    assert len(section) == 2, f"README has no section '{heading}'"
    block = re.search(r"```sh\n(.*?)```", section[1], re.S)
    assert block, f"README section '{heading}' has no sh block"
    return block.group(1)


@pytest.fixture
def checkout(tmp_path: Path) -> Path:
    """A fresh git checkout of the tracked files, with this repository's .venv linked in."""
    if shutil.which("git") is None:
        pytest.skip("git is not installed")
    files = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True, text=True,
                           check=True).stdout.split("\0")
    top = tmp_path / "mdsl"
    for name in filter(None, files):
        source = REPO / name
        if source.is_file():
            (top / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, top / name)
    (top / ".venv").symlink_to(REPO / ".venv")
    git = ["git", "-c", "user.name=t", "-c", "user.email=t@example.org"]
    subprocess.run(git + ["init", "-q"], cwd=top, check=True)
    # The link stands in for the .venv folder `make` would create; `.venv/` in .gitignore matches
    # folders only, so the link is excluded here, as the real folder is by .gitignore.
    (top / ".git" / "info" / "exclude").write_text(".venv\n")
    subprocess.run(git + ["add", "-A"], cwd=top, check=True)
    subprocess.run(git + ["commit", "-q", "-m", "checkout"], cwd=top, check=True)
    return top


def test_using_the_compiler_commands_work_and_leave_the_checkout_clean(checkout: Path):
    block = readme_block("Using the compiler")
    result = subprocess.run(["bash", "-euo", "pipefail", "-c", block], cwd=checkout,
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, f"README commands failed:\n{block}\n{result.stderr[-3000:]}"
    # They did what they say: a source file, a solver, snapshots, CSV, statistics, a picture.
    stats_files = list(checkout.rglob("run1.json"))
    assert len(stats_files) == 1
    stats = json.loads(stats_files[0].read_text())
    assert stats["status"] == "ok" and stats["t_end"] == pytest.approx(0.5)
    assert list(checkout.rglob("run1.png")) and list(checkout.rglob("sph_solver.cpp"))
    status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=all"],
                            cwd=checkout, capture_output=True, text=True, check=True).stdout
    assert status == "", f"the README's commands left files git does not ignore:\n{status}"
