// The pieces every generated solver shares: the output clock, the guard, the particle reorder.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "mdsl/neighbour_grid.hpp"
#include "mdsl/solver_support.hpp"

using mdsl::real;

TEST_CASE("OutputClock lands exactly on output times without sliver steps", "[support]") {
    mdsl::OutputClock clock(0.1, 0.25);
    double t = 0;
    int outputs = 0;
    double smallest = 1;
    std::vector<double> times;
    while (!clock.done(t)) {
        const double dt = clock.clip(t, 0.03);
        smallest = std::min(smallest, dt);
        t = clock.advance(t, dt);
        if (clock.output_due(t)) {
            ++outputs;
            times.push_back(t);
        }
    }
    REQUIRE(outputs == 3);
    CHECK(times[0] == 0.1);  // exact: advance() snaps onto the output time
    CHECK(times[1] == 0.2);
    CHECK(times[2] == 0.25);  // the end is an output time too
    CHECK(smallest >= 0.5 * 0.01 - 1e-15);  // never below half the remaining distance
}

// The double nearest the decimal number `text`: what a user means by it.
static double nearest(const std::string& text) { return std::strtod(text.c_str(), nullptr); }

TEST_CASE("OutputClock: output times are the decimal multiples of every, not binary ones", "[support]") {
    // 7 x 0.1 in binary is 0.7000000000000001; the schedule means 0.7. Every k up to 20 000, for
    // intervals that show the noise at small k (0.1 at k = 3, 0.003 at k = 3, 0.011 at k = 5).
    for (const char* every : {"0.1", "0.003", "0.011", "0.02", "2.5e-05", "1", "0.125", "1234.5"}) {
        const double e = nearest(every);
        const mdsl::OutputClock clock(e, 1e300);
        int noisy = 0;
        for (std::uint64_t k = 0; k <= 20000; ++k) {
            char meant[64];
            // k x every in decimal, written out: k digits of every times 10^exponent.
            const std::string text(every);
            const auto epos = text.find('e');
            const std::string mant = text.substr(0, epos);
            const int exp_extra = epos == std::string::npos ? 0 : std::atoi(text.c_str() + epos + 1);
            const auto dot = mant.find('.');
            const std::string digits = dot == std::string::npos ? mant : mant.substr(0, dot) + mant.substr(dot + 1);
            const int decimals = dot == std::string::npos ? 0 : int(mant.size() - dot - 1);
            std::snprintf(meant, sizeof meant, "%llue%d", static_cast<unsigned long long>(k) * std::stoull(digits),
                          exp_extra - decimals);
            if (double(k) * e != nearest(meant)) ++noisy;
            REQUIRE(clock.time_of(k) == nearest(meant));
        }
        // The check is not vacuous: binary k x every differs for some k, except where every is a
        // binary fraction (1, 0.125 and 1234.5 multiply exactly).
        const bool binary = e == 1 || e == 0.125 || e == 1234.5;
        CHECK((noisy > 0) != binary);
    }
    CHECK(mdsl::OutputClock(0.1, 1).time_of(7) == 0.7);
    CHECK(mdsl::OutputClock(0.1, 1).time_of(11) == 1.0);  // never past the end time
}

TEST_CASE("OutputClock: an every that is no short decimal (1/3) keeps binary multiples", "[support]") {
    const double third = 1.0 / 3.0;  // 0.3333333333333333: 16 digits, no decimal was typed
    const mdsl::OutputClock clock(third, 1e300);
    double last = -1;
    for (std::uint64_t k = 0; k <= 3000; ++k) {
        const double t = clock.time_of(k);
        CHECK(t == double(k) * third);
        CHECK(t > last);
        last = t;
    }
    CHECK(clock.time_of(3) == 1.0);
    CHECK(mdsl::OutputClock(1.0 / 30.0, 1e300).time_of(30) == 1.0);
}

