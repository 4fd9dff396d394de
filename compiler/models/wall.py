"""How walls act on the fluid."""
from __future__ import annotations

from .registry import Model, Piece

MODELS = (
    Model(
        family="wall", name="dbc",
        title="dynamic boundary particles: continuity and the equation of state, fixed in place, "
              "density kept at or above rho0",
        paper="A. J. C. Crespo, M. Gomez-Gesteira & R. A. Dalrymple (2007), CMC 5:173-184; start "
              "balanced as Adami, Hu & Adams (2012), J. Comput. Phys. 231:7057, eq. (27)",
        header="mdsl/models/Boundary_Crespo2007.hpp",
        pieces=(Piece("walls", "mdsl::BoundaryDynamicCrespo2007", ("rho0",)),),
        extra_headers=("mdsl/models/Continuity_Monaghan1992.hpp",),
        wall_terms=("continuity",),
    ),
)
