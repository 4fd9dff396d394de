// A background pressure p_b added to an equation of state: p = EOS.pressure(rho) + p_b.
//
// The pressure gradient only sees differences of p, but the symmetric SPH form
// sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) grad W also turns a uniform p_b into a repulsion between
// close particles, which keeps an internal flow's particles from clumping where its pressure
// would go negative (Morris, Fox & Zhu 1997, J. Comput. Phys. 136:214, write p = c^2 rho: the
// linear law with p_b = rho0 c0^2). The generated code wraps the scene's equation of state in it
// only when the scene gives a background pressure other than 0 (compiler/models/eos.py).
#pragma once

#include "mdsl/config.hpp"
#include "mdsl/lane_math.hpp"

namespace mdsl {

template <class EOS>
struct BackgroundPressure {
    EOS eos;
    real pb;  // background pressure [Pa], >= 0

    constexpr real pressure(real rho) const { return eos.pressure(rho) + pb; }
    // Inverse of pressure().
    real density(real p) const { return eos.density(p - pb); }
    constexpr real sound_speed(real rho) const { return eos.sound_speed(rho); }
    // density(pressure(rho0) + dp) - rho0: the background shifts both pressures alike.
    real density_offset(real dp) const { return eos.density_offset(dp); }
    template <class V, class = lanes::lanes_only<V>>
    V density_offset(const V& dp) const {
        return eos.density_offset(dp);
    }
};

}  // namespace mdsl
