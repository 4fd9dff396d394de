"""Time integration schemes."""
from __future__ import annotations

from .registry import Model, Piece

MODELS = (
    Model(
        family="integrator", name="position_verlet",
        title="drift-kick-drift position Verlet with the density drifted like the positions: "
              "neutral, second order, each rate once per step",
        paper="M. Tuckerman, B. J. Berne & G. J. Martyna (1992), J. Chem. Phys. 97:1990-2001",
        header="mdsl/models/Integrator_Tuckerman1992.hpp",
        neutral=True,
        pieces=(Piece("integrator", "mdsl::IntegratorPositionVerletTuckerman1992<dim, {integrate_density}>"),),
    ),
    Model(
        family="integrator", name="leapfrog", aliases=("velocity_verlet",),
        title="kick-drift-kick leapfrog (velocity Verlet) with the density drifted like the "
              "positions (its rate at both ends of the drift): neutral, second order, three sweeps "
              "over the pairs per step",
        paper="W. C. Swope, H. C. Andersen, P. H. Berens & K. R. Wilson (1982), J. Chem. Phys. 76:637-649",
        header="mdsl/models/Integrator_Swope1982.hpp",
        neutral=True,
        pieces=(Piece("integrator", "mdsl::IntegratorLeapfrogSwope1982<dim, {integrate_density}>"),),
    ),
)
