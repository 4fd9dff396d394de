// CellGrid against O(N^2) brute force (as nanoflann's L2_vs_bruteforce): every pair closer than
// the cell size must be found through neighbour_ranges exactly once, including points on cell
// edges, outside the grid and NaN; the sort must be a stable counting sort whatever the thread
// count.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "mdsl/neighbour_grid.hpp"
#include "mdsl/particles.hpp"
#include "test_support.hpp"

using mdsl::real;

namespace {

template <int Dim>
struct Cloud {
    std::array<std::vector<real>, Dim> x;
    std::size_t size() const { return x[0].size(); }
    void push(const std::array<double, Dim>& p) {
        for (int d = 0; d < Dim; ++d) x[d].push_back(static_cast<real>(p[d]));
    }
    std::array<const real*, Dim> ptrs() const {
        std::array<const real*, Dim> p;
        for (int d = 0; d < Dim; ++d) p[d] = x[d].data();
        return p;
    }
    // Distance in double from the stored values, shared by brute force and grid so that both
    // decide "closer than the support" identically.
    double dist2(std::size_t i, std::size_t j) const {
        double s = 0;
        for (int d = 0; d < Dim; ++d) {
            const double u = double(x[d][i]) - double(x[d][j]);
            s += u * u;
        }
        return s;
    }
    bool inside(std::size_t i, const std::array<real, Dim>& lo, const std::array<real, Dim>& hi) const {
        for (int d = 0; d < Dim; ++d)
            if (!(x[d][i] >= lo[d] && x[d][i] < hi[d])) return false;
        return true;
    }
};

// Random points over the grid box grown by 10 % on each side (so some are outside), points
// exactly on cell faces (including lo, and hi, which is outside), and a NaN point.
template <int Dim>
Cloud<Dim> make_cloud(std::size_t n, const std::array<real, Dim>& lo, const std::array<real, Dim>& hi,
                      const mdsl::CellGrid<Dim>& grid, unsigned seed) {
    std::mt19937_64 rng(seed);
    Cloud<Dim> c;
    std::array<std::uniform_real_distribution<double>, Dim> u;
    for (int d = 0; d < Dim; ++d) {
        const double ext = double(hi[d]) - double(lo[d]);
        u[d] = std::uniform_real_distribution<double>(double(lo[d]) - 0.1 * ext, double(hi[d]) + 0.1 * ext);
    }
    for (std::size_t i = 0; i < n; ++i) {
        std::array<double, Dim> p;
        for (int d = 0; d < Dim; ++d) p[d] = u[d](rng);
        c.push(p);
    }
    const auto dims = grid.dims();
    for (std::size_t i = 0; i < n / 10; ++i) {
        std::array<double, Dim> p;
        for (int d = 0; d < Dim; ++d) p[d] = u[d](rng);
        const int axis = int(rng() % Dim);
        const int face = int(rng() % std::uint64_t(dims[axis] + 1));  // face dims[axis] is hi
        p[axis] = double(lo[axis]) + face * ((double(hi[axis]) - double(lo[axis])) / dims[axis]);
        c.push(p);
    }
    std::array<double, Dim> nan_point;
    nan_point.fill(0.5 * (double(lo[0]) + double(hi[0])));
    nan_point[Dim - 1] = std::numeric_limits<double>::quiet_NaN();
    c.push(nan_point);
    return c;
}

using Pair = std::pair<std::uint32_t, std::uint32_t>;

template <int Dim>
std::vector<Pair> brute_force_pairs(const Cloud<Dim>& c, double radius, const std::array<real, Dim>& lo,
                                    const std::array<real, Dim>& hi) {
    std::vector<std::uint32_t> in;
    for (std::size_t i = 0; i < c.size(); ++i)
        if (c.inside(i, lo, hi)) in.push_back(std::uint32_t(i));
    std::vector<Pair> pairs;
    for (const std::uint32_t i : in)
        for (const std::uint32_t j : in)
            if (c.dist2(i, j) < radius * radius) pairs.emplace_back(i, j);
    std::sort(pairs.begin(), pairs.end());
    return pairs;
}

// Walks the grid as a solver would: for each cell, each of its particles against the ranges of
// the neighbouring cells. Checks the ranges and the sort on the way.
template <int Dim>
std::vector<Pair> grid_pairs(const Cloud<Dim>& c, const mdsl::CellGrid<Dim>& grid, double radius,
                             const std::array<real, Dim>& lo, const std::array<real, Dim>& hi) {
    const auto& order = grid.order();
    const std::size_t n_in = grid.n_inside();
    std::vector<Pair> pairs;
    const auto dims = grid.dims();
    for (std::size_t cell = 0; cell < grid.n_cells(); ++cell) {
        REQUIRE(grid.cell_begin(cell) <= grid.cell_end(cell));
        const auto ranges = grid.neighbour_ranges(cell);
        REQUIRE(ranges.count <= int(ranges.bounds.size() / 2));
        for (int r = 0; r < ranges.count; ++r) {
            REQUIRE(ranges.bounds[2 * r] < ranges.bounds[2 * r + 1]);  // empty rows are left out
            REQUIRE(ranges.bounds[2 * r + 1] <= n_in);                 // outside points never listed
            if (r > 0) REQUIRE(ranges.bounds[2 * r - 1] <= ranges.bounds[2 * r]);  // disjoint, ascending
        }
        // The cell's own particles: geometrically in the cell, in input order (stable sort).
        std::array<int, Dim> idx;
        std::size_t rest = cell;
        for (int d = 0; d < Dim; ++d) {
            idx[d] = int(rest % std::size_t(dims[d]));
            rest /= std::size_t(dims[d]);
        }
        for (std::uint32_t k = grid.cell_begin(cell); k < grid.cell_end(cell); ++k) {
            const std::uint32_t i = order[k];
            if (k > grid.cell_begin(cell)) REQUIRE(order[k - 1] < i);
            std::array<real, Dim> p;
            for (int d = 0; d < Dim; ++d) {
                p[d] = c.x[d][i];
                const double side = (double(hi[d]) - double(lo[d])) / dims[d];
                // Cell assignment rounds (x - lo)/side: an error of a few ulps of the coordinates.
                const double slack =
                    8 * double(std::numeric_limits<real>::epsilon()) * (std::abs(double(lo[d])) + std::abs(double(hi[d])));
                REQUIRE(double(p[d]) >= double(lo[d]) + idx[d] * side - slack);
                REQUIRE(double(p[d]) <= double(lo[d]) + (idx[d] + 1) * side + slack);
            }
            REQUIRE(grid.cell_of(p) == cell);
            for (int r = 0; r < ranges.count; ++r)
                for (std::uint32_t q = ranges.bounds[2 * r]; q < ranges.bounds[2 * r + 1]; ++q) {
                    const std::uint32_t j = order[q];
                    if (c.dist2(i, j) < radius * radius) pairs.emplace_back(i, j);
                }
        }
    }
    // Outside bin: after every cell, stable too.
    REQUIRE(grid.cell_begin(grid.n_cells()) == n_in);
    REQUIRE(grid.cell_end(grid.n_cells()) == c.size());
    for (std::size_t k = n_in; k < c.size(); ++k) {
        REQUIRE_FALSE(c.inside(order[k], lo, hi));
        if (k > n_in) REQUIRE(order[k - 1] < order[k]);
    }
    std::sort(pairs.begin(), pairs.end());  // a pair found twice would survive as a duplicate
    return pairs;
}

template <int Dim>
void check_against_brute_force(const std::array<real, Dim>& lo, const std::array<real, Dim>& hi, real cell,
                               std::size_t n, unsigned seed) {
    mdsl::CellGrid<Dim> grid(lo, hi, cell);
    const Cloud<Dim> c = make_cloud<Dim>(n, lo, hi, grid, seed);
    grid.build(c.ptrs(), c.size());

    // order() is a permutation.
    std::vector<std::uint32_t> sorted = grid.order();
    std::sort(sorted.begin(), sorted.end());
    for (std::size_t k = 0; k < sorted.size(); ++k) REQUIRE(sorted[k] == k);

    std::size_t inside = 0;
    for (std::size_t i = 0; i < c.size(); ++i) inside += c.inside(i, lo, hi);
    REQUIRE(grid.n_inside() == inside);
    REQUIRE(inside < c.size());  // the test really has points outside

    const double radius = double(cell);
    const auto expected = brute_force_pairs<Dim>(c, radius, lo, hi);
    const auto found = grid_pairs<Dim>(c, grid, radius, lo, hi);
    REQUIRE(expected.size() > 10 * inside);  // a meaningful number of neighbours per point
    CHECK(found.size() == expected.size());
    CHECK(found == expected);
}

}  // namespace

