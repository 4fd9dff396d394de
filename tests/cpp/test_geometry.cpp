// Particle lattices: counts and positions that follow from the documented rules.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "mdsl/geometry.hpp"
#include "test_support.hpp"

using mdsl::Points;
using mdsl::real;
using mdsl::Vec;
using mdsl_test::real_is_float;

namespace {

const double tiny = real_is_float ? 1e-5 : 1e-12;

Vec<2> v2(double x, double y) { return Vec<2>(real(x), real(y)); }
Vec<3> v3(double x, double y, double z) { return Vec<3>(real(x), real(y), real(z)); }

template <int Dim>
bool contains(const Points<Dim>& pts, const Vec<Dim>& p) {
    for (const auto& q : pts)
        if (double((q - p).norm()) < 1e-4) return true;
    return false;
}

}  // namespace

TEST_CASE("fill_box: the seed dam break column", "[geometry]") {
    // The seed docs: a 1 x 0.5 rectangle at spacing 0.02 gives 1250 particles.
    Points<2> pts;
    CHECK(mdsl::fill_box<2>(v2(0, 0), v2(1, 0.5), real(0.02), pts) == 1250);
    REQUIRE(pts.size() == 1250);
    CHECK(double(pts.front()[0]) == Approx(0.01));
    CHECK(double(pts.front()[1]) == Approx(0.01));
    CHECK(double(pts.back()[0]) == Approx(0.99));
    CHECK(double(pts.back()[1]) == Approx(0.49));
    for (const auto& p : pts) {
        CHECK(p[0] > 0);
        CHECK(p[0] < 1);
        CHECK(p[1] > 0);
        CHECK(p[1] < real(0.5));
    }
    // Appends, and 3D: 10 x 5 x 4 cells.
    Points<3> cube;
    CHECK(mdsl::fill_box<3>(v3(0, 0, 0), v3(0.1, 0.05, 0.04), real(0.01), cube) == 200);
    CHECK(mdsl::fill_box<3>(v3(1, 0, 0), v3(1.02, 0.01, 0.01), real(0.01), cube) == 2);
    CHECK(cube.size() == 202);
    // round, not floor: 0.3/0.1 is 2.9999999999999996 in double.
    Points<2> small;
    CHECK(mdsl::fill_box<2>(v2(0, 0), v2(0.3, 0.3), real(0.1), small) == 9);
    // Two boxes side by side tile without a doubled point.
    Points<2> two;
    mdsl::fill_box<2>(v2(0, 0), v2(0.5, 0.5), real(0.02), two);
    mdsl::fill_box<2>(v2(0.5, 0), v2(1, 0.5), real(0.02), two);
    CHECK(mdsl::remove_near_duplicates<2>(two, real(0.01)) == 0);
    CHECK(two.size() == 1250);
}

TEST_CASE("fill_ball: cell-centred lattice symmetric about the centre", "[geometry]") {
    Points<2> disc;
    const double R = 0.5, dx = 0.01;
    mdsl::fill_ball<2>(v2(1, 2), real(R), real(dx), disc);
    // Area / dx^2 = 7853.98; the boundary row makes a difference of order perimeter/dx (~300)
    // at most, in practice much less.
    CHECK(double(disc.size()) == Approx(3.14159265 * R * R / (dx * dx)).epsilon(0.01));
    CHECK(disc.size() % 4 == 0);  // symmetric in both axes: whole quadruples
    Vec<2> sum = Vec<2>::Zero();
    for (const auto& p : disc) {
        CHECK(double((p - v2(1, 2)).norm()) < R);
        sum += p - v2(1, 2);
        // On the (i + 1/2) dx lattice around the centre.
        const double fx = (double(p[0]) - 1) / dx - 0.5;
        CHECK(std::abs(fx - std::round(fx)) < 1e-3);
    }
    CHECK(double(sum.norm()) < 1e-6 * double(disc.size()));
    // Strictly inside: the four points at distance exactly sqrt(1/2) are left out at R = sqrt(1/2).
    Points<2> four;
    CHECK(mdsl::fill_ball<2>(v2(0, 0), real(std::sqrt(real(0.5))), real(1), four) == 0);
    CHECK(mdsl::fill_ball<2>(v2(0, 0), real(1), real(1), four) == 4);
    Points<3> ball;
    mdsl::fill_ball<3>(v3(0, 0, 0), real(0.1), real(0.01), ball);
    CHECK(double(ball.size()) == Approx(4.0 / 3.0 * 3.14159265 * 1000).epsilon(0.02));
    CHECK(ball.size() % 8 == 0);
}