TEST_CASE("OutputClock: the simulated clock lands on the scheduled times exactly", "[support]") {
    for (const double dt : {0.03, 0.0123, 0.001, 0.25}) {
        mdsl::OutputClock clock(0.1, 1.0);
        double t = 0;
        std::vector<double> times;
        while (!clock.done(t)) {
            t = clock.advance(t, clock.clip(t, dt));
            if (clock.output_due(t)) times.push_back(t);
        }
        REQUIRE(times.size() == 10);
        const std::vector<double> meant{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
        CHECK(times == meant);
        CHECK(t == 1.0);
    }
}

TEST_CASE("healthy: finite values with density within [0.5, 2] rho0", "[support]") {
    CHECK(mdsl::healthy(real(1), real(0)));
    CHECK(mdsl::healthy(real(0.5), real(1)));
    CHECK(mdsl::healthy(real(2), real(1)));
    CHECK_FALSE(mdsl::healthy(real(2.01), real(0)));
    CHECK_FALSE(mdsl::healthy(real(0.49), real(0)));
    CHECK_FALSE(mdsl::healthy(std::numeric_limits<real>::quiet_NaN(), real(0)));
    CHECK_FALSE(mdsl::healthy(real(1), std::numeric_limits<real>::infinity()));
}

// (No ';' in a test name: catch_discover_tests splits names there, and ctest then runs two halves
// that match no test and pass. tests/python/test_cpp_tests.py checks every name.)
TEST_CASE("Particles: reorder follows the grid and drops those outside, and the guard finds the culprit",
          "[support]") {
    mdsl::Particles<2> ps;
    ps.add(mdsl::Vec<2>(0.9, 0.1), mdsl::Kind::fluid, real(1000));   // id 0
    ps.add(mdsl::Vec<2>(0.1, 0.1), mdsl::Kind::fluid, real(1001));   // id 1
    ps.add(mdsl::Vec<2>(5.0, 0.1), mdsl::Kind::fluid, real(1002));   // id 2: outside
    ps.add(mdsl::Vec<2>(0.1, 0.9), mdsl::Kind::boundary, real(1003)); // id 3
    ps.resize_rates();
    mdsl::CellGrid<2> grid({real(0), real(0)}, {real(1), real(1)}, real(0.5));
    grid.build({ps.pos[0].data(), ps.pos[1].data()}, ps.size());
    ps.reorder(grid.order(), grid.n_inside());
    REQUIRE(ps.size() == 3);
    CHECK(ps.id == std::vector<std::uint32_t>{1, 0, 3});  // cells (0,0), (1,0), (0,1)
    CHECK(ps.rho == std::vector<real>{real(1001), real(1000), real(1003)});
    CHECK(ps.acc[0].size() == 3);

    ps.rho[1] = real(2500);  // id 0 now over-compressed
    ps.rho[0] = std::numeric_limits<real>::quiet_NaN();  // id 1 broken too: the lowest id wins
    const auto bad = mdsl::find_unhealthy(ps, real(1000));
    CHECK(bad.id == 0);
    CHECK(bad.density == real(2500));
    CHECK(bad.position[0] == Approx(0.9));
    CHECK_THAT(bad.what, Catch::Contains("density 2500 kg/m^3 (2.5 rho0, allowed 0.5-2)"));
    ps.rho[1] = real(1000);
    const auto only = mdsl::find_unhealthy(ps, real(1000));
    CHECK(only.id == 1);
    CHECK_THAT(only.what, Catch::Contains("non-finite density"));

    // The generated guard also fails a particle whose acceleration is not finite: the search for
    // the culprit must find it too, or the message names particle 0 at the origin.
    ps.rho[0] = real(1000);
    ps.acc[1][2] = std::numeric_limits<real>::infinity();  // a wall: not the guard's business
    ps.acc[0][1] = std::numeric_limits<real>::quiet_NaN();  // id 0
    const auto accelerated = mdsl::find_unhealthy(ps, real(1000));
    CHECK(accelerated.id == 0);
    CHECK_THAT(accelerated.what, Catch::Contains("non-finite acceleration"));
    ps.acc[0][1] = 0;
    ps.vel[0][0] = std::numeric_limits<real>::infinity();  // id 1
    CHECK_THAT(mdsl::find_unhealthy(ps, real(1000)).what, Catch::Contains("non-finite velocity"));
}
