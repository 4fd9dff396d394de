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

    real rate(real rho_i, real rho_j, real volume_j, real F, real r2) const {
        return coeff * (rho_j - rho_i) * (-F * r2 / (r2 + eta2)) * volume_j;
    }

    // Between fluid particles only: a wall particle's density is the wall model's business.
    template <int Dim>
    void pair(const Pair<Dim>& p, Rates<Dim>& out) const {
        if (p.fluid_j) out.drho += rate(p.rho_i, p.rho_j, p.m_j * p.inv_rho_j, p.F, p.r2);
    }
};

}  // namespace mdsl
