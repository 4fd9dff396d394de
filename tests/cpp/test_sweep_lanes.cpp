// mdsl::sweep_lanes (the pair sweep in SIMD lanes, lanes.hpp) against mdsl::sweep: each row gets
// the same pairs (its count of lanes inside the support), with the same sums of r_ij, r^2 and a
// staged per-particle value, across periodic seams too; in double lanes to round-off, in float
// lanes (cell-relative positions) to float precision; and the result does not depend on the
// thread count.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "mdsl/lanes.hpp"
#include "mdsl/neighbour_grid.hpp"
#include "mdsl/sweep.hpp"
#include "sorted_cloud.hpp"
#include "test_support.hpp"

using mdsl::real;

namespace {

template <int Dim>
struct Sums {
    double count = 0, r2 = 0, q = 0;
    std::array<double, Dim> rij{};
};

// The same sums from either sweep: the number of pairs, sum r^2, sum q_j, sum r_ij.
template <int Dim, class V>
struct SumRows {
    using S = mdsl::lanes::scalar_t<V>;
    const std::vector<real>& q;         // a per-particle value, read per pair
    const std::vector<S>& q_staged;     // the same in the lanes' precision (the staged column)
    std::vector<Sums<Dim>>& out;
    std::uint32_t skip_below;

    static constexpr int columns = 1;
    bool wants(std::uint32_t i) const { return i >= skip_below; }
    const S* column(int) const { return q_staged.data(); }

    // Scalar interface.
    Sums<Dim> begin(std::uint32_t) const { return {}; }
    void pair(Sums<Dim>& s, std::uint32_t, std::uint32_t j, const std::array<real, Dim>& rij, real r2) const {
        s.count += 1;
        s.r2 += double(r2);
        s.q += double(q[j]);
        for (int d = 0; d < Dim; ++d) s.rij[d] += double(rij[d]);
    }
    void end(const Sums<Dim>& s, std::uint32_t i) const { out[i] = s; }

    // Lane interface.
    struct State {
        V count = 0, r2 = 0, q = 0;
        std::array<V, Dim> rij{};
    };
    State lane_begin(std::uint32_t) const { return State{}; }
    void lane_pair(State& s, const S* const* col, std::size_t k, const std::array<V, Dim>& rij, const V& r2,
                   const typename V::mask_type& in) const {
        using mdsl::lanes::select;
        s.count += select(in, V(1), V(0));
        s.r2 += select(in, r2, V(0));
        s.q += select(in, mdsl::lanes::load<V>(col[0], k), V(0));
        for (int d = 0; d < Dim; ++d) s.rij[d] += select(in, rij[d], V(0));
    }
    void lane_end(const State& s, std::uint32_t i) const {
        Sums<Dim> t;
        t.count = double(mdsl::lanes::sum(s.count));
        t.r2 = double(mdsl::lanes::sum(s.r2));
        t.q = double(mdsl::lanes::sum(s.q));
        for (int d = 0; d < Dim; ++d) t.rij[d] = double(mdsl::lanes::sum(s.rij[d]));
        out[i] = t;
    }
};

struct Cloud {
    std::size_t n;
    real support;
    std::array<bool, 3> periodic;
};

template <int Dim, class V>
void compare(const Cloud& c, std::uint32_t seed, double tol, bool exact_counts) {
    using S = mdsl::lanes::scalar_t<V>;
    std::mt19937 rng(seed);
    // Positions away from the origin, so that float lanes would lose digits without the
    // cell-relative coordinates.
    std::uniform_real_distribution<double> u(100.0, 101.0);
    std::array<std::vector<real>, Dim> x;
    for (std::size_t i = 0; i < c.n; ++i)
        for (int d = 0; d < Dim; ++d) x[d].push_back(real(u(rng)));
    std::array<real, Dim> lo, hi;
    std::array<bool, Dim> periodic;
    for (int d = 0; d < Dim; ++d) lo[d] = real(100), hi[d] = real(101), periodic[d] = c.periodic[d];
    mdsl::CellGrid<Dim> grid(lo, hi, c.support, periodic);
    grid.sort_cells_along_x(true);
    std::array<const real*, Dim> pos;
    for (int d = 0; d < Dim; ++d) pos[d] = x[d].data();
    grid.build(pos, c.n);
    std::array<std::vector<real>, Dim> sorted;
    for (int d = 0; d < Dim; ++d) {
        for (std::size_t k = 0; k < c.n; ++k) sorted[d].push_back(x[d][grid.order()[k]]);
        pos[d] = sorted[d].data();
    }
    std::vector<real> q(c.n);
    std::vector<S> q_staged(c.n);
    for (std::size_t i = 0; i < c.n; ++i) q[i] = real(std::sin(double(i))), q_staged[i] = S(q[i]);
    const std::uint32_t skip = std::uint32_t(c.n / 10);
    std::vector<Sums<Dim>> scalar(c.n), lanes(c.n);
    const real s2 = c.support * c.support;
    mdsl::sweep(grid, pos, s2, SumRows<Dim, V>{q, q_staged, scalar, skip});
    mdsl::sweep_lanes<Dim, V>(grid, pos, s2, SumRows<Dim, V>{q, q_staged, lanes, skip});

    std::size_t count_differs = 0;
    for (std::size_t i = 0; i < c.n; ++i) {
        if (i < skip) continue;
        const Sums<Dim>& a = scalar[i];
        const Sums<Dim>& b = lanes[i];
        REQUIRE(a.count >= 1);  // i itself
        if (a.count != b.count) {
            ++count_differs;  // a pair at the support's edge in float
            continue;
        }
        CHECK(b.r2 == Approx(a.r2).epsilon(tol).margin(tol * double(s2)));
        CHECK(b.q == Approx(a.q).epsilon(tol).margin(tol * a.count));
        for (int d = 0; d < Dim; ++d) CHECK(b.rij[d] == Approx(a.rij[d]).margin(tol * a.count * double(c.support)));
    }
    if (exact_counts) {
        CHECK(count_differs == 0);
    } else {
        CHECK(double(count_differs) <= 0.002 * double(c.n));
    }
}

}  // namespace

