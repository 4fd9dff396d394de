#pragma once
// Artificial viscosity of Monaghan (1992), "Smoothed particle hydrodynamics",
// Annu. Rev. Astron. Astrophys. 30:543-574, eq. (4.1) with beta = 0:
//
//   Pi_ij = -alpha * cbar_ij * mu_ij / rhobar_ij   when v_ij . r_ij < 0 (approaching), else 0,
//
// with mu_ij = h v_ij . r_ij / (r_ij^2 + eta^2) from PairApproach_Monaghan1992.hpp (the time-step
// condition needs mu_ij for every pair too, so the solver computes it once and passes it here).
// It enters the momentum equation beside the pressure term: dv_i/dt -= sum_j m_j Pi_ij grad_i W_ij.
#include "../config.hpp"
#include "../pair.hpp"

namespace mdsl {

struct ArtificialViscosityMonaghan1992 {
    real alpha;  // dimensionless, typically 0.01-0.1

    // Pi_ij for a pair with approach rate mu_ij (PairApproachMonaghan1992::mu); zero for receding
    // pairs (mu_ij >= 0).
    template <class T>
    MDSL_INLINE T pi(const T& mu_ij, const T& c_mean, const T& rho_mean) const {
        return lanes::select(mu_ij < T(0), -lanes::lit<T>(alpha) * c_mean * mu_ij / rho_mean, T(0));
    }

    // The pair's term: dv_i/dt -= m_j Pi_ij F r_ij, with the means of the pair's sound speeds and
    // densities.
    template <int Dim, class T>
    MDSL_INLINE void pair(const Pair<Dim, T>& p, Rates<Dim, T>& out) const {
        const T half = lanes::lit<T>(0.5);
        const T scale = -p.m_j * pi(p.mu, half * (p.c_i + p.c_j), half * (p.rho_i + p.rho_j)) * p.F;
        for (int d = 0; d < Dim; ++d) out.acc[d] += scale * p.rij[d];
    }
};

}  // namespace mdsl
