"""Viscous terms of the momentum equation; a scene may combine them ('artificial+laminar')."""
from __future__ import annotations

from .registry import Derived, Model, Param, Piece, ratio

MODELS = (
    Model(
        family="viscosity", name="artificial",
        title="artificial viscosity, for approaching pairs, beta = 0",
        paper="J. J. Monaghan (1992), Annu. Rev. Astron. Astrophys. 30:543-574, eq. (4.1)",
        header="mdsl/models/ArtificialViscosity_Monaghan1992.hpp",
        pieces=(Piece("artificial_viscosity", "mdsl::ArtificialViscosityMonaghan1992", ("alpha",),
                      "fluid_force"),),
        params=(Param("alpha", "", 0.01, "nonnegative",
                      "artificial viscosity coefficient (0.01-0.1 is usual)"),),
        coefficient="alpha",
    ),
    Model(
        family="viscosity", name="laminar",
        title="laminar viscosity with the fluid's dynamic viscosity mu (\\viscosity)",
        paper="J. P. Morris, P. J. Fox & Y. Zhu (1997), J. Comput. Phys. 136:214-226, eq. (8)",
        header="mdsl/models/Viscosity_Morris1997.hpp",
        pieces=(Piece("laminar_viscosity", "mdsl::LaminarViscosityMorris1997", ("mu", "eta2"),
                      "fluid_force"),),
        derives=(
            Derived("mu", "real", "the fluid's dynamic viscosity", ("viscosity",), lambda e: e["mu"]),
            Derived("dt_viscous", "real", "viscous time-step limit 0.125 h^2/nu (Morris et al. 1997)",
                    ("smoothing_length", "rho0", "viscosity"),
                    lambda e: ratio(0.125 * e["h"] * e["h"] * e["rho0"], e["mu"])),
        ),
        requires_viscosity=True,
    ),
)
