// mdsl::sweep against O(N^2) brute force: every row gets every pair within the support (itself
// included) exactly once, with r_ij = r_i - r_j and its square; rows that are not wanted get
// nothing; and the order within a row does not depend on the thread count.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "mdsl/neighbour_grid.hpp"
#include "mdsl/sweep.hpp"
#include "sorted_cloud.hpp"

using mdsl::real;

namespace {

struct Found {
    std::uint32_t j;
    double rx, r2;
};

// Collects, for each wanted row, the pairs the sweep hands it, in order.
template <int Dim>
struct Collect {
    std::vector<std::vector<Found>>& out;
    std::uint32_t skip_below;  // rows below this index are not wanted
    bool wants(std::uint32_t i) const { return i >= skip_below; }
    std::vector<Found> begin(std::uint32_t) const { return {}; }
    void pair(std::vector<Found>& s, std::uint32_t, std::uint32_t j, const std::array<real, Dim>& rij, real r2) const {
        s.push_back({j, double(rij[0]), double(r2)});
    }
    void end(std::vector<Found>& s, std::uint32_t i) const { out[i] = std::move(s); }
};

template <int Dim>
void check_against_brute_force(std::size_t n, std::uint32_t seed, bool x_sorted = false) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::array<std::vector<real>, Dim> x;
    for (std::size_t i = 0; i < n; ++i)
        for (int d = 0; d < Dim; ++d) x[d].push_back(real(u(rng)));
    const real support = real(0.12);
    mdsl::CellGrid<Dim> grid([] {
        std::array<real, Dim> a;
        a.fill(real(0));
        return a;
    }(), [] {
        std::array<real, Dim> a;
        a.fill(real(1));
        return a;
    }(), support);
    grid.sort_cells_along_x(x_sorted);
    std::array<const real*, Dim> pos;
    for (int d = 0; d < Dim; ++d) pos[d] = x[d].data();
    grid.build(pos, n);
    // The sweep works on cell-sorted particles: sort the coordinates as a solver does.
    std::array<std::vector<real>, Dim> sorted;
    for (int d = 0; d < Dim; ++d) {
        for (std::size_t k = 0; k < n; ++k) sorted[d].push_back(x[d][grid.order()[k]]);
        pos[d] = sorted[d].data();
    }
    const std::uint32_t skip = std::uint32_t(n / 10);
    std::vector<std::vector<Found>> got(n);
    mdsl::sweep(grid, pos, support * support, Collect<Dim>{got, skip});

    for (std::uint32_t i = 0; i < n; ++i) {
        if (i < skip) {
            CHECK(got[i].empty());
            continue;
        }
        std::vector<std::uint32_t> expected;
        for (std::uint32_t j = 0; j < n; ++j) {
            real r2 = 0;
            for (int d = 0; d < Dim; ++d) r2 += (pos[d][i] - pos[d][j]) * (pos[d][i] - pos[d][j]);
            if (r2 < support * support) expected.push_back(j);
        }
        std::vector<std::uint32_t> found;
        for (const Found& f : got[i]) {
            found.push_back(f.j);
            CHECK(f.rx == Approx(double(pos[0][i] - pos[0][f.j])).margin(1e-12));
        }
        std::sort(found.begin(), found.end());
        REQUIRE(found == expected);  // each pair exactly once, i itself included
    }
}

}  // namespace

TEST_CASE("sweep hands every row each pair within the support once (2D and 3D)", "[sweep]") {
    check_against_brute_force<2>(2000, 1);
    check_against_brute_force<3>(3000, 2);
}

TEST_CASE("sweep on cells sorted along x: the x windows keep every pair within the support", "[sweep]") {
    check_against_brute_force<2>(2000, 4, true);
    check_against_brute_force<3>(3000, 5, true);
    check_against_brute_force<2>(20000, 6, true);  // dense: many candidates outside the window
}

