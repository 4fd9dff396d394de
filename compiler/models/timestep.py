"""How the time step is chosen."""
from __future__ import annotations

from .registry import Model, Param, Piece

MODELS = (
    Model(
        family="timestep", name="cfl",
        title="variable step: CFL times the force and acoustic limits, and the viscous limit",
        paper="J. J. Monaghan & A. Kos (1999), J. Waterway, Port, Coastal, Ocean Eng. 125:145-154",
        header="mdsl/models/TimeStep_MonaghanKos1999.hpp",
        pieces=(Piece("time_step", "mdsl::TimeStepMonaghanKos1999", ("cfl", "h", "c0", "dt_viscous?")),),
        params=(Param("cfl", "", 0.2, "courant", "Courant number of the time-step condition"),),
    ),
)
