"""Where the Jinja templates and the C++ runtime headers are.

An installed package carries them inside itself (`mdsl/templates`, `mdsl/include`, see
pyproject.toml); a source checkout (or an editable install) has them at the top of the tree.
"""
from __future__ import annotations

from pathlib import Path

_HERE = Path(__file__).resolve().parent


def _find(name: str, marker: str) -> Path:
    for base in (_HERE / name, _HERE.parent / name):
        if (base / marker).exists():
            return base
    raise FileNotFoundError(
        f"mdsl installation is incomplete: no '{name}' folder with '{marker}' next to {_HERE}")


def template_dir() -> Path:
    """Folder of the solver templates (`solver.cpp.j2` and its stages)."""
    return _find("templates", "solver.cpp.j2")


def include_dir() -> Path:
    """Folder to put on the C++ include path: it holds `mdsl/…hpp`."""
    return _find("include", "mdsl/config.hpp")
