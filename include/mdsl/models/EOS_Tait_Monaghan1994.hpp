// Tait equation of state for weakly-compressible SPH.
//
// J. J. Monaghan, "Simulating free surface flows with SPH", J. Comput. Phys. 110 (1994) 399-406,
// after G. K. Batchelor, "An Introduction to Fluid Dynamics" (1967):
//
//     p = B ((rho/rho0)^gamma - 1),   B = rho0 c0^2 / gamma,
//
// with c0 an artificial sound speed (about 10x the largest flow speed) that keeps density
// fluctuations near 1 %, and gamma = 7 for water. Its sound speed is
//     c = sqrt(dp/drho) = c0 (rho/rho0)^((gamma-1)/2).
//
// The exponent is the scene's (`\parameter{gamma}`). `IntegerGamma` is gamma when it is a whole
// number (the generated code passes its constant `tait_power`): then both powers are products,
// by repeated squaring with an exponent the compiler knows (gamma = 7: four multiplications, as
// x^3 x^3 x), and no std::pow runs per particle. IntegerGamma = 0 takes any gamma >= 1 with
// std::pow. The inverse, density(p), always uses std::pow: it runs only at the start.
#pragma once

#include <cmath>
#include <limits>
#include <type_traits>

#include "mdsl/background_pressure.hpp"
#include "mdsl/config.hpp"
#include "mdsl/lane_math.hpp"

namespace mdsl {

// x^N for a whole N >= 0 known to the compiler, by repeated squaring.
template <int N>
constexpr real integer_power(real x) {
    static_assert(N >= 0, "a whole, nonnegative exponent");
    real out = 1, base = x;
    for (int n = N; n > 0; n /= 2) {
        if (n % 2) out *= base;
        if (n > 1) base *= base;
    }
    return out;
}

template <int IntegerGamma>
struct TaitEOS {
    static_assert(IntegerGamma >= 0, "IntegerGamma is gamma (a whole number) or 0 (std::pow)");

    constexpr TaitEOS(real rest_density, real sound_speed0, real exponent)
        : rho0(rest_density),
          c0(sound_speed0),
          gamma(exponent),
          B(rest_density * sound_speed0 * sound_speed0 / exponent),
          inv_rho0_c0_squared_(inverse(rest_density * sound_speed0 * sound_speed0)),
          a_{series(exponent, 2), series(exponent, 3), series(exponent, 4), series(exponent, 5)} {}

    // rho/rho0 is a division, not a multiplication by 1/rho0, so that pressure(rho0) is exactly 0.
    constexpr real pressure(real rho) const {
        const real x = rho / rho0;
        if constexpr (IntegerGamma > 0) {
            return B * (integer_power<IntegerGamma>(x) - real(1));
        } else {
            return B * (std::pow(x, gamma) - real(1));
        }
    }

    // Inverse of pressure(); defined for p > -B (at p = -B the density is 0).
    real density(real p) const { return rho0 * std::pow(p / B + real(1), real(1) / gamma); }

    // density(pressure(rho0) + dp) - rho0 for a small pressure difference dp, without a pow: the
    // binomial series of rho0 (1 + gamma x)^(1/gamma) - rho0 in x = dp/(rho0 c0^2),
    //   rho0 sum_k a_k x^k,  a_1 = 1,  a_k = a_{k-1} (1 - (k-1) gamma)/k,
    // to fifth order. Across one kernel support of a hydrostatic column x <= g 2h/c0^2 ~ 1e-4, where
    // the sixth-order term is ~2e-17 of the first (1e-13 at 5e-4); beyond |x| = 5e-4 (a low c0) it takes the
    // exact inverse. Density diffusion with the hydrostatic part removed (Fourtakas et al. 2019)
    // calls it once per pair: a pow there cost 1.7x the Molteni term's time on the demo.
    // In SIMD lanes (a lane vector) only the series is taken: mdslc puts a scene's pairs in lanes
    // only where g 2h/c0^2 is below 2e-3 (compiler/backend/codegen.py, _TAIT_SERIES_BOUND).
    real density_offset(real dp) const { return density_offset_of(dp); }
    template <class V, class = lanes::lanes_only<V>>
    MDSL_INLINE V density_offset(const V& dp) const {
        return density_offset_of(dp);
    }
    template <class T>
    MDSL_INLINE T density_offset_of(const T& dp) const {
        using lanes::lit;
        const T x = dp * lit<T>(inv_rho0_c0_squared_);
        if constexpr (std::is_same_v<T, real>) {
            if (std::abs(x) > real(series_bound)) return density(dp) - rho0;
        }
        return lit<T>(rho0) * x * (T(1) + x * (lit<T>(a_[0]) + x * (lit<T>(a_[1]) + x * (lit<T>(a_[2]) + x * lit<T>(a_[3])))));
    }
    static constexpr double series_bound = 5e-4;  // |dp/(rho0 c0^2)| up to which the series is taken

    // c = c0 (rho/rho0)^((gamma-1)/2): a product for odd gamma, one square root more for even.
    constexpr real sound_speed(real rho) const {
        const real x = rho / rho0;
        if constexpr (IntegerGamma > 0 && IntegerGamma % 2 == 1) {
            return c0 * integer_power<(IntegerGamma - 1) / 2>(x);
        } else if constexpr (IntegerGamma > 0) {
            return c0 * integer_power<(IntegerGamma - 2) / 2>(x) * std::sqrt(x);
        } else {
            return c0 * std::pow(x, real(0.5) * (gamma - real(1)));
        }
    }

    real rho0;   // rest density [kg/m^3]
    real c0;     // sound speed at rest density [m/s]
    real gamma;  // the exponent (= IntegerGamma where that is not 0)
    real B;      // pressure scale rho0 c0^2 / gamma [Pa]

private:
    // 1/k, or infinity where 1/k overflows (a scene whose rho0 c0^2 underflows: a division that
    // overflows is no constant expression, and the start check reports such a scene).
    static constexpr real inverse(real k) {
        return k > real(1) / std::numeric_limits<real>::max() ? real(1) / k : std::numeric_limits<real>::infinity();
    }
    // a_k of density_offset's series: prod_{i<k} (1 - i gamma) / k!.
    static constexpr real series(real g, int k) {
        real a = 1;
        for (int i = 1; i < k; ++i) a *= (real(1) - real(i) * g) / real(i + 1);
        return a;
    }
    real inv_rho0_c0_squared_;
    real a_[4];  // a_2 .. a_5
};

}  // namespace mdsl