TEST_CASE("wall_segment: layers pushed away and extended past the ends", "[geometry]") {
    Points<2> wall;
    // Bottom wall of length 1 at dx 0.1, fluid above: layers go down.
    CHECK(mdsl::wall_segment(v2(0, 0), v2(1, 0), v2(0, -1), real(0.1), 3, wall) == 11 + 13 + 15);
    REQUIRE(wall.size() == 39);
    // Layer 0: y = 0, x = 0 .. 1; layer 1: y = -0.1, x = -0.1 .. 1.1; layer 2: y = -0.2, x = -0.2 .. 1.2.
    CHECK(double(wall[0][0]) == Approx(0.0).margin(tiny));
    CHECK(double(wall[10][0]) == Approx(1.0));
    CHECK(double(wall[11][1]) == Approx(-0.1));
    CHECK(double(wall[11][0]) == Approx(-0.1));
    CHECK(double(wall[23][0]) == Approx(1.1));
    CHECK(double(wall[24][0]) == Approx(-0.2));
    CHECK(double(wall[24][1]) == Approx(-0.2));
    CHECK(double(wall[38][0]) == Approx(1.2));
    for (std::size_t k = 1; k < 11; ++k) CHECK(double((wall[k] - wall[k - 1]).norm()) == Approx(0.1));
    // A length that is not a multiple of dx: round(0.96/0.1) = 10 segments of 0.096.
    Points<2> odd;
    CHECK(mdsl::wall_segment(v2(0, 0), v2(0, 0.96), v2(1, 0), real(0.1), 1, odd) == 11);
    CHECK(double(odd[1][1]) == Approx(0.096));
    // A slanted wall keeps its layers parallel, whatever part of `away` runs along the wall.
    Points<2> slant;
    mdsl::wall_segment(v2(0, 0), v2(1, 1), v2(1, 0), real(0.1), 2, slant);
    const Vec<2> normal = v2(1, -1).normalized();
    for (std::size_t k = 0; k < slant.size(); ++k) {
        const double offset = double(slant[k].dot(normal));
        CHECK((std::abs(offset) < 1e-5 || std::abs(offset - 0.1) < 1e-5));
    }
    // A tiny segment still gets both end points.
    Points<2> shorty;
    CHECK(mdsl::wall_segment(v2(0, 0), v2(0.01, 0), v2(0, -1), real(0.1), 1, shorty) == 2);
    CHECK_THROWS_AS(mdsl::wall_segment(v2(0, 0), v2(1, 0), v2(1, 0), real(0.1), 1, shorty), std::invalid_argument);
    CHECK_THROWS_AS(mdsl::wall_segment(v2(0, 0), v2(0, 0), v2(0, 1), real(0.1), 1, shorty), std::invalid_argument);
    CHECK_THROWS_AS(mdsl::wall_segment(v2(0, 0), v2(1, 0), v2(0, 1), real(0.1), 0, shorty), std::invalid_argument);
}

