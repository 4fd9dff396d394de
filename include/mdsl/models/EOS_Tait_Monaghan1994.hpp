// Tait equation of state for weakly-compressible SPH.
//
// J. J. Monaghan, "Simulating free surface flows with SPH", J. Comput. Phys. 110 (1994) 399-406,
// after G. K. Batchelor, "An Introduction to Fluid Dynamics" (1967):
//
//     p = B ((rho/rho0)^gamma - 1),   B = rho0 c0^2 / gamma,   gamma = 7,
//
// with c0 an artificial sound speed (about 10x the largest flow speed) that keeps density
// fluctuations near 1 %. gamma = 7 is fixed so the power is three multiplications, not pow().
#pragma once

#include <cmath>

#include "mdsl/config.hpp"

namespace mdsl {

struct TaitEOS {
    static constexpr int gamma = 7;

    constexpr TaitEOS(real rest_density, real sound_speed0)
        : rho0(rest_density),
          c0(sound_speed0),
          B(rest_density * sound_speed0 * sound_speed0 / real(gamma)) {}

    // rho/rho0 is a division, not a multiplication by 1/rho0, so that pressure(rho0) is exactly 0.
    constexpr real pressure(real rho) const {
        const real x = rho / rho0;
        const real x3 = x * x * x;
        return B * (x3 * x3 * x - real(1));
    }

    // Inverse of pressure(); defined for p > -B (at p = -B the density is 0).
    real density(real p) const {
        return rho0 * std::pow(p / B + real(1), real(1) / real(gamma));
    }

    // c = sqrt(dp/drho) = sqrt(gamma B/rho0 (rho/rho0)^(gamma-1)) = c0 (rho/rho0)^3.
    constexpr real sound_speed(real rho) const {
        const real x = rho / rho0;
        return c0 * x * x * x;
    }

    real rho0;  // rest density [kg/m^3]
    real c0;    // sound speed at rest density [m/s]
    real B;     // pressure scale rho0 c0^2 / gamma [Pa]
};

}  // namespace mdsl
