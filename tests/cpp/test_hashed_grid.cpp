// The hashed cell index (CellIndex::hashed) against the dense grid: the same sorted order, the
// same points outside, and the same neighbours of every particle in the same order with the
// same r_ij (what the pair sweep hands the rows, so a solver gives identical results with
// either); neighbours of points that are not particles (cell_of), periodic axes, and memory that
// follows the points, not the domain's volume.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "mdsl/neighbour_grid.hpp"
#include "mdsl/sweep.hpp"

using mdsl::real;

namespace {

template <int Dim>
struct Seen {
    std::uint32_t j;
    std::array<real, Dim> rij;
    real r2;
    bool operator==(const Seen& o) const { return j == o.j && rij == o.rij && r2 == o.r2; }
};

template <int Dim>
struct Collect {
    std::vector<std::vector<Seen<Dim>>>& out;
    bool wants(std::uint32_t) const { return true; }
    std::vector<Seen<Dim>> begin(std::uint32_t) const { return {}; }
    void pair(std::vector<Seen<Dim>>& s, std::uint32_t, std::uint32_t j, const std::array<real, Dim>& rij,
              real r2) const {
        s.push_back({j, rij, r2});
    }
    void end(std::vector<Seen<Dim>>& s, std::uint32_t i) const { out[i] = std::move(s); }
};

template <int Dim>
using Coords = std::array<std::vector<real>, Dim>;

// Points in a few clusters (a sparse scene: most of the domain empty), some outside the domain,
// some on cell faces, one NaN.
template <int Dim>
Coords<Dim> cloud(std::size_t n, const std::array<real, Dim>& lo, const std::array<real, Dim>& hi, real cell,
                  unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    Coords<Dim> x;
    std::array<std::array<double, Dim>, 3> centre;
    for (auto& c : centre)
        for (int d = 0; d < Dim; ++d) c[d] = double(lo[d]) + (0.1 + 0.8 * u(rng)) * (double(hi[d]) - double(lo[d]));
    for (std::size_t i = 0; i < n; ++i) {
        const auto& c = centre[i % 3];
        for (int d = 0; d < Dim; ++d) {
            double v = c[d] + (u(rng) - 0.5) * 6 * double(cell);
            if (i % 97 == 0) v = double(lo[d]) + (u(rng) * 1.2 - 0.1) * (double(hi[d]) - double(lo[d]));
            if (i % 89 == 0) v = double(lo[d]) + std::floor(u(rng) * 4) * double(cell);  // on a face
            x[d].push_back(real(v));
        }
    }
    for (int d = 0; d < Dim; ++d) x[d].push_back(d == Dim - 1 ? std::numeric_limits<real>::quiet_NaN() : lo[d]);
    return x;
}

template <int Dim>
std::array<const real*, Dim> ptrs(const Coords<Dim>& x) {
    std::array<const real*, Dim> p;
    for (int d = 0; d < Dim; ++d) p[d] = x[d].data();
    return p;
}

// Builds both grids on the same points, sorts the points as a solver does, and checks that
// everything the sweep and the point queries see is the same.
template <int Dim>
void check_same(const std::array<real, Dim>& lo, const std::array<real, Dim>& hi, real cell,
                const std::array<bool, Dim>& periodic, std::size_t n, unsigned seed) {
    mdsl::CellGrid<Dim> dense(lo, hi, cell, periodic, mdsl::CellIndex::dense);
    mdsl::CellGrid<Dim> hashed(lo, hi, cell, periodic, mdsl::CellIndex::hashed);
    REQUIRE(hashed.index() == mdsl::CellIndex::hashed);
    Coords<Dim> x = cloud<Dim>(n, lo, hi, cell, seed);
    if (dense.any_periodic())
        for (int d = 0; d < Dim; ++d)
            if (periodic[d])
                for (auto& v : x[d]) v = dense.wrap(d, v);
    for (int build = 0; build < 2; ++build) {  // a second build reuses the hashed grid's table
        dense.build(ptrs<Dim>(x), x[0].size());
        hashed.build(ptrs<Dim>(x), x[0].size());
        REQUIRE(hashed.order() == dense.order());
        REQUIRE(hashed.n_inside() == dense.n_inside());
        REQUIRE(hashed.n_inside() < x[0].size());  // some points are outside
        REQUIRE(hashed.cell_begin(hashed.n_cells()) == dense.cell_begin(dense.n_cells()));
        REQUIRE(hashed.cell_end(hashed.n_cells()) == dense.cell_end(dense.n_cells()));
        // The hashed index holds at most the box's cells (fewer in a sparse scene).
        REQUIRE(hashed.n_cells() <= dense.n_cells());
        if (!dense.any_periodic() && Dim > 1) REQUIRE(hashed.n_cells() < dense.n_cells() / 2);
        if (build == 0) {  // perturb the points for the second build
            std::mt19937 rng(seed + 1);
            std::uniform_real_distribution<double> v(-0.5, 0.5);
            for (int d = 0; d < Dim; ++d)
                for (auto& c : x[d]) {
                    c = real(double(c) + v(rng) * double(cell));
                    if (periodic[d]) c = dense.wrap(d, c);
                }
        }
    }
    // The particles in cell order, as the solver keeps them.
    Coords<Dim> sorted;
    const std::size_t n_in = dense.n_inside();
    for (int d = 0; d < Dim; ++d)
        for (std::size_t k = 0; k < n_in; ++k) sorted[d].push_back(x[d][dense.order()[k]]);
    const real support2 = cell * cell;
    std::vector<std::vector<Seen<Dim>>> by_dense(n_in), by_hashed(n_in);
    mdsl::sweep(dense, ptrs<Dim>(sorted), support2, Collect<Dim>{by_dense});
    mdsl::sweep(hashed, ptrs<Dim>(sorted), support2, Collect<Dim>{by_hashed});
    std::size_t pairs = 0;
    for (std::size_t i = 0; i < n_in; ++i) {
        REQUIRE(by_hashed[i] == by_dense[i]);  // the same neighbours, order and r_ij
        pairs += by_dense[i].size();
    }
    REQUIRE(pairs > 5 * n_in);  // a meaningful number of neighbours per particle

    // Points that are not particles: near the particles (in cells that hold none, too), far
    // from them, outside the domain.
    std::mt19937_64 rng(seed + 2);
    std::uniform_real_distribution<double> u(-0.1, 1.1);
    for (int q = 0; q < 2000; ++q) {
        std::array<real, Dim> p;
        const std::size_t near = std::size_t(rng() % n_in);
        for (int d = 0; d < Dim; ++d)
            p[d] = q % 2 ? real(double(sorted[d][near]) + (u(rng) - 0.5) * 2.5 * double(cell))
                         : real(double(lo[d]) + u(rng) * (double(hi[d]) - double(lo[d])));
        std::vector<Seen<Dim>> a, b;
        mdsl::for_each_neighbour_of_point(dense, ptrs<Dim>(sorted), p, support2,
                                          [&](std::uint32_t j, const std::array<real, Dim>& r, real r2) {
                                              a.push_back({j, r, r2});
                                          });
        mdsl::for_each_neighbour_of_point(hashed, ptrs<Dim>(sorted), p, support2,
                                          [&](std::uint32_t j, const std::array<real, Dim>& r, real r2) {
                                              b.push_back({j, r, r2});
                                          });
        REQUIRE(b == a);
    }
}

template <int Dim>
std::array<real, Dim> filled(double v) {
    std::array<real, Dim> a;
    a.fill(real(v));
    return a;
}

}  // namespace

