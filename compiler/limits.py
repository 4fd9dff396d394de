"""Resource limits of a compilation: what mdslc refuses to generate unless told otherwise.

The derived quantities of a scene are checked against these (and against the range of the
solver's floating-point type) in `quantities.check`.
"""
from __future__ import annotations

from dataclasses import dataclass

#: Defaults of the limits `mdslc --max-particles` and `--max-cells` raise. A particle costs about
#: 190 bytes in 3D (20 arrays of `real` and the sort keys), so 20 million are about 4 GB; a cell
#: costs 4-8 bytes and a few nanoseconds every step even when empty.
DEFAULT_MAX_PARTICLES = 20_000_000
DEFAULT_MAX_CELLS = 100_000_000
#: What the solver cannot do at all: it indexes particles with 32-bit unsigned integers and its
#: cell grid with 31-bit ones (include/mdsl/neighbour_grid.hpp).
HARD_MAX_PARTICLES = 2 ** 32 - 1
HARD_MAX_CELLS = 2 ** 31 - 1
#: Snapshots one run may write (end time / output interval + 1); not an option: a run writing
#: more is a typo in \output, not a plan.
MAX_SNAPSHOTS = 100_000
#: A run needing more time steps than this does not end in any time a user waits for.
MAX_STEPS = 10 ** 12

PRECISIONS = ("double", "float")


@dataclass(frozen=True)
class Limits:
    max_particles: int = DEFAULT_MAX_PARTICLES
    max_cells: int = DEFAULT_MAX_CELLS
    precision: str = "double"      # the solver's `real`: "double" or "float" (-DMDSL_REAL=float)

    def __post_init__(self) -> None:
        if self.precision not in PRECISIONS:
            raise ValueError(f"precision must be one of {PRECISIONS}, not {self.precision!r}")
