"""Where the Jinja templates and the C++ runtime headers are.

In order: the environment variables MDSL_TEMPLATE_DIR / MDSL_INCLUDE_DIR (the `mdslc` that
`cmake --install` puts in PREFIX/bin sets them to PREFIX/share/mdsl/templates and
PREFIX/include); inside the package (`mdsl/templates`, `mdsl/include`: a wheel, see
pyproject.toml); at the top of a source checkout (or an editable install).
"""
from __future__ import annotations

import os
from pathlib import Path

_HERE = Path(__file__).resolve().parent.parent  # the package folder (mdsl/ or compiler/)


class InstallationError(Exception):
    """The templates or headers are missing: the installation is broken, not the scene."""


def _find(name: str, variable: str, marker: str) -> Path:
    explicit = os.environ.get(variable)
    candidates = [Path(explicit)] if explicit else [_HERE / name, _HERE.parent / name]
    for base in candidates:
        if (base / marker).exists():
            return base
    where = f"{variable}={explicit}" if explicit else f"next to {_HERE}"
    raise InstallationError(f"mdsl installation is incomplete: no '{marker}' in {where}")


def template_dir() -> Path:
    """Folder of the solver templates (`solver.cpp.j2` and its stages)."""
    return _find("templates", "MDSL_TEMPLATE_DIR", "solver.cpp.j2")


def include_dir() -> Path:
    """Folder to put on the C++ include path: it holds `mdsl/…hpp`."""
    return _find("include", "MDSL_INCLUDE_DIR", "mdsl/config.hpp")
