"""Viscous terms of the momentum equation; a scene may combine them ('artificial+laminar',
'artificial+laminar_sps'; laminar_sps holds the laminar term, so not both)."""
from __future__ import annotations

from .registry import Derived, Field, Model, Param, Piece, ratio

_LAMINAR = Piece("laminar_viscosity", "mdsl::LaminarViscosityMorris1997", ("mu", "eta2"), "fluid_force")
_SPS = ("mdsl::SubParticleScaleDalrympleRogers2006", ("sps_eddy", "sps_isotropic", "field_sps_stress"))

#: What a model with the fluid's viscosity derives: mu, and the viscous limit of the time step
#: 0.125 h^2/nu, which Morris et al. derived for their form. The Laplacian form with a kernel
#: whose L >= 0 (Mueller et al.'s) damps every mode at a rate of at most 2 nu sum_j V_j L_ij
#: (Gershgorin), about 2 nu int L dV = 7.5 nu/h^2 in 3D and 6.7 nu/h^2 in 2D: an explicit step
#: is stable below about 0.27 h^2/nu, so the same limit holds for it.
_VISCOUS = (
    Derived("mu", "real", "the fluid's dynamic viscosity", ("viscosity",), lambda e: e["mu"]),
    Derived("dt_viscous", "real", "viscous time-step limit 0.125 h^2/nu (Morris et al. 1997)",
            ("smoothing_length", "rho0", "viscosity"),
            lambda e: ratio(0.125 * e["h"] * e["h"] * e["rho0"], e["mu"])),
)

MODELS = (
    Model(
        family="viscosity", name="artificial",
        lanes=True,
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
        lanes=True,
        title="laminar viscosity with the fluid's dynamic viscosity mu (\\viscosity)",
        paper="J. P. Morris, P. J. Fox & Y. Zhu (1997), J. Comput. Phys. 136:214-226, eq. (8)",
        header="mdsl/models/Viscosity_Morris1997.hpp",
        pieces=(_LAMINAR,),
        derives=_VISCOUS,
        requires_viscosity=True,
    ),
    Model(
        family="viscosity", name="laplacian",
        title="viscosity through the kernel's Laplacian L, with the fluid's mu (\\viscosity); "
              "with the muller2003 kernels L is their viscosity kernel's",
        paper="M. Mueller, D. Charypar & M. Gross (2003), Proc. SCA 2003, 154-159, eq. (14)",
        header="mdsl/models/Viscosity_Muller2003.hpp",
        pieces=(Piece("laplacian_viscosity", "mdsl::LaplacianViscosityMuller2003", ("mu",),
                      "fluid_force"),),
        derives=_VISCOUS,
        requires_viscosity=True,
        pair_reads=("L",),
        conflicts=("laminar", "laminar_sps"),   # one physical viscosity per scene
    ),
    Model(
        family="viscosity", name="laminar_sps",
        title="laminar viscosity (mu, \\viscosity) with the sub-particle-scale turbulence stress: "
              "Smagorinsky eddy viscosity and isotropic SPS energy, from a strain-rate sweep",
        paper="R. A. Dalrymple & B. D. Rogers (2006), Coastal Eng. 53:141-147; laminar term: "
              "J. P. Morris, P. J. Fox & Y. Zhu (1997), J. Comput. Phys. 136:214-226, eq. (8)",
        header="mdsl/models/Viscosity_DalrympleRogers2006.hpp",
        extra_headers=("mdsl/models/Viscosity_Morris1997.hpp",),
        pieces=(_LAMINAR,
                Piece("sps_stress", *_SPS, role="gather_force"),
                Piece("sps_stress", *_SPS, role="fluid_force", call_args=("fields",))),
        params=(
            # C_s = 0 would leave the laminar term alone: that is the model laminar.
            Param("sps_smagorinsky", "", 0.12, "positive",
                  "Smagorinsky constant C_s: eddy viscosity nu_t = (C_s dx)^2 |S|"),
            Param("sps_blending", "", 0.0066, "nonnegative",
                  "C_I of the isotropic SPS stress 2/3 C_I dx^2 |S|^2"),
        ),
        derives=_VISCOUS + (
            Derived("sps_eddy", "real", "(C_s dx)^2, nu_t = sps_eddy |S|", ("sps_smagorinsky", "spacing"),
                    lambda e: (e["sps_smagorinsky"] * e["dx"]) ** 2,
                    cpp="(sps_smagorinsky * dx) * (sps_smagorinsky * dx)"),
            Derived("sps_isotropic", "real", "2/3 C_I dx^2, the isotropic SPS stress over |S|^2",
                    ("sps_blending", "spacing"),
                    lambda e: 2.0 / 3.0 * e["sps_blending"] * e["dx"] * e["dx"],
                    cpp="real(2.0 / 3.0) * sps_blending * dx * dx"),
        ),
        fields=(Field("sps_stress", "dim*dim"),),
        requires_viscosity=True,
        conflicts=("laminar",),
    ),
)
