#pragma once
// Density diffusion of Fourtakas, Dominguez, Vacondio & Rogers (2019), "Local uniform stencil
// (LUST) boundary condition for arbitrary 3-D boundaries in parallel smoothed particle
// hydrodynamics (SPH) models", Comput. Fluids 190:346-361 (DualSPHysics' density diffusion
// term 2): Molteni & Colagrossi's term (DensityDiffusion_Molteni2009.hpp) applied to the dynamic
// part of the density difference only,
//
//   drho_i/dt += delta h c0 sum_j psi_ij . grad_i W_ij V_j,
//   psi_ij = 2 (rho_ji^T - rho_ji^H) (r_j - r_i) / (|r_ij|^2 + eta^2),
//
// rho_ji^T = rho_j - rho_i the whole difference and rho_ji^H the hydrostatic one: the density
// the equation of state gives to the hydrostatic pressure difference between j and i, less rho0,
//
//   p_ji^H = p^H(r_j) - p^H(r_i) = rho0 g . (r_j - r_i) = -rho0 g . r_ij      (g points down)
//   rho_ji^H = rho(p_0 + p_ji^H) - rho0  (Tait: rho0 ((1 + p_ji^H / B)^(1/gamma) - 1)),
//   p_0 = p(rho0) (not 0 with a background pressure), by the EOS's density_offset series.
//
// In a column at rest rho_ji^T = rho_ji^H up to second order in p/B, so the term vanishes there,
// where Molteni & Colagrossi's drains the column near its walls and free surface (mdsl measured the
// bottom-row pressure falling to 0.92 rho0 g H in 5 s, docs/design.md). With grad_i W_ij = F r_ij
// the pair contributes 2 delta h c0 (rho_ji^T - rho_ji^H) (-F r^2 / (r^2 + eta^2)) m_j / rho_j.
// Between fluid particles only, like the Molteni-Colagrossi term (DualSPHysics' type 3 would add
// the boundary particles). Gravity is the scene's (\parameter{g}), passed in as a constant.
#include <array>

#include "../config.hpp"
#include "../pair.hpp"

namespace mdsl {

template <int Dim>
struct DensityDiffusionFourtakas2019 {
    real coeff;                     // 2 delta h c0
    real eta2;                      // softening, 0.01 h^2
    real rho0;                      // rest density
    std::array<real, Dim> gravity;  // the body acceleration (pointing down)

    // rho_ji^H: the density of the hydrostatic pressure difference p^H(r_j) - p^H(r_i).
    template <class EOS, class T>
    MDSL_INLINE T hydrostatic_difference(const std::array<T, Dim>& rij, const EOS& eos) const {
        T g_dot_r = 0;
        for (int d = 0; d < Dim; ++d) g_dot_r += lanes::lit<T>(gravity[d]) * rij[d];
        return eos.density_offset(T(lanes::lit<T>(-rho0) * g_dot_r));  // rho(p(rho0) + dp) - rho0, no pow
    }

    template <class T>
    MDSL_INLINE T rate(const T& rho_ji_dynamic, const T& volume_j, const T& F, const T& r2) const {
        return lanes::lit<T>(coeff) * rho_ji_dynamic * (-F * r2 / (r2 + lanes::lit<T>(eta2))) * volume_j;
    }

    template <int D, class T, class EOS>
    MDSL_INLINE void pair(const Pair<D, T>& p, Rates<D, T>& out, const EOS& eos) const {
        static_assert(D == Dim, "the diffusion term is declared for the scene's dimension");
        const T dynamic = p.rho_ji - hydrostatic_difference(p.rij, eos);
        out.drho += lanes::select(p.fluid_j, rate(dynamic, T(p.m_j * p.inv_rho_j), p.F, p.r2), T(0));
    }
};

}  // namespace mdsl
