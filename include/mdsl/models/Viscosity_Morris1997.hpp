#pragma once
// Laminar viscosity of Morris, Fox & Zhu (1997), "Modeling low Reynolds number incompressible
// flows using SPH", J. Comput. Phys. 136:214-226, eq. (8) with a constant dynamic viscosity mu:
//
//   dv_i/dt += sum_j m_j (mu_i + mu_j) r_ij . grad_i W_ij / (rho_i rho_j (r_ij^2 + eta^2)) v_ij.
//
// With grad_i W_ij = F(r) r_ij the dot product is F r^2, so the pair adds s * v_ij with
// s = 2 mu m_j F r^2 / (rho_i rho_j (r^2 + eta^2)); F < 0 makes it damp relative motion.
// The solver passes 1/rho, computed once per particle per step.
#include "../config.hpp"
#include "../pair.hpp"

namespace mdsl {

struct LaminarViscosityMorris1997 {
    real mu;    // dynamic viscosity [Pa s]
    real eta2;  // softening, 0.01 h^2

    // Factor s of v_ij for one pair (mass m_j, kernel factor F, distance^2 r2).
    template <class T>
    MDSL_INLINE T factor(const T& mass_j, const T& F, const T& r2, const T& inv_rho_i, const T& inv_rho_j) const {
        return lanes::lit<T>(2 * mu) * mass_j * F * r2 * inv_rho_i * inv_rho_j / (r2 + lanes::lit<T>(eta2));
    }

    template <int Dim, class T>
    MDSL_INLINE void pair(const Pair<Dim, T>& p, Rates<Dim, T>& out) const {
        const T s = factor(p.m_j, p.F, p.r2, p.inv_rho_i, p.inv_rho_j);
        for (int d = 0; d < Dim; ++d) out.acc[d] += s * p.vij[d];
    }
};

}  // namespace mdsl
