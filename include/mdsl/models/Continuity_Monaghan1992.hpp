#pragma once
// The continuity equation in the SPH form of Monaghan (1992), "Smoothed particle hydrodynamics",
// Annu. Rev. Astron. Astrophys. 30:543-574, eq. (2.8):
//
//   d rho_i / dt = sum_j m_j v_ij . grad_i W_ij = sum_j m_j F v_ij . r_ij.
//
// It evolves the density of every particle; the density models with diffusion add their term to
// it, and the dynamic boundary condition applies it to the wall particles too.
#include "../config.hpp"
#include "../pair.hpp"

namespace mdsl {

struct ContinuityMonaghan1992 {
    template <int Dim, class T>
    MDSL_INLINE void pair(const Pair<Dim, T>& p, Rates<Dim, T>& out) const {
        out.drho += p.m_j * p.F * p.vdotr;
    }
};

}  // namespace mdsl
