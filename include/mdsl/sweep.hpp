// One sweep over the neighbour pairs of a cell grid: the loop nest every pair computation of a
// solver shares, in one place (the rates, the density models' gradients, the wall balance at the
// start).
//
// The grid keeps the particles in cell order, so the 3^Dim cells around a cell are 3^(Dim-1)
// contiguous index ranges (neighbour_grid.hpp). For every particle i that `rows.wants(i)`, the
// sweep calls
//     auto s = rows.begin(i);
//     rows.pair(s, i, j, rij, r2);   for every j (i itself included) with |r_i - r_j|^2 < support2
//     rows.end(s, i);
// Each row gathers into its own state `s` and writes only particle i, so the sweep runs in
// parallel over cells without atomics; j is visited in a fixed order, so the sums (and the run)
// do not depend on the number of threads. `rows` is shared by the threads: its methods are const.
// On a grid with periodic axes, rij is to the nearest periodic image of j (neighbour_grid.hpp).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "mdsl/config.hpp"
#include "mdsl/neighbour_grid.hpp"

namespace mdsl {

namespace detail {

// Rows whose wall rows take terms from fluid neighbours only say so with
// `static constexpr bool wall_rows_need_fluid = true` and tell fluid from wall with
// `bool is_fluid(std::uint32_t j) const`.
template <class Rows, class = void>
struct wall_rows_need_fluid : std::false_type {};
template <class Rows>
struct wall_rows_need_fluid<Rows, std::void_t<decltype(Rows::wall_rows_need_fluid)>>
    : std::bool_constant<Rows::wall_rows_need_fluid> {};

// The first row of the sweep in [begin, end), or end where the cell has none.
template <class Rows>
std::uint32_t first_row(std::uint32_t begin, std::uint32_t end, const Rows& rows) {
    std::uint32_t first = begin;
    while (first < end && !rows.wants(first)) ++first;
    return first;
}

// A dry cell (no fluid in it or in the cells around it) of rows whose wall rows need fluid: its
// rows all end with their empty sums, and the sweep ends them unvisited. In a closed 3D box at
// coarse spacing most wall cells are dry. Returns whether it ended them.
template <class Ranges, class Rows>
bool end_dry_rows(const Ranges& ranges, std::uint32_t first, std::uint32_t end, const Rows& rows) {
    if constexpr (wall_rows_need_fluid<Rows>::value) {
        for (int r = 0; r < ranges.count; ++r)
            for (std::uint32_t j = ranges.bounds[2 * r]; j < ranges.bounds[2 * r + 1]; ++j)
                if (rows.is_fluid(j)) return false;
        for (std::uint32_t i = first; i < end; ++i)
            if (rows.wants(i)) rows.end(rows.begin(i), i);
        return true;
    } else {
        (void)ranges, (void)first, (void)end, (void)rows;
        return false;
    }
}

// What a sweep does with one cell: its rows from `first` to `end` and its neighbour ranges, or
// false where the cell has no row of the sweep or its rows were ended dry.
template <int Dim, class Rows>
bool open_cell(const CellGrid<Dim>& grid, std::size_t cell, const Rows& rows, std::uint32_t& first,
               std::uint32_t& end, typename CellGrid<Dim>::Ranges& ranges) {
    const std::uint32_t begin = grid.cell_begin(cell);
    end = grid.cell_end(cell);
    if (begin == end) return false;
    // A cell none of whose particles is a row of this sweep (wall cells in the force sweep) is
    // passed over before its neighbours are looked up.
    first = first_row(begin, end, rows);
    if (first == end) return false;
    ranges = grid.neighbour_ranges(cell);
    // A dry cell holds only wall rows whose pairs all add nothing (end_dry_rows).
    return !end_dry_rows(ranges, first, end, rows);
}

}  // namespace detail

template <int Dim, class Rows>
void sweep(const CellGrid<Dim>& grid, const std::array<const real*, std::size_t(Dim)>& pos, real support2,
           const Rows& rows) {
    const std::int64_t n_cells = static_cast<std::int64_t>(grid.n_cells());
    MDSL_OMP_PARALLEL_FOR_DYNAMIC
    for (std::int64_t cell = 0; cell < n_cells; ++cell) {
        std::uint32_t first, end;
        typename CellGrid<Dim>::Ranges ranges;
        if (!detail::open_cell(grid, std::size_t(cell), rows, first, end, ranges)) continue;
        // On a grid sorted along x within its cells (CellGrid::sort_cells_along_x) each range is
        // sorted by x and so are the rows of the cell: each row then looks only at the window
        // x_i - s < x_j < x_i + s of each range (s the support radius, widened by a relative 1e-6
        // so that rounding never leaves out a pair the distance test would keep), two pointers
        // per range that only move forward from row to row. In 2D that is 2/3 of the candidates
        // of the 3 x 3 cells, in 3D 2/3 of the 3 x 3 x 3.
        const bool narrow = grid.x_sorted();
        std::array<std::uint32_t, CellGrid<Dim>::Ranges::max_count> lo{}, hi{};
        std::array<real, CellGrid<Dim>::Ranges::max_count> x_of_range{};  // 0, or the shift along x
        for (int r = 0; r < ranges.count; ++r) {
            lo[std::size_t(r)] = hi[std::size_t(r)] = ranges.bounds[2 * r];
            x_of_range[std::size_t(r)] = ranges.shifted[r] ? ranges.shift[r][0] : real(0);
        }
        const real reach = narrow ? std::sqrt(support2) * real(1.000001) : real(0);
        const real* const x0 = pos[0];
        for (std::uint32_t i = first; i < end; ++i) {
            if (!rows.wants(i)) continue;
            auto state = rows.begin(i);
            std::array<real, Dim> xi;
            for (int d = 0; d < Dim; ++d) xi[d] = pos[d][i];
            if (narrow) {
                for (int r = 0; r < ranges.count; ++r) {
                    const std::size_t k = std::size_t(r);
                    const std::uint32_t je = ranges.bounds[2 * r + 1];
                    const real x = xi[0] - x_of_range[k];
                    const real a = x - reach, b = x + reach;
                    while (lo[k] < je && x0[lo[k]] <= a) ++lo[k];
                    if (hi[k] < lo[k]) hi[k] = lo[k];
                    while (hi[k] < je && x0[hi[k]] < b) ++hi[k];
                }
            }
            // r_ij = x - r_j over [jb, je): x = r_i, or r_i - shift for a range across a periodic
            // seam (its points seen as r_j + shift, the nearest image).
            auto visit = [&](const std::array<real, Dim>& x, std::uint32_t jb, std::uint32_t je) {
                for (std::uint32_t j = jb; j < je; ++j) {
                    std::array<real, Dim> rij;
                    real r2 = 0;
                    for (int d = 0; d < Dim; ++d) {
                        rij[d] = x[d] - pos[d][j];
                        r2 += rij[d] * rij[d];
                    }
                    if (r2 >= support2) continue;
                    rows.pair(state, i, j, rij, r2);
                }
            };
            for (int r = 0; r < ranges.count; ++r) {
                const std::uint32_t jb = narrow ? lo[std::size_t(r)] : ranges.bounds[2 * r];
                const std::uint32_t je = narrow ? hi[std::size_t(r)] : ranges.bounds[2 * r + 1];
                if (!ranges.shifted[r]) {
                    visit(xi, jb, je);
                } else {
                    std::array<real, Dim> xs;
                    for (int d = 0; d < Dim; ++d) xs[d] = xi[d] - ranges.shift[r][d];
                    visit(xs, jb, je);
                }
            }
            rows.end(state, i);
        }
    }
}

// The neighbours of a point x that need not be a particle (a wall particle's mirror image in the
// fluid, for the modified dynamic boundary condition): calls f(j, r_xj, r2) for every particle j
// with |x - r_j|^2 < support2, r_xj = x - r_j, in the grid's fixed order. A point outside the
// grid has no neighbours. Along a periodic axis x is wrapped into the grid first, and r_xj is
// to the nearest image of r_j.
template <int Dim, class F>
void for_each_neighbour_of_point(const CellGrid<Dim>& grid, const std::array<const real*, std::size_t(Dim)>& pos,
                                 const std::array<real, std::size_t(Dim)>& x_in, real support2, F&& f) {
    std::array<real, std::size_t(Dim)> x = x_in;
    if (grid.any_periodic())
        for (int d = 0; d < Dim; ++d)
            if (grid.periodic()[d]) x[d] = grid.wrap(d, x[d]);
    const std::size_t cell = grid.cell_of(x);
    if (cell >= grid.n_cells()) return;
    const auto ranges = grid.neighbour_ranges(cell);
    for (int r = 0; r < ranges.count; ++r) {
        std::array<real, Dim> xs = x;
        if (ranges.shifted[r])
            for (int d = 0; d < Dim; ++d) xs[d] = x[d] - ranges.shift[r][d];
        for (std::uint32_t j = ranges.bounds[2 * r]; j < ranges.bounds[2 * r + 1]; ++j) {
            std::array<real, Dim> rxj;
            real r2 = 0;
            for (int d = 0; d < Dim; ++d) {
                rxj[d] = xs[d] - pos[d][j];
                r2 += rxj[d] * rxj[d];
            }
            if (r2 >= support2) continue;
            f(j, rxj, r2);
        }
    }
}

}  // namespace mdsl