TEST_CASE("hashed cell index: the same order and neighbours as the dense grid, 1D 2D 3D", "[grid][hashed]") {
    check_same<1>(filled<1>(-1.0), filled<1>(3.0), real(0.05), {}, 3000, 1);
    check_same<2>(filled<2>(-1.0), filled<2>(3.0), real(0.05), {}, 6000, 2);
    check_same<3>({real(0), real(-0.5), real(0)}, {real(2), real(1.5), real(1.25)}, real(0.08), {}, 8000, 3);
}

TEST_CASE("hashed cell index across periodic seams equals the dense grid's", "[grid][hashed][periodic]") {
    for (unsigned seed = 10; seed < 12; ++seed) {
        check_same<2>(filled<2>(0.0), {real(2.0), real(1.0)}, real(0.07), {true, false}, 5000, seed);
        check_same<2>(filled<2>(0.0), {real(2.0), real(1.0)}, real(0.07), {true, true}, 5000, seed);
        check_same<3>(filled<3>(0.0), {real(1.0), real(0.8), real(0.7)}, real(0.09), {true, false, true}, 6000,
                      seed);
        check_same<3>(filled<3>(0.0), {real(1.0), real(0.8), real(0.7)}, real(0.09), {true, true, true}, 6000,
                      seed);
    }
}

TEST_CASE("hashed cell index: memory follows the points, not the domain's volume", "[grid][hashed]") {
    // The same 20 000 points in a tight box and in one 100x its volume (and 10^4x): the dense
    // grid's index grows with the box, the hashed one's does not.
    const real cell = real(0.02);
    Coords<3> x;
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0.0, 0.5);
    for (int i = 0; i < 20000; ++i)
        for (int d = 0; d < 3; ++d) x[d].push_back(real(u(rng)));
    auto bytes = [&](double scale, mdsl::CellIndex index) {
        mdsl::CellGrid<3> g(filled<3>(0.0), filled<3>(0.5 * scale), cell, {}, index);
        g.build(ptrs<3>(x), x[0].size());
        g.build(ptrs<3>(x), x[0].size());
        REQUIRE(g.n_inside() == x[0].size());
        return double(g.index_bytes());
    };
    // In the tight box the halo of empty cells around the points is cut off by the box; in a
    // larger one it is there (a layer of cells around the block), and that is all that grows.
    const double tight = bytes(1.0, mdsl::CellIndex::hashed);
    const double sparse = bytes(std::cbrt(100.0), mdsl::CellIndex::hashed);
    CHECK(sparse <= 1.6 * tight);
    CHECK(bytes(std::cbrt(1e4), mdsl::CellIndex::hashed) == sparse);
    CHECK(bytes(std::cbrt(100.0), mdsl::CellIndex::dense) > 10 * bytes(1.0, mdsl::CellIndex::dense));
    CHECK(sparse < 64.0 * double(x[0].size()));  // O(N): well under 64 bytes per point
}
