"""How the time step is chosen."""
from __future__ import annotations

from .registry import Model, Param, Piece

MODELS = (
    Model(
        family="timestep", name="cfl",
        lanes=True,
        title="variable step: CFL times the force and acoustic limits, and the viscous limit",
        paper="J. J. Monaghan & A. Kos (1999), J. Waterway, Port, Coastal, Ocean Eng. 125:145-154",
        header="mdsl/models/TimeStep_MonaghanKos1999.hpp",
        pieces=(Piece("time_step", "mdsl::TimeStepMonaghanKos1999", ("cfl", "h", "c0", "dt_viscous?")),),
        params=(Param("cfl", "", 0.2, "courant", "Courant number of the time-step condition"),),
    ),
    Model(
        family="timestep", name="fixed",
        lanes=True,
        title="fixed step dt; the CFL limits are still measured, a step past them is counted and "
              "reported (summary, --stats), and mdslc warns when dt exceeds the scene's estimate",
        paper="R. Courant, K. Friedrichs & H. Lewy (1928), Math. Ann. 100:32-74",
        header="mdsl/models/TimeStep_Courant1928.hpp",
        extra_headers=("mdsl/models/TimeStep_MonaghanKos1999.hpp",),
        pieces=(Piece("time_step", "mdsl::TimeStepFixedCourant1928",
                      ("dt", "cfl", "h", "c0", "dt_viscous?")),),
        params=(Param("dt", "s", None, "positive", "the time step of every step"),
                Param("cfl", "", 0.2, "courant",
                      "Courant number of the CFL limit the step is compared with")),
        fixed_step=True,
    ),
)
