// Linear equation of state for internal, low-Reynolds-number flows.
//
// J. P. Morris, P. J. Fox & Y. Zhu, "Modeling low Reynolds number incompressible flows using SPH",
// J. Comput. Phys. 136 (1997) 214-226, who take p = c^2 rho with a constant sound speed c; here
//
//     p = c0^2 (rho - rho0),
//
// which is zero at rest density, with their form recovered by a background pressure
// p_b = rho0 c0^2 (background_pressure.hpp). Its sound speed is c0 at every density; the pressure
// is a straight line of the density, so its inverse is exact: rho = rho0 + p / c0^2.
#pragma once

#include "mdsl/background_pressure.hpp"
#include "mdsl/config.hpp"
#include "mdsl/lane_math.hpp"

namespace mdsl {

struct LinearEOSMorris1997 {
    constexpr LinearEOSMorris1997(real rest_density, real sound_speed0)
        : rho0(rest_density), c0(sound_speed0), c0_squared(sound_speed0 * sound_speed0) {}

    // rho - rho0 is exact near rest density (Sterbenz), so pressure(rho0) is exactly 0.
    constexpr real pressure(real rho) const { return c0_squared * (rho - rho0); }

    // Inverse of pressure().
    constexpr real density(real p) const { return rho0 + p / c0_squared; }

    constexpr real sound_speed(real) const { return c0; }

    // density(pressure(rho0) + dp) - rho0: exact, dp / c0^2.
    constexpr real density_offset(real dp) const { return dp / c0_squared; }
    template <class V, class = lanes::lanes_only<V>>
    MDSL_INLINE V density_offset(const V& dp) const {
        return dp / lanes::lit<V>(c0_squared);
    }

    real rho0;        // rest density [kg/m^3]
    real c0;          // sound speed [m/s]
    real c0_squared;  // c0^2 [m^2/s^2]
};

}  // namespace mdsl
