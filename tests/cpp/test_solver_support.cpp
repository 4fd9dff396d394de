// The pieces every generated solver shares: the output clock, the guard, the particle reorder.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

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
