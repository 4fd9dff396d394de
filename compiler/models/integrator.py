"""Time integration schemes."""
from __future__ import annotations

from .registry import Model, Param, Piece

MODELS = (
    Model(
        family="integrator", name="position_verlet",
        lanes=True,
        title="drift-kick-drift position Verlet with the density drifted like the positions: "
              "neutral, second order, each rate once per step",
        paper="M. Tuckerman, B. J. Berne & G. J. Martyna (1992), J. Chem. Phys. 97:1990-2001",
        header="mdsl/models/Integrator_Tuckerman1992.hpp",
        neutral=True,
        pieces=(Piece("integrator", "mdsl::IntegratorPositionVerletTuckerman1992<dim, {integrate_density}>"),),
    ),
    Model(
        family="integrator", name="leapfrog", aliases=("velocity_verlet",),
        lanes=True,
        title="kick-drift-kick leapfrog (velocity Verlet) with the density drifted like the "
              "positions (its rate at both ends of the drift): neutral, second order, three sweeps "
              "over the pairs per step",
        paper="W. C. Swope, H. C. Andersen, P. H. Berens & K. R. Wilson (1982), J. Chem. Phys. 76:637-649",
        header="mdsl/models/Integrator_Swope1982.hpp",
        neutral=True,
        pieces=(Piece("integrator", "mdsl::IntegratorLeapfrogSwope1982<dim, {integrate_density}>"),),
    ),
    Model(
        family="integrator", name="symplectic",
        lanes=True,
        title="the symplectic position-Verlet scheme of DualSPHysics: half-step predictor with the "
              "rates at n, rates at n+1/2, corrector with rho^{n+1} = rho^n (2-eps)/(2+eps); "
              "second order, not neutral (undamped modes grow by about (omega dt)^4/8 per step), "
              "two evaluations of the rates per step",
        paper="B. J. Leimkuhler, S. Reich & R. D. Skeel (1996), IMA Vol. Math. Appl. 82 (as in "
              "Dominguez et al. 2022, Comp. Part. Mech. 9:867-895)",
        header="mdsl/models/Integrator_Leimkuhler1996.hpp",
        neutral=False,
        pieces=(Piece("integrator", "mdsl::IntegratorSymplecticLeimkuhler1996<dim, {integrate_density}>"),),
    ),
    Model(
        family="integrator", name="verlet",
        lanes=True,
        title="DualSPHysics' Verlet: the two-step formula v^{n+1} = v^{n-1} + 2 dt F^n (rho "
              "likewise) with an Euler step every verlet_every steps: second order (first with "
              "verlet_every = 1, Euler's method), not neutral, one evaluation of the rates per step",
        paper="L. Verlet (1967), Phys. Rev. 159:98-103 (as in Dominguez et al. 2022, "
              "Comp. Part. Mech. 9:867-895)",
        header="mdsl/models/Integrator_Verlet1967.hpp",
        neutral=False,
        pieces=(Piece("integrator", "mdsl::IntegratorVerlet1967<dim, {integrate_density}>",
                      ("verlet_every",)),),
        params=(Param("verlet_every", "", 40, "count",
                      "an Euler step at the first step and every verlet_every-th after it"),),
    ),
    Model(
        family="integrator", name="predictor_corrector",
        lanes=True,
        title="Monaghan's predictor-corrector: predict the half step with the rates at n, correct it "
              "with the rates there, extrapolate to n+1 (the explicit midpoint rule): second order, "
              "not neutral (as symplectic), two evaluations of the rates per step",
        paper="J. J. Monaghan (1989), J. Comput. Phys. 82:1-15",
        header="mdsl/models/Integrator_Monaghan1989.hpp",
        neutral=False,
        pieces=(Piece("integrator", "mdsl::IntegratorPredictorCorrectorMonaghan1989<dim, {integrate_density}>"),),
    ),
)