TEST_CASE("wall corners: two walls overlap, duplicates removed", "[geometry]") {
    Points<2> walls;
    mdsl::wall_segment(v2(0, 0), v2(1, 0), v2(0, -1), real(0.1), 2, walls);   // bottom
    mdsl::wall_segment(v2(0, 0), v2(0, 1), v2(-1, 0), real(0.1), 2, walls);   // left
    REQUIRE(walls.size() == 2 * (11 + 13));
    // Shared points: the corner (0,0) of layer 0 and (-0.1,-0.1) of layer 1.
    const Points<2> before = walls;
    CHECK(mdsl::remove_near_duplicates<2>(walls, real(0.05)) == 2);
    CHECK(walls.size() == 46);
    CHECK(contains(walls, v2(-0.1, -0.1)));
    CHECK(contains(walls, v2(-0.1, 0.0)));  // the corner is filled
    CHECK(contains(walls, v2(0.0, -0.1)));
    // Kept points keep their order: the first 24 (the bottom wall) are untouched.
    for (std::size_t k = 0; k < 24; ++k) CHECK(walls[k] == before[k]);
}

TEST_CASE("remove_near_duplicates agrees with a greedy brute force", "[geometry]") {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1, 1);
    Points<3> pts;
    for (int i = 0; i < 3000; ++i) pts.push_back(v3(u(rng), u(rng), u(rng)));
    for (int i = 0; i < 200; ++i) pts.push_back(pts[std::size_t(i * 7)]);  // exact duplicates
    const real tol = real(0.08);
    Points<3> expected;
    for (const auto& p : pts) {
        bool near = false;
        for (const auto& q : expected) near = near || (q - p).norm() <= tol;
        if (!near) expected.push_back(p);
    }
    Points<3> got = pts;
    const std::size_t removed = mdsl::remove_near_duplicates<3>(got, tol);
    CHECK(removed == pts.size() - expected.size());
    REQUIRE(got.size() == expected.size());
    for (std::size_t k = 0; k < got.size(); ++k) CHECK(got[k] == expected[k]);
    CHECK(removed > 200);
    // "Within tol" includes tol itself (exact in binary).
    Points<2> pair{v2(0, 0), v2(0.5, 0), v2(1.25, 0)};
    CHECK(mdsl::remove_near_duplicates<2>(pair, real(0.5)) == 1);
    CHECK(pair.size() == 2);
    CHECK(pair[1] == v2(1.25, 0));
}

TEST_CASE("wall_flat_box: 2D segment and 3D patch", "[geometry]") {
    Points<2> seg;
    // Same rule as wall_segment: bottom wall y = 0 from x = 0 to 1.
    CHECK(mdsl::wall_flat_box<2>(v2(0, 0), v2(1, 0), v2(0, -1), real(0.1), 3, seg) == 39);
    Points<2> ref;
    mdsl::wall_segment(v2(0, 0), v2(1, 0), v2(0, -1), real(0.1), 3, ref);
    REQUIRE(ref.size() == seg.size());
    for (std::size_t k = 0; k < seg.size(); ++k) CHECK(double((seg[k] - ref[k]).norm()) < 1e-5);

    Points<3> patch;
    // Floor z = 0 over [0,1] x [0,0.5], two layers below: 11 x 6, then 13 x 8.
    CHECK(mdsl::wall_flat_box<3>(v3(0, 0, 0), v3(1, 0.5, 0), v3(0, 0, -1), real(0.1), 2, patch) == 66 + 104);
    CHECK(contains(patch, v3(-0.1, -0.1, -0.1)));
    CHECK(contains(patch, v3(1.1, 0.6, -0.1)));
    CHECK(contains(patch, v3(1.0, 0.5, 0.0)));
    for (const auto& p : patch) CHECK(p[2] <= real(1e-6));
    CHECK_THROWS_AS(mdsl::wall_flat_box<3>(v3(0, 0, 0), v3(1, 1, 1), v3(0, 0, -1), real(0.1), 1, patch),
                    std::invalid_argument);  // no zero extent
    CHECK_THROWS_AS(mdsl::wall_flat_box<3>(v3(0, 0, 0), v3(1, 0, 0), v3(0, 0, -1), real(0.1), 1, patch),
                    std::invalid_argument);  // two zero extents
    CHECK_THROWS_AS(mdsl::wall_flat_box<3>(v3(0, 0, 0), v3(1, 1, 0), v3(1, 0, 0), real(0.1), 1, patch),
                    std::invalid_argument);  // `away` in the wall plane
}

