"""The version, read from the VERSION file that the CMake package reads too."""
from importlib import metadata as _metadata
from pathlib import Path as _Path


def _read() -> str:
    here = _Path(__file__).resolve().parent
    for candidate in (here / "VERSION", here.parent / "VERSION"):
        if candidate.is_file():
            return candidate.read_text().strip()
    try:
        return _metadata.version("mdsl")
    except _metadata.PackageNotFoundError:  # pragma: no cover - a broken install
        return "0+unknown"


__version__ = _read()
