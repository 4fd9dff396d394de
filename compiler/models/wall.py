"""How walls act on the fluid."""
from __future__ import annotations

from .registry import Derived, Field, Model, Param, Piece

# The wall model is one object the wall rows of every sweep, the start balance and the integrator
# use by name: it is built when the solver is compiled.
_WALL_FIXED = "the wall model is built into the sweeps when the solver is compiled"

MODELS = (
    Model(
        family="wall", name="dbc",
        lanes=True,
        title="dynamic boundary particles: continuity and the equation of state, fixed in place, "
              "density kept at or above rho0",
        paper="A. J. C. Crespo, M. Gomez-Gesteira & R. A. Dalrymple (2007), CMC 5:173-184; start "
              "balanced as Adami, Hu & Adams (2012), J. Comput. Phys. 231:7057, eq. (27)",
        header="mdsl/models/Boundary_Crespo2007.hpp",
        pieces=(Piece("walls", "mdsl::BoundaryDynamicCrespo2007", ("rho0",)),),
        extra_headers=("mdsl/models/Continuity_Monaghan1992.hpp",),
        wall_terms=("continuity",),
        balances=True,
    ),
    Model(
        family="wall", name="mdbc", aliases=("english2021",),
        title="modified DBC: each wall particle's density from the fluid at its mirror image through "
              "the wall surface, extrapolated back to first order (Shepard where that is singular), "
              "kept at or above rho0; no-slip through the mirrored velocity in the viscous terms",
        paper="A. English, J. M. Dominguez, R. Vacondio, A. J. C. Crespo, P. K. Stansby, S. J. Lind, "
              "L. Chiapponi & M. Gomez-Gesteira (2021), Comp. Part. Mech. 9:1-15; first-order "
              "interpolation of M. B. Liu & G. R. Liu (2006), Appl. Numer. Math. 56:19-36",
        header="mdsl/models/Boundary_English2021.hpp",
        pieces=(Piece("walls", "mdsl::BoundaryModifiedDBCEnglish2021", ("rho0", "field_dv")),),
        fields=(Field("dv", "dim"),),
        wall_update=("grid", "particles", "kernel", "mass", "support2"),
        viscous_velocity=True,
        wall_images=True,
    ),
    Model(
        family="wall", name="dummy", aliases=("adami2012",),
        title="dummy particles: each wall particle's pressure extrapolated from the fluid around it "
              "with the body force (density from the equation of state, at or above rho0); no-slip: "
              "the viscous terms see 2 v_wall minus the fluid's smoothed velocity",
        paper="S. Adami, X. Y. Hu & N. A. Adams (2012), J. Comput. Phys. 231:7057-7075, eqs. "
              "(22)-(23), (27)",
        header="mdsl/models/Boundary_Adami2012.hpp",
        pieces=(Piece("walls", "mdsl::BoundaryDummyAdami2012<true>", ("rho0", "field_dv")),),
        fields=(Field("dv", "dim"),),
        wall_update=("grid", "particles", "kernel", "eos", "wall_acceleration", "support2"),
        viscous_velocity=True,
    ),
    Model(
        family="wall", name="dummy_free_slip", aliases=("adami2012_free_slip",),
        title="dummy particles as 'dummy', free-slip: no viscous term between fluid and wall",
        paper="S. Adami, X. Y. Hu & N. A. Adams (2012), J. Comput. Phys. 231:7057-7075, eq. (27)",
        header="mdsl/models/Boundary_Adami2012.hpp",
        pieces=(Piece("walls", "mdsl::BoundaryDummyAdami2012<false>", ("rho0",)),),
        wall_update=("grid", "particles", "kernel", "eos", "wall_acceleration", "support2"),
        viscous_velocity=True,
    ),
    Model(
        family="wall", name="lennard_jones", aliases=("monaghan1994", "lj"),
        title="one row of repulsive particles with the Lennard-Jones force D((r0/r)^p1 - (r0/r)^p2) "
              "r/r^2 within r0 = dx; they take no part in the SPH sums",
        paper="J. J. Monaghan (1994), J. Comput. Phys. 110:399-406, sec. 4",
        header="mdsl/models/Boundary_Monaghan1994.hpp",
        pieces=(Piece("walls", "mdsl::BoundaryLennardJonesMonaghan1994",
                      ("rho0", "lj_D", "dx", "lj_p1", "lj_p2"), role="wall_force"),),
        params=(
            Param("lj_d", "", 0.01, "positive",
                  "strength D in units of c0^2 (0.01: the square of the fastest flow c0 is built "
                  "for, c0/10, as Monaghan takes D of the order of the largest speed squared)",
                  fixed=_WALL_FIXED),
            Param("lj_p1", "", 12.0, "count", "repulsive exponent p1 (Monaghan: 12)",
                  fixed=_WALL_FIXED),
            Param("lj_p2", "", 4.0, "count", "attractive exponent p2, below p1 (Monaghan: 4; the "
                  "seed's page writes 6)", fixed=_WALL_FIXED),
        ),
        derives=(Derived("lj_D", "real", "D = lj_d c0^2", ("sound_speed",),
                         lambda e: e["lj_d"] * e["c0"] ** 2),),
        walls_in_sums=False,
        default_layers=1,
    ),
)
