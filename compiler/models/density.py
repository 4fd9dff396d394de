"""How the density evolves: the continuity equation, with or without a diffusion term, with a
periodic Shepard re-initialisation, or the density summed from the positions."""
from __future__ import annotations

from .registry import Derived, Field, Model, Param, Piece

CONTINUITY = Piece("continuity", "mdsl::ContinuityMonaghan1992", (), "fluid_density")
_CONTINUITY_HEADER = "mdsl/models/Continuity_Monaghan1992.hpp"

_DELTA = Param("delta", "", 0.1, "nonnegative",
               "density diffusion coefficient: the term is delta h c0 times a Laplacian of rho")

# Every diffusion term below is delta h c0 sum_j psi_ij . grad_i W_ij V_j with psi_ij = 2 (...)
# r_ji / (r^2 + eta^2): the factor 2 of psi is folded into the coefficient.
_DIFFUSION_COEFF = Derived("diffusion_coeff", "real", "2*delta*h*c0",
                           ("delta", "smoothing_length", "sound_speed"),
                           lambda e: 2.0 * e["delta"] * e["h"] * e["c0"],
                           cpp="real(2) * delta * h * c0")

MODELS = (
    Model(
        family="density", name="continuity",
        lanes=True,
        title="the continuity equation, no diffusion",
        paper="J. J. Monaghan (1992), Annu. Rev. Astron. Astrophys. 30:543-574, eq. (2.8)",
        header=_CONTINUITY_HEADER,
        pieces=(CONTINUITY,),
    ),
    Model(
        family="density", name="molteni2009", aliases=("molteni",),
        lanes=True,
        title="continuity with the density diffusion of Molteni & Colagrossi, between fluid particles",
        paper="D. Molteni & A. Colagrossi (2009), Comput. Phys. Commun. 180:861-872, eq. (7)",
        header="mdsl/models/DensityDiffusion_Molteni2009.hpp",
        extra_headers=(_CONTINUITY_HEADER,),
        pieces=(CONTINUITY,
                Piece("density_diffusion", "mdsl::DensityDiffusionMolteni2009",
                      ("diffusion_coeff", "eta2"), "fluid_density")),
        params=(_DELTA,),
        derives=(_DIFFUSION_COEFF,),
        coefficient="delta", off="continuity",
    ),
    Model(
        family="density", name="fourtakas2019", aliases=("fourtakas",),
        lanes=True,
        title="continuity with Molteni & Colagrossi's diffusion of the dynamic density only (the "
              "hydrostatic difference rho0 g z_ij removed through the equation of state), between "
              "fluid particles",
        paper="G. Fourtakas, J. M. Dominguez, R. Vacondio & B. D. Rogers (2019), Comput. Fluids "
              "190:346-361 (DualSPHysics' density diffusion term 2)",
        header="mdsl/models/DensityDiffusion_Fourtakas2019.hpp",
        extra_headers=(_CONTINUITY_HEADER,),
        pieces=(CONTINUITY,
                Piece("density_diffusion", "mdsl::DensityDiffusionFourtakas2019<{dim}>",
                      ("diffusion_coeff", "eta2", "rho0", "gravity"), "fluid_density",
                      call_args=("eos",))),
        params=(_DELTA,),
        derives=(_DIFFUSION_COEFF,),
        coefficient="delta", off="continuity", without_gravity="molteni2009",
    ),
    Model(
        family="density", name="antuono2010", aliases=("delta_sph",),
        title="delta-SPH: continuity with the diffusion of the density minus its first-order "
              "variation, from the renormalised density gradient (a gather sweep), between fluid "
              "particles",
        paper="M. Antuono, A. Colagrossi, S. Marrone & D. Molteni (2010), Comput. Phys. Commun. "
              "181:532-549; free-surface test after S. Marrone et al. (2010), "
              "J. Comput. Phys. 229:3652-3663",
        header="mdsl/models/DensityDiffusion_Antuono2010.hpp",
        extra_headers=(_CONTINUITY_HEADER,),
        pieces=(CONTINUITY,
                Piece("density_gradient", "mdsl::DensityDiffusionAntuono2010<{dim}>",
                      ("diffusion_coeff", "eta2", "field_density_gradient"), "gather_density"),
                Piece("density_gradient", "mdsl::DensityDiffusionAntuono2010<{dim}>",
                      ("diffusion_coeff", "eta2", "field_density_gradient"), "fluid_density",
                      call_args=("fields",))),
        fields=(Field("density_gradient", "dim"),),
        params=(_DELTA,),
        derives=(_DIFFUSION_COEFF,),
        coefficient="delta", off="continuity",
    ),
    Model(
        family="density", name="shepard",
        title="continuity, re-initialised every shepard_every steps with the Shepard-filtered "
              "summation sum_j m_j W_ij / sum_j V_j W_ij (fluid rows, over all neighbours)",
        paper="A. Colagrossi & M. Landrini (2003), J. Comput. Phys. 191:448-475",
        header="mdsl/models/Density_Colagrossi2003.hpp",
        extra_headers=(_CONTINUITY_HEADER,),
        pieces=(CONTINUITY,
                Piece("shepard", "mdsl::DensityShepardColagrossi2003",
                      ("shepard_every", "field_shepard_density"), "after_step")),
        fields=(Field("shepard_density", "1"),),
        params=(Param("shepard_every", "", 30, "count",
                      "steps between two re-initialisations (30, as SPHysics applies its Shepard filter)"),),
        pair_reads=("W",),
    ),
    Model(
        family="density", name="summation",
        lanes=True,
        lanes_float=False,
        title="the density summed from the positions, rho_i = sum_j m_j W_ij over every "
              "neighbour, own particle included (the seed's); wall particles likewise, kept at or "
              "above rho0",
        paper="J. J. Monaghan (1992), Annu. Rev. Astron. Astrophys. 30:543-574, sec. 2",
        header="mdsl/models/Density_Monaghan1992.hpp",
        pieces=(Piece("density_summation", "mdsl::DensitySummationMonaghan1992", (),
                      "fluid_density"),),
        pair_reads=("W",),
        integrates_density=False,
        wall_terms_instead=("density_summation",),
    ),
)
