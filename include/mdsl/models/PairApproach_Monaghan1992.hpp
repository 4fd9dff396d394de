#pragma once
// The pair approach rate of Monaghan (1992), "Smoothed particle hydrodynamics",
// Annu. Rev. Astron. Astrophys. 30:543-574, defined with its artificial viscosity, eq. (4.1):
//
//   mu_ij = h v_ij . r_ij / (r_ij^2 + eta^2),
//
// a speed: the relative velocity along the line of centres, scaled by h/r and softened by eta^2 so
// that it stays finite for close pairs. It is negative for approaching pairs. Two things use it:
// the artificial viscosity Pi_ij of the same paper (ArtificialViscosity_Monaghan1992.hpp) and the
// time-step condition of Monaghan & Kos (1999), h / (c + max_j |mu_ij|), which every scene needs,
// with or without artificial viscosity. The generated code calls mu() once per pair, into the
// pair context (Pair::mu) that both read, so the function tested in tests/cpp/test_models.cpp is
// the one that runs.
//
// Bound: r / (r^2 + eta^2) is largest at r = eta, so |mu_ij| <= h |v_ij| / (2 eta); with the
// solver's eta^2 = 0.01 h^2 that is 5 |v_ij|.
#include "../config.hpp"
#include "../lane_math.hpp"

namespace mdsl {

struct PairApproachMonaghan1992 {
    real h;     // smoothing length
    real eta2;  // softening, 0.01 h^2

    // mu_ij for a pair with v_ij . r_ij = vdotr and |r_ij|^2 = r2.
    template <class T>
    MDSL_INLINE T mu(const T& vdotr, const T& r2) const {
        return lanes::lit<T>(h) * vdotr / (r2 + lanes::lit<T>(eta2));
    }
};

}  // namespace mdsl
