"""How the density evolves: the continuity equation, with or without a diffusion term."""
from __future__ import annotations

from .registry import Derived, Model, Param, Piece

CONTINUITY = Piece("continuity", "mdsl::ContinuityMonaghan1992", (), "fluid_density")

_DELTA = Param("delta", "", 0.1, "nonnegative",
               "density diffusion coefficient: the term is delta h c0 times a Laplacian of rho")

MODELS = (
    Model(
        family="density", name="continuity",
        title="the continuity equation, no diffusion",
        paper="J. J. Monaghan (1992), Annu. Rev. Astron. Astrophys. 30:543-574, eq. (2.8)",
        header="mdsl/models/Continuity_Monaghan1992.hpp",
        pieces=(CONTINUITY,),
    ),
    Model(
        family="density", name="molteni2009", aliases=("molteni",),
        title="continuity with the density diffusion of Molteni & Colagrossi, between fluid particles",
        paper="D. Molteni & A. Colagrossi (2009), Comput. Phys. Commun. 180:861-872, eq. (7)",
        header="mdsl/models/DensityDiffusion_Molteni2009.hpp",
        extra_headers=("mdsl/models/Continuity_Monaghan1992.hpp",),
        pieces=(CONTINUITY,
                Piece("density_diffusion", "mdsl::DensityDiffusionMolteni2009",
                      ("diffusion_coeff", "eta2"), "fluid_density")),
        params=(_DELTA,),
        derives=(Derived("diffusion_coeff", "real", "2*delta*h*c0", ("delta", "smoothing_length", "sound_speed"),
                         lambda e: 2.0 * e["delta"] * e["h"] * e["c0"]),),
        coefficient="delta", off="continuity",
    ),
)
