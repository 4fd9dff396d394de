#pragma once
// Density diffusion of Molteni & Colagrossi (2009), "A simple procedure to improve the pressure
// evaluation in hydrodynamic context using the SPH", Comput. Phys. Commun. 180:861-872, eq. (7):
//
//   drho_i/dt += delta h c0 sum_j psi_ij . grad_i W_ij V_j,
//   psi_ij = 2 (rho_j - rho_i) (r_j - r_i) / (|r_ij|^2 + eta^2).
//
// With grad_i W_ij = F(r) r_ij (F = W'/r < 0) the dot product is (r_j - r_i) . r_ij F = -r^2 F, so
// the pair contributes 2 delta h c0 (rho_j - rho_i) (-F r^2 / (r^2 + eta^2)) m_j / rho_j: it raises
// rho_i when its neighbour is denser, smoothing the spurious pressure noise of plain WCSPH.
// Applied between fluid particles only (boundary particles keep their own continuity update).
#include "../config.hpp"
#include "../pair.hpp"

namespace mdsl {

struct DensityDiffusionMolteni2009 {
    real coeff;  // 2 delta h c0
    real eta2;   // softening, 0.01 h^2

    template <class T>
    MDSL_INLINE T rate(const T& rho_ji, const T& volume_j, const T& F, const T& r2) const {
        return lanes::lit<T>(coeff) * rho_ji * (-F * r2 / (r2 + lanes::lit<T>(eta2))) * volume_j;
    }

    // Between fluid particles only: a wall particle's density is the wall model's business.
    template <int Dim, class T>
    MDSL_INLINE void pair(const Pair<Dim, T>& p, Rates<Dim, T>& out) const {
        out.drho += lanes::select(p.fluid_j, rate(p.rho_ji, T(p.m_j * p.inv_rho_j), p.F, p.r2), T(0));
    }
};

}  // namespace mdsl
