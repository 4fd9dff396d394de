// The pair sweep in SIMD lanes: the same pairs as mdsl::sweep (sweep.hpp), W at a time.
//
// For each cell the sweep stages its candidates once: every particle of the 3^Dim cells around
// it, copied into a per-thread buffer of columns (structure of arrays) in the lane type's
// precision, positions relative to the cell's first row (DualSPHysics' cell-relative positions:
// a float keeps its 7 digits across the 3 cells, not across the domain), padded to a whole number
// of lane vectors with copies of the last candidate placed 8 supports away. Every row of the cell then runs one unmasked loop
// over the buffer, W candidates per step; a lane whose candidate lies outside the support (or a
// padding copy) is switched off by the mask `in`, which the rows turn into F = W = L = mu = 0:
// every pair term of a model that runs in lanes carries one of them as a factor (its registry
// entry says `lanes`). A vector with no candidate inside the support is skipped.
//
// The rows' interface (beside wants/is_fluid as for sweep()):
//   static constexpr int columns;                          staged values per candidate
//   const S* column(int c) const;                          column c of every particle (in S)
//   State lane_begin(std::uint32_t i) const;
//   void lane_pair(State&, const S* const* col, std::size_t k,
//                  const std::array<V, Dim>& rij, const V& r2, const mask& in) const;
//   void lane_end(const State&, std::uint32_t i) const;     sums the lanes, writes row i
// A row sums its candidates in a fixed order, so the result does not depend on the thread count;
// it differs from the scalar sweep's by the order of the sums (round-off) and, in float lanes, by
// the precision of the pair arithmetic (bench/precision.py measures both).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <experimental/simd>
#include <vector>

#include "mdsl/config.hpp"
#include "mdsl/lane_math.hpp"
#include "mdsl/neighbour_grid.hpp"
#include "mdsl/sweep.hpp"