TEST_CASE("sweep_lanes in double lanes hands every row the scalar sweep's pairs, sums to round-off",
          "[sweep][lanes]") {
    using V = mdsl::lanes::vector<double>;
    // A float build's scalar sweep has float positions: the two agree to its precision there.
    const double tol = mdsl_test::real_is_float ? 2e-5 : 1e-12;
    const bool exact = !mdsl_test::real_is_float;
    compare<2, V>({3000, real(0.05), {false, false, false}}, 1, tol, exact);
    compare<3, V>({4000, real(0.12), {false, false, false}}, 2, tol, exact);
    compare<2, V>({3000, real(0.05), {true, false, false}}, 3, tol, exact);   // across a seam
    compare<3, V>({4000, real(0.12), {true, true, true}}, 4, tol, exact);
}

TEST_CASE("sweep_lanes in float lanes on cell-relative positions agrees to float precision",
          "[sweep][lanes]") {
    using V = mdsl::lanes::vector<float>;
    // At x ~ 100 a float position has 8e-6 of resolution, a tenth of the support: only
    // cell-relative coordinates keep r_ij to 1e-6 of the support.
    compare<2, V>({3000, real(0.05), {false, false, false}}, 5, 2e-5, false);
    compare<3, V>({4000, real(0.12), {false, true, false}}, 6, 2e-5, false);
}

TEST_CASE("sweep_lanes sums each row in the same order with any thread count", "[sweep][lanes]") {
    using V = mdsl::lanes::vector<float>;
    const std::size_t n = 20000;
    const mdsl_test::SortedSquare cloud(n, 7, real(0.02));
    std::vector<real> q(n);
    std::vector<float> qf(n);
    for (std::size_t i = 0; i < n; ++i) q[i] = real(std::cos(double(i))), qf[i] = float(q[i]);
    const int threads_before = mdsl::max_threads();
    auto run = [&](int threads) {
        mdsl::set_threads(threads);
        std::vector<Sums<2>> out(n);
        mdsl::sweep_lanes<2, V>(cloud.grid, cloud.pointers(), real(0.02 * 0.02), SumRows<2, V>{q, qf, out, 0});
        std::vector<double> flat;
        for (const auto& r : out) flat.insert(flat.end(), {r.count, r.r2, r.q, r.rij[0], r.rij[1]});
        return flat;
    };
    const auto one = run(1);
    CHECK(run(2) == one);
    mdsl::set_threads(threads_before);
}