TEST_CASE("wall_solid_box: a cell-centred shell of `layers` cells", "[geometry]") {
    Points<2> sq;
    // 10 x 10 cells on [0,1]^2, centres at 0.05 .. 0.95; 2 layers drop the 6 x 6 interior.
    CHECK(mdsl::wall_solid_box<2>(v2(0, 0), v2(1, 1), real(0.1), 2, sq) == 100 - 36);
    CHECK(contains(sq, v2(0.05, 0.05)));
    CHECK(contains(sq, v2(0.15, 0.55)));
    CHECK_FALSE(contains(sq, v2(0.25, 0.55)));
    Points<2> outline;
    CHECK(mdsl::wall_solid_box<2>(v2(0, 0), v2(1, 1), real(0.1), 1, outline) == 36);
    Points<2> full;
    CHECK(mdsl::wall_solid_box<2>(v2(0, 0), v2(1, 1), real(0.1), 5, full) == 100);
    Points<3> cube;
    CHECK(mdsl::wall_solid_box<3>(v3(0, 0, 0), v3(1, 1, 1), real(0.1), 2, cube) == 1000 - 216);
    for (const auto& p : cube) {
        double depth = 1;
        for (int d = 0; d < 3; ++d) depth = std::min({depth, double(p[d]), 1 - double(p[d])});
        CHECK(depth >= 0.05 - 1e-6);  // the outer row is half a spacing inside the faces
        CHECK(depth <= 0.15 + 1e-6);  // and the shell two cells thick
    }
    // A slab thinner than the shell is kept whole; spacing fitted to 0.96 (10 cells of 0.096).
    Points<2> slab;
    CHECK(mdsl::wall_solid_box<2>(v2(0, 0), v2(0.96, 0.1), real(0.1), 3, slab) == 10 * 1);
    CHECK(contains(slab, v2(0.048, 0.05)));
    CHECK(contains(slab, v2(0.912, 0.05)));
}

TEST_CASE("wall_solid_ball: cell-centred shell R - layers dx <= r < R", "[geometry]") {
    Points<2> ring;
    const double R = 0.5, dx = 0.05;
    mdsl::wall_solid_ball<2>(v2(0, 0), real(R), real(dx), 2, ring);
    CHECK(contains(ring, v2(0.475, 0.025)));   // the outermost cell centre on the x axis
    CHECK(contains(ring, v2(-0.025, -0.425)));
    CHECK_FALSE(contains(ring, v2(0.375, 0.025)));  // inside the shell's inner radius
    for (const auto& p : ring) {
        CHECK(double(p.norm()) < R);
        CHECK(double(p.norm()) >= R - 2 * dx - 1e-6);
    }
    // Annulus area / dx^2 = pi (R^2 - (R-2dx)^2) / dx^2 = 113; lattice counting adds noise.
    CHECK(double(ring.size()) == Approx(3.14159265 * (R * R - (R - 2 * dx) * (R - 2 * dx)) / (dx * dx)).epsilon(0.15));
    // Counted independently: cell centres (i + 1/2)/4 with 0.5 <= r < 1 for R = 1, dx = 0.25.
    Points<2> exact;
    mdsl::wall_solid_ball<2>(v2(0, 0), real(1), real(0.25), 2, exact);
    std::size_t expected = 0;
    for (int i = -4; i < 4; ++i)
        for (int j = -4; j < 4; ++j) {
            const double r = std::hypot((i + 0.5) / 4, (j + 0.5) / 4);
            expected += (r >= 0.5 && r < 1);
        }
    CHECK(exact.size() == expected);
    Points<3> shell;
    mdsl::wall_solid_ball<3>(v3(1, 1, 1), real(0.2), real(0.05), 1, shell);
    CHECK(contains(shell, v3(1.175, 1.025, 1.025)));
    for (const auto& p : shell) {
        const double r = double((p - v3(1, 1, 1)).norm());
        CHECK(r >= 0.15 - 1e-6);
        CHECK(r < 0.2);
    }
}