namespace mdsl {
namespace lanes {

namespace stdx = std::experimental;

// The lane vector of S this machine's widest registers hold (16 floats or 8 doubles with AVX-512).
template <class S>
using vector = stdx::native_simd<S>;

template <class S, class Abi>
struct ops<stdx::simd<S, Abi>> {
    using V = stdx::simd<S, Abi>;
    MDSL_INLINE static V select(const typename V::mask_type& m, const V& a, const V& b) {
        V out = b;
        stdx::where(m, out) = a;
        return out;
    }
    MDSL_INLINE static V sqrt(const V& x) { return stdx::sqrt(x); }
    MDSL_INLINE static V abs(const V& x) { return stdx::abs(x); }
    MDSL_INLINE static V max(const V& a, const V& b) { return stdx::max(a, b); }
    MDSL_INLINE static S sum(const V& x) { return stdx::reduce(x); }
    MDSL_INLINE static S hmax(const V& x) { return stdx::hmax(x); }
};

// A load of W staged values from slot k (a multiple of W) of a column.
template <class V>
MDSL_INLINE V load(const scalar_t<V>* column, std::size_t k) {
    return V(column + k, stdx::element_aligned);
}

}  // namespace lanes

namespace detail {

// One row of the SIMD sweep: row i (at xi, relative to its cell's origin) against the `padded`
// staged candidates. Everything it calls is inlined (GCC otherwise leaves the models' terms and
// even the broadcasts as calls that pass vectors through memory).
template <int Dim, class V, class Rows>
MDSL_FLATTEN void lane_row(const Rows& rows, std::uint32_t i, const std::array<lanes::scalar_t<V>, std::size_t(Dim)>& xi_s,
                           const lanes::scalar_t<V>* const* col, std::size_t padded, const V& support2) {
    constexpr std::size_t width = V::size();
    std::array<V, std::size_t(Dim)> xi;
    for (int d = 0; d < Dim; ++d) xi[d] = V(xi_s[d]);
    auto state = rows.lane_begin(i);
    for (std::size_t kb = 0; kb < padded; kb += width) {
        std::array<V, std::size_t(Dim)> rij;
        V r2 = 0;
        for (int d = 0; d < Dim; ++d) {
            rij[d] = xi[d] - lanes::load<V>(col[d], kb);
            r2 += rij[d] * rij[d];
        }
        const auto in = r2 < support2;
        if (lanes::stdx::none_of(in)) continue;
        rows.lane_pair(state, col + Dim, kb, rij, r2, in);
    }
    rows.lane_end(state, i);
}

}  // namespace detail

template <int Dim, class V, class Rows>
void sweep_lanes(const CellGrid<Dim>& grid, const std::array<const real*, std::size_t(Dim)>& pos, real support2,
                 const Rows& rows) {
    using S = lanes::scalar_t<V>;
    constexpr std::size_t width = V::size();
    constexpr int columns = Dim + Rows::columns;
    // Where padding copies are put: 8 supports from the cell, outside every row's support but
    // near enough that every term stays finite in S (a term is masked by a zero factor, and
    // 0 * inf would not be 0).
    const S far = S(8 * std::sqrt(support2));
    const std::int64_t n_cells = static_cast<std::int64_t>(grid.n_cells());
    const V support2_v = V(S(support2));
    MDSL_OMP_PARALLEL
    {
        std::vector<S> buffer;  // this thread's staged candidates, `columns` columns of `capacity`
        std::size_t capacity = 0;
        std::array<S*, std::size_t(columns)> col{};
        MDSL_OMP_FOR_DYNAMIC
        for (std::int64_t cell = 0; cell < n_cells; ++cell) {
            std::uint32_t first, end;
            typename CellGrid<Dim>::Ranges ranges;
            if (!detail::open_cell(grid, std::size_t(cell), rows, first, end, ranges)) continue;

            std::size_t n = 0;
            for (int r = 0; r < ranges.count; ++r) n += ranges.bounds[2 * r + 1] - ranges.bounds[2 * r];
            const std::size_t padded = (n + width - 1) / width * width;
            if (padded > capacity) {
                capacity = 2 * padded;
                buffer.assign(std::size_t(columns) * capacity, S(0));
                for (int c = 0; c < columns; ++c) col[std::size_t(c)] = buffer.data() + std::size_t(c) * capacity;
            }
            std::array<real, std::size_t(Dim)> origin;
            for (int d = 0; d < Dim; ++d) origin[d] = pos[d][first];
            // Stage: r_j (its periodic image r_j + shift across a seam) - origin, and the rows'
            // columns, each range a contiguous run of particles.
            std::size_t k = 0;
            for (int r = 0; r < ranges.count; ++r) {
                const std::uint32_t jb = ranges.bounds[2 * r], count = ranges.bounds[2 * r + 1] - jb;
                for (int d = 0; d < Dim; ++d) {
                    const real base = ranges.shifted[r] ? origin[d] - ranges.shift[r][d] : origin[d];
                    const real* MDSL_RESTRICT from = pos[d] + jb;
                    S* MDSL_RESTRICT to = col[std::size_t(d)] + k;
                    for (std::uint32_t t = 0; t < count; ++t) to[t] = S(from[t] - base);
                }
                for (int c = 0; c < Rows::columns; ++c)
                    std::copy_n(rows.column(c) + jb, count, col[std::size_t(Dim + c)] + k);
                k += count;
            }
            for (; k < padded; ++k) {
                for (int c = 0; c < columns; ++c) col[std::size_t(c)][k] = col[std::size_t(c)][n - 1];
                for (int d = 0; d < Dim; ++d) col[std::size_t(d)][k] = far;
            }

            for (std::uint32_t i = first; i < end; ++i) {
                if (!rows.wants(i)) continue;
                std::array<S, std::size_t(Dim)> xi;
                for (int d = 0; d < Dim; ++d) xi[d] = S(pos[d][i] - origin[d]);
                detail::lane_row<Dim, V>(rows, i, xi, col.data(), padded, support2_v);
            }
        }
    }
}

}  // namespace mdsl
