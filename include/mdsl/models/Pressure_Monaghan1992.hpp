#pragma once
// The symmetric pressure gradient of Monaghan (1992), "Smoothed particle hydrodynamics",
// Annu. Rev. Astron. Astrophys. 30:543-574, eq. (3.3):
//
//   d v_i / dt = - sum_j m_j (p_i / rho_i^2 + p_j / rho_j^2) grad_i W_ij.
//
// Symmetric in i and j, so the pair forces are equal and opposite and momentum is conserved.
#include "../config.hpp"
#include "../pair.hpp"

namespace mdsl {

struct PressureGradientMonaghan1992 {
    template <int Dim, class T>
    MDSL_INLINE void pair(const Pair<Dim, T>& p, Rates<Dim, T>& out) const {
        const T scale = -p.m_j * (p.p_rho2_i + p.p_rho2_j) * p.F;
        for (int d = 0; d < Dim; ++d) out.acc[d] += scale * p.rij[d];
    }
};

}  // namespace mdsl