TEST_CASE("CellGrid geometry", "[grid]") {
    const mdsl::CellGrid<2> g({real(0), real(0)}, {real(1), real(0.5)}, real(0.3));
    CHECK(g.dims() == std::array<int, 2>{3, 1});  // floor(1/0.3) = 3, floor(0.5/0.3) = 1
    CHECK(g.n_cells() == 3);
    CHECK(g.cell_size() == real(0.3));
    CHECK(g.cell_of({real(0.5), real(0.25)}) == 1);
    CHECK(g.cell_of({real(1.0), real(0.25)}) == g.n_cells());  // hi is outside: [lo, hi)
    CHECK(g.cell_of({real(0.0), real(0.0)}) == 0);
    CHECK(g.cell_of({real(-1e-9), real(0.1)}) == g.n_cells());
    CHECK_THROWS_AS(mdsl::CellGrid<2>({real(0), real(0)}, {real(1), real(0)}, real(0.1)), std::invalid_argument);
    CHECK_THROWS_AS(mdsl::CellGrid<2>({real(0), real(0)}, {real(1), real(1)}, real(0)), std::invalid_argument);
    CHECK_THROWS_AS(mdsl::CellGrid<3>({real(0), real(0), real(0)}, {real(1), real(1), real(1)}, real(1e-4)),
                    std::invalid_argument);  // 1e12 cells
    // Points just below hi, where (x - lo)/side can round up to the cell count, still land in
    // the last cell (of many random grids, some hit that rounding).
    std::mt19937 rng(12);
    std::uniform_real_distribution<double> u(0.1, 10);
    for (int k = 0; k < 2000; ++k) {
        const real lo = real(u(rng) - 5), hi = real(double(lo) + u(rng)), cell = real(double(hi - lo) / u(rng));
        // One cell along y, so the expected cell is the last one along x.
        const mdsl::CellGrid<2> edge({lo, real(0)}, {hi, real(0.5) * cell}, cell);
        REQUIRE(edge.dims()[1] == 1);
        REQUIRE(edge.cell_of({std::nextafter(hi, lo), real(0)}) == std::size_t(edge.dims()[0] - 1));
    }
    // Before the first build the grid is empty, not undefined.
    CHECK(g.n_inside() == 0);
    CHECK(g.neighbour_ranges(1).count == 0);
}

