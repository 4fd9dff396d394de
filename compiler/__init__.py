"""mdsl: compiles SPH scene descriptions (`.mdsl`) to standalone C++/OpenMP solvers."""
from ._version import __version__

__all__ = ["__version__"]
