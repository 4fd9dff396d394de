"""The pressure term of the momentum equation."""
from __future__ import annotations

from .registry import Model, Piece

MODELS = (
    Model(
        family="momentum", name="symmetric",
        lanes=True,
        title="the symmetric pressure gradient, p_i/rho_i^2 + p_j/rho_j^2 (conserves momentum)",
        paper="J. J. Monaghan (1992), Annu. Rev. Astron. Astrophys. 30:543-574, eq. (3.3)",
        header="mdsl/models/Pressure_Monaghan1992.hpp",
        pieces=(Piece("pressure_gradient", "mdsl::PressureGradientMonaghan1992", (), "fluid_force"),),
    ),
)