TEST_CASE("CellGrid 2D finds every pair exactly once (random, edges, outside, NaN)", "[grid]") {
    // Cell sides larger than the cell size (floor) on both axes.
    check_against_brute_force<2>({real(-0.3), real(0.1)}, {real(1.7), real(0.9)}, real(0.07), 3000, 1);
    // Binary-exact grid: cells exactly the cell size, face points exactly on cell faces.
    check_against_brute_force<2>({real(0), real(0)}, {real(1), real(1)}, real(0.125), 2000, 2);
    // One cell along an axis (the domain thinner than a cell).
    check_against_brute_force<2>({real(0), real(0)}, {real(1), real(0.05)}, real(0.1), 1500, 3);
}

TEST_CASE("CellGrid 3D finds every pair exactly once (random, edges, outside, NaN)", "[grid]") {
    check_against_brute_force<3>({real(-0.5), real(0), real(0.2)}, {real(0.5), real(0.6), real(0.9)}, real(0.11),
                                 3000, 4);
    check_against_brute_force<3>({real(0), real(0), real(0)}, {real(1), real(0.5), real(0.5)}, real(0.125), 2500, 5);
}

TEST_CASE("CellGrid parallel sort equals the serial one and the brute force", "[grid]") {
    mdsl_test::ThreadsGuard restore;
    // 20000 points take the per-thread histogram path whenever more than one thread is allowed;
    // 3 threads give blocks that do not divide the point count evenly.
    const std::array<real, 2> lo{real(0), real(0)}, hi{real(2), real(1)};
    mdsl::set_threads(1);
    mdsl::CellGrid<2> serial(lo, hi, real(0.02));
    const Cloud<2> c = make_cloud<2>(20000, lo, hi, serial, 6);
    serial.build(c.ptrs(), c.size());
    for (const int threads : {2, 3, 7}) {
        mdsl::set_threads(threads);
        mdsl::CellGrid<2> parallel(lo, hi, real(0.02));
        parallel.build(c.ptrs(), c.size());
        CHECK(parallel.order() == serial.order());
        CHECK(parallel.n_inside() == serial.n_inside());
        for (std::size_t cell = 0; cell <= serial.n_cells(); ++cell) {
            REQUIRE(parallel.cell_begin(cell) == serial.cell_begin(cell));
            REQUIRE(parallel.cell_end(cell) == serial.cell_end(cell));
        }
    }
    mdsl::set_threads(3);
    mdsl::CellGrid<2> grid(lo, hi, real(0.02));
    grid.build(c.ptrs(), c.size());
    CHECK(grid_pairs<2>(c, grid, 0.02, lo, hi) == brute_force_pairs<2>(c, 0.02, lo, hi));
}

TEST_CASE("CellGrid reuses its buffers between builds", "[grid]") {
    const std::array<real, 3> lo{real(0), real(0), real(0)}, hi{real(1), real(1), real(1)};
    mdsl::CellGrid<3> grid(lo, hi, real(0.1));
    Cloud<3> c = make_cloud<3>(5000, lo, hi, grid, 7);
    grid.build(c.ptrs(), c.size());
    const std::uint32_t* first = grid.order().data();
    for (auto& v : c.x[0]) v = real(1) - v;  // particles moved, same count
    grid.build(c.ptrs(), c.size());
    CHECK(grid.order().data() == first);
    // The rebuilt grid is still correct.
    CHECK(grid_pairs<3>(c, grid, 0.1, lo, hi) == brute_force_pairs<3>(c, 0.1, lo, hi));
}

