// Tait equation of state (Monaghan 1994): zero pressure at rest density, inverse, sound speed.
#include <catch2/catch.hpp>

#include <cmath>

#include "mdsl/models/EOS_Tait_Monaghan1994.hpp"
#include "test_support.hpp"

using mdsl::real;
using mdsl_test::real_is_float;

static_assert(mdsl::TaitEOS(1000, 20).B == real(1000) * real(20) * real(20) / real(7), "B = rho0 c0^2 / 7");
static_assert(mdsl::TaitEOS(1000, 20).pressure(1000) == 0, "no pressure at rest density, exactly");

TEST_CASE("Tait EOS: pressure, inverse and sound speed", "[eos]") {
    const double rho0 = 1000, c0 = 24.3;
    const mdsl::TaitEOS eos(static_cast<real>(rho0), static_cast<real>(c0));
    const double B = rho0 * c0 * c0 / 7;
    CHECK(double(eos.B) == Approx(B).epsilon(1e-7));
    CHECK(eos.pressure(eos.rho0) == 0);
    CHECK(eos.sound_speed(eos.rho0) == eos.c0);
    // density() inverts pressure() up to pow() rounding, amplified by at most gamma: 1e-13 in
    // double, 1e-6 in float.
    const double rel = real_is_float ? 1e-6 : 1e-13;
    for (const double rho : {900.0, 980.0, 999.9, 1000.0, 1000.1, 1020.0, 1100.0}) {
        const double p = double(eos.pressure(real(rho)));
        // Near rest density p is a difference of numbers of size B: its error is a few
        // machine epsilons of B, not of p.
        CHECK(p == Approx(B * (std::pow(rho / rho0, 7) - 1)).margin((real_is_float ? 1e-6 : 1e-13) * B));
        CHECK(double(eos.density(real(p))) == Approx(rho).epsilon(rel));
        // c^2 = dp/drho, checked against a central difference (relative error ~1e-8 from
        // truncation and rounding; float only resolves ~1e-3 over this step).
        const double step = real_is_float ? 0.5 : 1e-3;
        const double dpdrho = (double(eos.pressure(real(rho + step))) - double(eos.pressure(real(rho - step)))) / (2 * step);
        const double c = double(eos.sound_speed(real(rho)));
        CHECK(c * c == Approx(dpdrho).epsilon(real_is_float ? 1e-3 : 1e-7));
        CHECK(c == Approx(c0 * std::pow(rho / rho0, 3)).epsilon(rel));
    }
    // Monotone: more compression, more pressure.
    CHECK(eos.pressure(real(1001)) > 0);
    CHECK(eos.pressure(real(999)) < 0);
}