TEST_CASE("sweep visits the pairs of a row in the same order with any thread count", "[sweep]") {
    const std::size_t n = 20000;  // above the grid's threshold for a parallel sort
    const mdsl_test::SortedSquare cloud(n, 3, real(0.02));
    const int threads_before = mdsl::max_threads();
    auto run = [&](int threads) {
        mdsl::set_threads(threads);
        std::vector<std::vector<Found>> got(n);
        mdsl::sweep(cloud.grid, cloud.pointers(), real(0.02 * 0.02), Collect<2>{got, 0});
        std::vector<std::uint32_t> flat;
        for (const auto& row : got)
            for (const Found& f : row) flat.push_back(f.j);
        return flat;
    };
    const auto one = run(1);
    CHECK(run(2) == one);
    mdsl::set_threads(threads_before);
}

namespace {

// Rows of a "wall rows need fluid" sweep: particles with index below `n_fluid` (in cell order,
// flagged through `fluid`) are fluid. Records, per row, how many pairs it was handed and whether
// it was ended; with `dry_skip` the sweep may end the rows of dry cells without pairs.
template <bool DrySkip>
struct WallRows {
    static constexpr bool wall_rows_need_fluid = DrySkip;
    const std::vector<std::uint8_t>& fluid;
    std::vector<int>& pairs;
    std::vector<int>& ended;
    std::vector<double>& sums;
    bool is_fluid(std::uint32_t j) const { return fluid[j] != 0; }
    bool wants(std::uint32_t) const { return true; }
    double begin(std::uint32_t) const { return 0.0; }
    void pair(double& s, std::uint32_t i, std::uint32_t j, const std::array<real, 2>&, real r2) const {
        ++pairs[i];
        if (fluid[i] || fluid[j]) s += double(r2);  // wall rows: fluid neighbours only
    }
    void end(double s, std::uint32_t i) const {
        ++ended[i];
        sums[i] = s;
    }
};

}  // namespace

TEST_CASE("sweep ends the wall rows of dry cells unvisited, with the sums of a full sweep", "[sweep]") {
    // A fluid blob in the lower left corner of a box of wall particles: most wall cells see no
    // fluid within one cell.
    const real support = real(0.05);
    std::array<std::vector<real>, 2> x;
    std::vector<std::uint8_t> kind_in;
    for (int a = 0; a < 40; ++a)
        for (int b = 0; b < 40; ++b) {
            x[0].push_back(real(0.0125 + 0.025 * a));
            x[1].push_back(real(0.0125 + 0.025 * b));
            kind_in.push_back(a < 8 && b < 8 ? 1 : 0);
        }
    const std::size_t n = kind_in.size();
    mdsl::CellGrid<2> grid({real(0), real(0)}, {real(1), real(1)}, support);
    grid.build({x[0].data(), x[1].data()}, n);
    std::array<std::vector<real>, 2> s;
    std::vector<std::uint8_t> fluid;
    for (std::size_t k = 0; k < n; ++k) {
        for (int d = 0; d < 2; ++d) s[d].push_back(x[d][grid.order()[k]]);
        fluid.push_back(kind_in[grid.order()[k]]);
    }
    auto run = [&](auto rows_type, std::vector<int>& pairs, std::vector<int>& ended, std::vector<double>& sums) {
        using Rows = decltype(rows_type);
        pairs.assign(n, 0);
        ended.assign(n, 0);
        sums.assign(n, -1.0);
        mdsl::sweep(grid, {s[0].data(), s[1].data()}, support * support, Rows{fluid, pairs, ended, sums});
    };
    std::vector<int> pairs_full, ended_full, pairs_dry, ended_dry;
    std::vector<double> sums_full, sums_dry;
    run(WallRows<false>{fluid, pairs_full, ended_full, sums_full}, pairs_full, ended_full, sums_full);
    run(WallRows<true>{fluid, pairs_dry, ended_dry, sums_dry}, pairs_dry, ended_dry, sums_dry);
    std::size_t skipped = 0;
    for (std::size_t i = 0; i < n; ++i) {
        REQUIRE(ended_dry[i] == 1);           // every row ends, dry or not
        CHECK(sums_dry[i] == sums_full[i]);   // with the same sum, bit for bit
        if (fluid[i]) CHECK(pairs_dry[i] == pairs_full[i]);
        if (pairs_dry[i] == 0) {
            ++skipped;
            CHECK(sums_full[i] == 0.0);       // only rows with nothing to add are skipped
        }
    }
    CHECK(skipped > n / 2);  // most of the wall is dry
}