TEST_CASE("apply_permutation reorders and optionally truncates", "[grid]") {
    const std::vector<std::uint32_t> order{2, 0, 3, 1};
    std::vector<double> v{10, 11, 12, 13}, scratch;
    mdsl::apply_permutation(v, order, scratch);
    CHECK(v == std::vector<double>{12, 10, 13, 11});
    std::vector<int> w{10, 11, 12, 13}, scratch_w;
    mdsl::apply_permutation(w, order, scratch_w, 2);  // keep the first two sorted places
    CHECK(w == std::vector<int>{12, 10});
    // The buffers are swapped, not reallocated: the old storage becomes the next scratch.
    std::vector<double> a{1, 2, 3, 4}, s(4);
    const double* storage_a = a.data();
    const double* storage_s = s.data();
    mdsl::apply_permutation(a, order, s);
    CHECK(a.data() == storage_s);
    CHECK(s.data() == storage_a);
}

TEST_CASE("Particles::reorder carries the rates only when asked, and drops the removed", "[grid]") {
    mdsl::Particles<2> ps;
    for (int k = 0; k < 4; ++k) ps.add(mdsl::Vec<2>{mdsl::real(k), 0}, mdsl::Kind::fluid, 1000);
    ps.resize_fields(2);
    for (std::size_t k = 0; k < 4; ++k) {
        ps.acc[0][k] = mdsl::real(10 + k);
        ps.drho[k] = mdsl::real(20 + k);
    }
    const std::vector<std::uint32_t> order{3, 1, 0, 2};
    ps.reorder(order, 4, /*keep_rates=*/true);  // after a shift: the rates follow the particles
    CHECK(ps.id == std::vector<std::uint32_t>{3, 1, 0, 2});
    CHECK(ps.acc[0] == std::vector<mdsl::real>{13, 11, 10, 12});
    CHECK(ps.drho == std::vector<mdsl::real>{23, 21, 20, 22});
    ps.reorder(order, 3, true);  // one particle left the domain: every array has 3 places
    CHECK(ps.id == std::vector<std::uint32_t>{2, 1, 3});
    CHECK(ps.acc[0] == std::vector<mdsl::real>{12, 11, 13});
    CHECK(ps.drho == std::vector<mdsl::real>{22, 21, 23});
    CHECK((ps.pressure.size() == 3 && ps.fields[1].size() == 3 && ps.approach.size() == 3));
    CHECK(ps.field_pointers()[1] == ps.fields[1].data());
    ps.reorder(std::vector<std::uint32_t>{0, 1}, 2);  // the sorts inside a step: rates recomputed
    CHECK(ps.acc[0] == std::vector<mdsl::real>{0, 0});
    CHECK(ps.drho.size() == 2);
}

TEST_CASE("CellGrid sorted along x: each cell's points by x, ties by input index, on any thread count", "[grid]") {
    const std::size_t n = 30000;  // above the threshold of the parallel sort
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::array<std::vector<real>, 2> x;
    for (std::size_t i = 0; i < n; ++i)
        for (int d = 0; d < 2; ++d) x[d].push_back(real(std::round(u(rng) * 400) / 400));  // many ties
    mdsl::CellGrid<2> plain({real(0), real(0)}, {real(1), real(1)}, real(0.05));
    mdsl::CellGrid<2> sorted = plain;
    sorted.sort_cells_along_x(true);
    const int threads_before = mdsl::max_threads();
    std::vector<std::uint32_t> first;
    for (int threads : {1, 2}) {
        mdsl::set_threads(threads);
        plain.build({x[0].data(), x[1].data()}, n);
        sorted.build({x[0].data(), x[1].data()}, n);
        for (std::size_t c = 0; c <= sorted.n_cells(); ++c) {
            REQUIRE(sorted.cell_begin(c) == plain.cell_begin(c));  // the same cells, only reordered
            std::vector<std::uint32_t> expect(plain.order().begin() + plain.cell_begin(c),
                                              plain.order().begin() + plain.cell_end(c));
            if (c < sorted.n_cells())
                std::stable_sort(expect.begin(), expect.end(),
                                 [&](std::uint32_t a, std::uint32_t b) { return x[0][a] < x[0][b]; });
            const std::vector<std::uint32_t> got(sorted.order().begin() + sorted.cell_begin(c),
                                                 sorted.order().begin() + sorted.cell_end(c));
            REQUIRE(got == expect);
        }
        if (first.empty())
            first = sorted.order();
        else
            CHECK(sorted.order() == first);
    }
    mdsl::set_threads(threads_before);
}
