// Uniform cell grid for fixed-radius neighbour search, rebuilt from scratch every step.
//
// Particles are sorted by cell with a stable counting sort (O(N + cells)). After the caller
// reorders its arrays with `order()`, the particles of one cell are contiguous and so are those of
// one row of cells (cells are numbered x-fastest), so the 3^Dim cells around a cell are only
// 3^(Dim-1) contiguous index ranges; the pair loop streams through memory instead of chasing
// per-particle neighbour lists. This is the layout of DualSPHysics' cell-sorted CPU search
// (Dominguez et al., "Neighbour lists in smoothed particle hydrodynamics", Int. J. Numer. Meth.
// Fluids 67 (2011) 2026-2042); no neighbour list is stored, so memory stays O(N + cells).
//
// With cells of side >= the interaction radius, every pair closer than that radius lies in
// neighbouring cells. Each particle gathers from its own ranges and writes only itself, so pair
// loops parallelise over particles or cells without atomics.
//
// Periodic axes (a channel along x): the grid's extent along such an axis is the period L, the
// neighbour cells wrap around it (the cell before the first is the last), and each range carries
// the shift, a multiple of L per axis, to add to r_j so that r_i - (r_j + shift) is the nearest
// image. With at least 3 cells along a periodic axis (each cell >= the interaction radius, so the
// radius is below L/3) the image within the radius is unique and no cell is visited twice. A
// grid without periodic axes takes the plain path: no shift, no per-range test in the pair loop
// beyond one flag per range (include/mdsl/sweep.hpp).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "mdsl/config.hpp"

namespace mdsl {

namespace detail {
constexpr int ipow(int base, int exp) { return exp == 0 ? 1 : base * ipow(base, exp - 1); }
}  // namespace detail

// How the cells are indexed (see CellGrid).
enum class CellIndex {
    dense,   // every cell of the domain box: cell_start_ has one entry per cell
    hashed,  // only the cells that hold points and their neighbours, found through a hash table
};

template <int Dim>
class CellGrid {
    static_assert(Dim >= 1 && Dim <= 3, "CellGrid supports 1, 2 and 3 dimensions");

public:
    static constexpr int dimension = Dim;

    // Up to 3^(Dim-1) sorted-index ranges [bounds[2r], bounds[2r+1]), r < count (twice as many
    // where a periodic x axis splits a row of 3 cells in two). Range r is to be read with r_j +
    // shift[r] where shifted[r] (a range across a periodic seam); shift[r] is 0 otherwise.
    struct Ranges {
        static constexpr int max_count = 2 * detail::ipow(3, Dim - 1);
        std::array<std::uint32_t, 2 * max_count> bounds{};
        std::array<bool, max_count> shifted{};
        std::array<std::array<real, Dim>, max_count> shift{};
        int count = 0;
    };

    // Cells of side >= cell_size (the domain is cut into floor(extent/cell_size) cells per axis,
    // at least one) covering [lo, hi). Cell index = ix + nx*(iy + ny*iz). Axis d is periodic with
    // period hi[d] - lo[d] where periodic[d]; it then needs at least 3 cells.
    //
    // With CellIndex::hashed the cells are numbered 0 .. n_cells()-1 anew by every build(): the
    // cells that hold points and the cells next to them (the halo, so that any point within a
    // cell size of a particle has an indexed cell), in the order of their dense number. The
    // pair sweep's interface keeps its meaning (cell_begin/end, neighbour_ranges, cell_of,
    // n_cells, the outside bin at n_cells()), and the sorted order of the points is the same as
    // the dense grid's, so both give the same neighbours in the same order; memory is O(N)
    // whatever the volume of the domain (the dense grid's is 4 bytes per cell of the box).
    CellGrid(const std::array<real, Dim>& lo, const std::array<real, Dim>& hi, real cell_size,
             const std::array<bool, Dim>& periodic = {}, CellIndex index = CellIndex::dense)
        : cell_size_(cell_size), periodic_(periodic), hashed_(index == CellIndex::hashed) {
        if (!(cell_size > 0) || !std::isfinite(cell_size))
            throw std::invalid_argument("CellGrid: cell size must be a positive finite number, got " +
                                        std::to_string(cell_size));
        double cells = 1;
        for (int d = 0; d < Dim; ++d) {
            const double extent = double(hi[d]) - double(lo[d]);
            if (!(extent > 0) || !std::isfinite(extent))
                throw std::invalid_argument("CellGrid: domain upper bound must exceed the lower bound on axis " +
                                            std::to_string(d));
            const double per_axis = std::max(1.0, std::floor(extent / double(cell_size)));
            cells *= per_axis;
            // The bin count must fit in uint32 with room for the virtual outside bin and the end;
            // hashed cells carry 64-bit dense numbers instead.
            if (hashed_ ? cells > 0x1p62 : cells > double(std::numeric_limits<std::int32_t>::max()))
                throw std::invalid_argument(
                    "CellGrid: the domain would need more than 2^31 cells; use a larger cell size or a "
                    "smaller domain");
            dims_[d] = int(per_axis);
            rule_.lo[d] = lo[d];
            rule_.hi[d] = hi[d];
            rule_.inv_side[d] = real(per_axis / extent);
            rule_.last[d] = real(per_axis - 1);
            rule_.stride[d] = hashed_ ? 0u : std::uint32_t(cells / per_axis);
            key_stride_[d] = std::uint64_t(cells / per_axis);
        }
        for (int d = 0; d < Dim; ++d) {
            period_[d] = hi[d] - lo[d];
            if (!periodic_[d]) continue;
            any_periodic_ = true;
            if (dims_[d] < 3)
                throw std::invalid_argument("CellGrid: periodic axis " + std::to_string(d) +
                                            " needs at least 3 cells of the cell size, got " +
                                            std::to_string(dims_[d]));
        }
        if (hashed_) {
            n_cells_ = 0;  // until the first build()
            rule_.outside = 0;
        } else {
            n_cells_ = std::size_t(cells);
            rule_.outside = std::uint32_t(n_cells_);
        }
        cell_start_.assign(n_cells_ + 2, 0);  // an empty grid until the first build()
    }

    // Sorts n points by cell; pos[d][i] is coordinate d of point i. Points outside [lo, hi) on any
    // axis (or with a NaN coordinate) go to a virtual bin after the last cell. Stable: within a
    // cell, points keep their input order (or are ordered along x, sort_cells_along_x), so the
    // result does not depend on the thread count.
    void build(const std::array<const real*, Dim>& pos, std::size_t n) {
        if (n > std::size_t(std::numeric_limits<std::uint32_t>::max()))
            throw std::length_error("CellGrid: more than 2^32-1 points");
        keys_.resize(n);
        order_.resize(n);
        if (hashed_) {
            build_hashed(pos, n);
            cell_start_[n_cells_ + 1] = std::uint32_t(n);
            if (x_sorted_) sort_cells_along_x(pos[0]);
            return;
        }
        const std::size_t n_bins = n_cells_ + 1;

        const int threads = max_threads();
        // Per-thread histograms cost threads * bins memory and work; worth it only when the grid
        // is not much sparser than the points and there is enough work to share. The bound keeps
        // them under 64 bytes per point (SPH grids of side 2h hold ~10 points per cell, far
        // below it); sparser grids sort serially, with the keys still computed in parallel.
        const bool parallel = threads > 1 && n >= kParallelMin &&
                              double(threads) * double(n_bins) <= 16.0 * double(n) + 1048576.0;
        if (parallel)
            build_parallel(pos, n, threads);
        else
            build_serial(pos, n);
        cell_start_[n_bins] = std::uint32_t(n);
        if (x_sorted_) sort_cells_along_x(pos[0]);
    }

    // With `on`, build() also orders the points of each cell by their x coordinate (ties by
    // input index, so the order still does not depend on the thread count). A run of cells along
    // x is then sorted by x as a whole, and the neighbours of a point within a distance s are in
    // the window x - s < x_j < x + s of each range (sweep.hpp narrows the ranges to it). Off by
    // default: cells then keep their points in input order (a stable counting sort).
    void sort_cells_along_x(bool on) { x_sorted_ = on; }
    bool x_sorted() const { return x_sorted_; }

    // Sorted place k holds the point whose input index is order()[k].
    const std::vector<std::uint32_t>& order() const { return order_; }
    // Points inside the grid; they come first in order(), in cell order.
    std::size_t n_inside() const { return cell_start_[n_cells_]; }

    // Dense: the cells of the box. Hashed: the cells indexed by the last build().
    std::size_t n_cells() const { return n_cells_; }
    CellIndex index() const { return hashed_ ? CellIndex::hashed : CellIndex::dense; }
    // Bytes the index holds now (cell starts, counters, hash table, keys and order).
    std::size_t index_bytes() const {
        return 4 * (cell_start_.capacity() + hist_.capacity() + partial_.capacity() + keys_.capacity() +
                    order_.capacity() + table_value_.capacity()) +
               8 * (cell_key_.capacity() + table_key_.capacity());
    }
    std::array<int, Dim> dims() const { return dims_; }
    // The requested cell size; the actual sides, extent/dims per axis, are at least this large
    // (or the whole extent, where that is smaller).
    real cell_size() const { return cell_size_; }

    // Sorted index range of one cell; cell == n_cells() gives the points outside the grid.
    std::uint32_t cell_begin(std::size_t cell) const { return cell_start_[cell]; }
    std::uint32_t cell_end(std::size_t cell) const { return cell_start_[cell + 1]; }

    const std::array<bool, Dim>& periodic() const { return periodic_; }
    bool any_periodic() const { return any_periodic_; }
    // hi - lo per axis: the period of a periodic axis.
    const std::array<real, Dim>& period() const { return period_; }

    // x brought into [lo, hi) along a periodic axis: lo + the remainder of x - lo modulo the
    // period (a NaN stays NaN, and so outside the grid).
    real wrap(int d, real x) const {
        const real lo = rule_.lo[d], hi = rule_.hi[d];
        if (x >= lo && x < hi) return x;
        real t = std::fmod(x - lo, period_[d]);
        if (!(t == t)) return x;  // NaN or infinite: left for the grid to put outside
        if (t < real(0)) t += period_[d];
        const real w = lo + t;
        return w < hi ? (w >= lo ? w : lo) : lo;  // a remainder that rounds to the period is 0
    }

    // Wraps the coordinates of n points along every periodic axis (before build()): a particle
    // that crossed a periodic boundary comes back in on the other side instead of being dropped.
    void wrap_points(const std::array<real*, Dim>& pos, std::size_t n) const {
        const std::ptrdiff_t np = std::ptrdiff_t(n);
        for (int d = 0; d < Dim; ++d) {
            if (!periodic_[d]) continue;
            real* MDSL_RESTRICT x = pos[d];
            MDSL_OMP_PARALLEL_FOR_STATIC
            for (std::ptrdiff_t i = 0; i < np; ++i) x[i] = wrap(d, x[i]);
        }
    }

    // The cell containing a point, or n_cells() if it is outside (same rule as build()).
    std::size_t cell_of(const std::array<real, Dim>& p) const {
        if (hashed_) {
            const std::uint64_t key = dense_key([&](int d) { return p[d]; });
            if (key == outside_key) return n_cells_;
            const std::size_t slot = find(key);
            return slot == not_found ? n_cells_ : std::size_t(table_value_[slot]);
        }
        return rule_([&](int d) { return p[d]; });
    }

    // Contiguous sorted-index ranges covering the up-to-3^Dim cells around `cell` (itself
    // included): one range per row of up to 3 cells along x, clipped at the grid edges; rows with
    // no points are left out. The ranges are disjoint, so each neighbour is visited once.
    Ranges neighbour_ranges(std::size_t cell) const {
        if (hashed_) return hashed_ranges(cell);
        if (any_periodic_) return periodic_ranges(cell);
        Ranges out;
        const int nx = dims_[0];
        const int ix = int(cell % std::size_t(nx));
        const std::size_t x0 = std::size_t(std::max(ix - 1, 0));
        const std::size_t x1 = std::size_t(std::min(ix + 1, nx - 1)) + 1;  // one past
        auto add_row = [&](std::size_t row_base) {
            const std::uint32_t b = cell_start_[row_base + x0];
            const std::uint32_t e = cell_start_[row_base + x1];
            if (b < e) {
                out.bounds[2 * out.count] = b;
                out.bounds[2 * out.count + 1] = e;
                ++out.count;
            }
        };
        if constexpr (Dim == 1) {
            add_row(0);
        } else if constexpr (Dim == 2) {
            const int iy = int(cell / std::size_t(nx));
            for (int y = std::max(iy - 1, 0); y <= std::min(iy + 1, dims_[1] - 1); ++y)
                add_row(std::size_t(y) * std::size_t(nx));
        } else {
            const std::size_t rest = cell / std::size_t(nx);
            const int ny = dims_[1];
            const int iy = int(rest % std::size_t(ny));
            const int iz = int(rest / std::size_t(ny));
            for (int z = std::max(iz - 1, 0); z <= std::min(iz + 1, dims_[2] - 1); ++z)
                for (int y = std::max(iy - 1, 0); y <= std::min(iy + 1, ny - 1); ++y)
                    add_row(std::size_t(nx) * (std::size_t(y) + std::size_t(ny) * std::size_t(z)));
        }
        return out;
    }

private:
    // Insertion sort of each cell's slice of order_ by (x, input index): cells hold a few to a few
    // dozen points, mostly in order already from the last step.
    void sort_cells_along_x(const real* MDSL_RESTRICT x) {
        std::uint32_t* MDSL_RESTRICT order = order_.data();
        const std::int64_t n_cells = std::int64_t(n_cells_);
        MDSL_OMP_PARALLEL_FOR_STATIC
        for (std::int64_t c = 0; c < n_cells; ++c) {
            const std::uint32_t b = cell_start_[std::size_t(c)], e = cell_start_[std::size_t(c) + 1];
            for (std::uint32_t k = b + 1; k < e; ++k) {
                const std::uint32_t v = order[k];
                const real xv = x[v];
                std::uint32_t m = k;
                while (m > b && (x[order[m - 1]] > xv || (x[order[m - 1]] == xv && order[m - 1] > v))) {
                    order[m] = order[m - 1];
                    --m;
                }
                order[m] = v;
            }
        }
    }

    // neighbour_ranges of a grid with a periodic axis: along a periodic axis the neighbours of
    // cell i are i-1, i, i+1 modulo the cell count, the wrapped ones with a shift of -L (the
    // cell before the first is the last, whose points lie a period above) or +L.
    Ranges periodic_ranges(std::size_t cell) const {
        std::array<int, 3> index{};
        std::size_t rest = cell;
        for (int d = 0; d < Dim; ++d) {
            index[d] = int(rest % std::size_t(dims_[d]));
            rest /= std::size_t(dims_[d]);
        }
        const std::size_t nx = std::size_t(dims_[0]), ny = Dim > 1 ? std::size_t(dims_[1]) : 1;
        return ranges_around(index, [&](int x0, int x1, int y, int z) {
            const std::size_t row_base = nx * (std::size_t(y) + ny * std::size_t(z));
            return std::pair<std::uint32_t, std::uint32_t>(cell_start_[row_base + std::size_t(x0)],
                                                           cell_start_[row_base + std::size_t(x1) + 1]);
        });
    }

    // The ranges around the cell at `index` (its cell numbers along each axis), across periodic
    // seams with their shifts: the neighbour rows along y and z, each with the run of up to 3
    // cells along x and, across a periodic seam in x, one more cell. `points_of(x0, x1, y, z)`
    // gives the sorted-index range [b, e) of the cells x0..x1 of row (y, z) (the dense grid reads
    // cell_start_, the hashed index looks the cells up).
    template <class PointsOf>
    Ranges ranges_around(const std::array<int, 3>& index, PointsOf&& points_of) const {
        Ranges out;
        // The neighbour rows along axis d > 0: (row index, shift along d), up to 3.
        struct Step {
            int at;
            real shift;
        };
        auto steps = [&](int d, std::array<Step, 3>& st) {
            int k = 0;
            for (int o = -1; o <= 1; ++o) {
                int at = index[d] + o;
                real shift = 0;
                if (at < 0 || at >= dims_[d]) {
                    if (!periodic_[d]) continue;
                    shift = at < 0 ? -period_[d] : period_[d];
                    at = at < 0 ? at + dims_[d] : at - dims_[d];
                }
                st[k++] = Step{at, shift};
            }
            return k;
        };
        const int nx = dims_[0], ix = index[0];
        struct Run {
            int x0, x1;
            real shift;
        };
        std::array<Run, 2> runs{};
        int n_runs = 0;
        runs[n_runs++] = Run{std::max(ix - 1, 0), std::min(ix + 1, nx - 1), real(0)};
        if (periodic_[0] && ix == 0 && nx > 1) runs[n_runs++] = Run{nx - 1, nx - 1, -period_[0]};
        if (periodic_[0] && ix == nx - 1 && nx > 1) runs[n_runs++] = Run{0, 0, period_[0]};
        auto add_row = [&](int y, int z, const std::array<real, Dim>& row_shift) {
            for (int k = 0; k < n_runs; ++k) {
                const auto [b, e] = points_of(runs[k].x0, runs[k].x1, y, z);
                if (!(b < e)) continue;
                std::array<real, Dim> shift = row_shift;
                shift[0] = runs[k].shift;
                bool shifted = false;
                for (int d = 0; d < Dim; ++d) shifted = shifted || shift[d] != real(0);
                out.bounds[2 * out.count] = b;
                out.bounds[2 * out.count + 1] = e;
                out.shifted[out.count] = shifted;
                out.shift[out.count] = shift;
                ++out.count;
            }
        };
        std::array<real, Dim> shift{};
        if constexpr (Dim == 1) {
            add_row(0, 0, shift);
        } else {
            std::array<Step, 3> ys{}, zs{{Step{0, real(0)}, Step{}, Step{}}};
            const int n_y = steps(1, ys);
            int n_z = 1;
            if constexpr (Dim == 3) n_z = steps(2, zs);
            for (int kz = 0; kz < n_z; ++kz)
                for (int ky = 0; ky < n_y; ++ky) {
                    shift[1] = ys[ky].shift;
                    if constexpr (Dim == 3) shift[2] = zs[kz].shift;
                    add_row(ys[ky].at, zs[kz].at, shift);
                }
        }
        return out;
    }

    // --- Hashed index -------------------------------------------------------------------------
    static constexpr std::uint64_t outside_key = ~std::uint64_t(0);
    static constexpr std::uint64_t empty_slot = ~std::uint64_t(0);
    static constexpr std::size_t not_found = ~std::size_t(0);

    // The dense number of the cell of a point (x-fastest, as the dense grid's), or outside_key:
    // the same inside test and clamp as KeyRule, in 64 bits.
    template <class Coord>
    std::uint64_t dense_key(Coord&& coord) const {
        std::uint64_t key = 0;
        for (int d = 0; d < Dim; ++d) {
            const real x = coord(d);
            if (!(x >= rule_.lo[d]) || !(x < rule_.hi[d])) return outside_key;
            real t = (x - rule_.lo[d]) * rule_.inv_side[d];
            t = t > real(0) ? t : real(0);
            t = t < rule_.last[d] ? t : rule_.last[d];
            key += std::uint64_t(t) * key_stride_[d];
        }
        return key;
    }

    std::array<int, 3> cell_index_of_key(std::uint64_t key) const {
        std::array<int, 3> index{};
        for (int d = 0; d < Dim; ++d) {
            index[d] = int(key % std::uint64_t(dims_[d]));
            key /= std::uint64_t(dims_[d]);
        }
        return index;
    }

    std::size_t home(std::uint64_t key) const {
        return std::size_t((key * 0x9E3779B97F4A7C15ull) >> table_shift_);
    }

    // Open addressing with linear probing, at most half full.
    std::size_t find(std::uint64_t key) const {
        if (table_key_.empty()) return not_found;
        const std::size_t mask = table_key_.size() - 1;
        for (std::size_t s = home(key);; s = (s + 1) & mask) {
            if (table_key_[s] == key) return s;
            if (table_key_[s] == empty_slot) return not_found;
        }
    }

    void insert(std::uint64_t key) {
        if (2 * (table_used_ + 1) > table_key_.size()) grow_table(2 * table_key_.size());
        const std::size_t mask = table_key_.size() - 1;
        for (std::size_t s = home(key);; s = (s + 1) & mask) {
            if (table_key_[s] == key) return;
            if (table_key_[s] == empty_slot) {
                table_key_[s] = key;
                ++table_used_;
                return;
            }
        }
    }

    void grow_table(std::size_t capacity) {
        capacity = std::max<std::size_t>(capacity, 64);
        std::size_t bits = 0;
        while ((std::size_t(1) << bits) < capacity) ++bits;
        std::vector<std::uint64_t> old;
        old.swap(table_key_);
        table_key_.assign(std::size_t(1) << bits, empty_slot);
        table_shift_ = 64 - int(bits);
        table_used_ = 0;
        for (const std::uint64_t k : old)
            if (k != empty_slot) insert(k);
    }

    // Every point's cell into the table, then their neighbours (the halo), then the cells in
    // dense order: cell c = the c-th smallest dense number; keys_ becomes each point's compact
    // cell (n_cells() for the points outside) and the counting sort of the dense grid orders
    // them. The table keeps its size from one build to the next (cleared, not freed).
    void build_hashed(const std::array<const real*, Dim>& pos, std::size_t n) {
        if (table_key_.empty()) grow_table(std::max<std::size_t>(64, n / 8));
        std::fill(table_key_.begin(), table_key_.end(), empty_slot);
        table_used_ = 0;
        auto key_of = [&](std::size_t i) { return dense_key([&](int d) { return pos[d][i]; }); };
        for (std::size_t i = 0; i < n; ++i) {
            const std::uint64_t k = key_of(i);
            if (k != outside_key) insert(k);
        }
        // The occupied cells, then their neighbours (across periodic seams too).
        cell_key_.clear();
        for (const std::uint64_t k : table_key_)
            if (k != empty_slot) cell_key_.push_back(k);
        const std::size_t occupied = cell_key_.size();
        for (std::size_t c = 0; c < occupied; ++c) {
            const std::array<int, 3> at = cell_index_of_key(cell_key_[c]);
            std::array<int, 3> lo_off{}, hi_off{};
            for (int d = 0; d < Dim; ++d) lo_off[d] = -1, hi_off[d] = 1;
            for (int oz = lo_off[2]; oz <= hi_off[2]; ++oz)
                for (int oy = lo_off[1]; oy <= hi_off[1]; ++oy)
                    for (int ox = lo_off[0]; ox <= hi_off[0]; ++ox) {
                        const int off[3] = {ox, oy, oz};
                        std::uint64_t key = 0;
                        bool inside = true;
                        for (int d = 0; d < Dim; ++d) {
                            int v = at[d] + off[d];
                            if (v < 0 || v >= dims_[d]) {
                                if (!periodic_[d]) { inside = false; break; }
                                v = v < 0 ? v + dims_[d] : v - dims_[d];
                            }
                            key += std::uint64_t(v) * key_stride_[d];
                        }
                        if (inside) insert(key);
                    }
        }
        cell_key_.clear();
        cell_key_.reserve(table_used_);
        for (const std::uint64_t k : table_key_)
            if (k != empty_slot) cell_key_.push_back(k);
        std::sort(cell_key_.begin(), cell_key_.end());
        n_cells_ = cell_key_.size();
        table_value_.resize(table_key_.size());
        for (std::size_t c = 0; c < n_cells_; ++c) table_value_[find(cell_key_[c])] = std::uint32_t(c);
        std::uint32_t* MDSL_RESTRICT keys = keys_.data();
        for (std::size_t i = 0; i < n; ++i) {
            const std::uint64_t k = key_of(i);
            keys[i] = k == outside_key ? std::uint32_t(n_cells_) : table_value_[find(k)];
        }
        cell_start_.resize(n_cells_ + 2);
        counting_sort(n, n_cells_ + 1);
    }

    // neighbour_ranges of the hashed index: the same rows and runs as the dense grid's (and as
    // periodic_ranges across seams), each row of up to 3 cells looked up by dense number. The
    // compact cells of a row are consecutive and their points contiguous.
    Ranges hashed_ranges(std::size_t cell) const {
        const std::array<int, 3> index = cell_index_of_key(cell_key_[cell]);
        return ranges_around(index, [&](int x0, int x1, int y, int z) {
            std::uint64_t row_key = 0;
            if constexpr (Dim > 1) row_key += std::uint64_t(y) * key_stride_[1];
            if constexpr (Dim == 3) row_key += std::uint64_t(z) * key_stride_[2];
            std::size_t first = not_found, last = not_found;
            for (int x = x0; x <= x1; ++x) {
                const std::size_t slot = find(row_key + std::uint64_t(x));
                if (slot == not_found) continue;
                if (first == not_found) first = table_value_[slot];
                last = table_value_[slot];
            }
            if (first == not_found) return std::pair<std::uint32_t, std::uint32_t>(0, 0);
            return std::pair<std::uint32_t, std::uint32_t>(cell_start_[first], cell_start_[last + 1]);
        });
    }

    // Below this many points one thread sorts faster than a team can be woken and synchronised.
    static constexpr std::size_t kParallelMin = 8192;

    // The point -> bin rule, in one place for build() and cell_of(). A point is inside when
    // lo <= x < hi on every axis, by explicit comparisons, so the interval is exactly half-open
    // whatever the rounding of (x - lo)/side, and NaN is outside. The clamp (in floating point, so
    // that the conversion to int is always defined) catches a product that rounds up to dims
    // for x just below hi. Selects instead of branches let the key loop vectorise.
    struct KeyRule {
        std::array<real, Dim> lo, hi, inv_side, last;  // last = dims - 1 as real
        std::array<std::uint32_t, Dim> stride;
        std::uint32_t outside;

        template <class Coord>
        std::uint32_t operator()(Coord&& coord) const {
            std::uint32_t cell = 0;
            bool inside = true;
            for (int d = 0; d < Dim; ++d) {
                const real x = coord(d);
                inside = inside & (x >= lo[d]) & (x < hi[d]);
                real t = (x - lo[d]) * inv_side[d];
                t = t > real(0) ? t : real(0);  // also maps NaN to 0
                t = t < last[d] ? t : last[d];
                cell += std::uint32_t(int(t)) * stride[d];
            }
            return inside ? cell : outside;
        }
    };

    // Keys of a block of points. The rule is copied to a local first: keys are uint32 and the
    // members include ints, which may alias them, so the compiler would otherwise reload the
    // rule after every store and could not vectorise.
    void compute_keys(const std::array<const real*, Dim>& pos, std::size_t begin, std::size_t end) {
        std::uint32_t* MDSL_RESTRICT keys = keys_.data();
        const KeyRule rule = rule_;
        std::array<const real* MDSL_RESTRICT, Dim> x;
        for (int d = 0; d < Dim; ++d) x[d] = pos[d];
        for (std::size_t i = begin; i < end; ++i) keys[i] = rule([&](int d) { return x[d][i]; });
    }

    void build_serial(const std::array<const real*, Dim>& pos, std::size_t n) {
        const std::size_t n_bins = n_cells_ + 1;
        // Keys are independent per point: share them out even when the counting stays serial.
        if (n >= kParallelMin && max_threads() > 1) {
            constexpr std::size_t block = 4096;
            const std::ptrdiff_t blocks = std::ptrdiff_t((n + block - 1) / block);
            MDSL_OMP_PARALLEL_FOR_STATIC
            for (std::ptrdiff_t b = 0; b < blocks; ++b)
                compute_keys(pos, std::size_t(b) * block, std::min(n, std::size_t(b + 1) * block));
        } else {
            compute_keys(pos, 0, n);
        }
        counting_sort(n, n_bins);
    }

    // The counting sort in cell_start_ itself, without a histogram beside it (4 bytes per cell
    // less): count bin c into start[c + 1], scan so that start[c] is where bin c begins, scatter
    // with start[c] as bin c's cursor (it ends where bin c + 1 began), then move every entry up
    // by one place. Stable: a bin's points keep their input order.
    void counting_sort(std::size_t n, std::size_t n_bins) {
        const std::uint32_t* MDSL_RESTRICT keys = keys_.data();
        std::uint32_t* MDSL_RESTRICT start = cell_start_.data();
        std::fill(start, start + n_bins + 1, 0u);
        for (std::size_t i = 0; i < n; ++i) ++start[keys[i] + 1];
        for (std::size_t c = 1; c <= n_bins; ++c) start[c] += start[c - 1];
        std::uint32_t* MDSL_RESTRICT order = order_.data();
        for (std::size_t i = 0; i < n; ++i) order[start[keys[i]]++] = std::uint32_t(i);
        for (std::size_t c = n_bins; c > 0; --c) start[c] = start[c - 1];
        start[0] = 0;
    }

    // Each thread counts and later scatters its own contiguous block of points into its own
    // histogram row; bins are then numbered thread-major within each cell, so thread t's points
    // of a cell land after those of threads < t: the same order as the serial sort.
    void build_parallel(const std::array<const real*, Dim>& pos, std::size_t n, int threads) {
        const std::size_t n_bins = n_cells_ + 1;
        hist_.resize(std::max(hist_.size(), std::size_t(threads) * n_bins));
        partial_.resize(std::max(partial_.size(), std::size_t(threads)));
        std::uint32_t* const hist = hist_.data();
        std::uint32_t* const partial = partial_.data();
        std::uint32_t* const keys = keys_.data();
        std::uint32_t* const order = order_.data();
        std::uint32_t* const start = cell_start_.data();

        MDSL_OMP_PARALLEL_NUM_THREADS(threads)
        {
            const std::size_t nt = std::size_t(team_size());  // may be fewer than asked for
            const std::size_t t = std::size_t(thread_num());
            const std::size_t pb = n * t / nt, pe = n * (t + 1) / nt;
            const std::size_t cb = n_bins * t / nt, ce = n_bins * (t + 1) / nt;
            std::uint32_t* const mine = hist + t * n_bins;

            std::fill(mine, mine + n_bins, 0u);
            compute_keys(pos, pb, pe);
            for (std::size_t i = pb; i < pe; ++i) ++mine[keys[i]];
            MDSL_OMP_BARRIER
            // Scan, part 1: the number of points in this thread's block of bins.
            std::uint32_t sum = 0;
            for (std::size_t c = cb; c < ce; ++c)
                for (std::size_t u = 0; u < nt; ++u) sum += hist[u * n_bins + c];
            partial[t] = sum;
            MDSL_OMP_BARRIER
            // Scan, part 2: offsets of the bins, and of each thread's share of each bin.
            std::uint32_t run = 0;
            for (std::size_t u = 0; u < t; ++u) run += partial[u];
            for (std::size_t c = cb; c < ce; ++c) {
                start[c] = run;
                for (std::size_t u = 0; u < nt; ++u) {
                    const std::uint32_t count = hist[u * n_bins + c];
                    hist[u * n_bins + c] = run;
                    run += count;
                }
            }
            MDSL_OMP_BARRIER
            for (std::size_t i = pb; i < pe; ++i) order[mine[keys[i]]++] = std::uint32_t(i);
        }
    }

    real cell_size_;
    std::array<bool, Dim> periodic_{};
    bool x_sorted_ = false;
    bool any_periodic_ = false;
    std::array<real, Dim> period_{};
    std::array<int, Dim> dims_{};
    std::size_t n_cells_ = 0;
    KeyRule rule_{};
    bool hashed_ = false;
    std::array<std::uint64_t, Dim> key_stride_{};  // dense numbering, in 64 bits

    // Kept between builds so that a step allocates nothing once sizes have settled.
    std::vector<std::uint32_t> keys_;        // bin of each input point
    std::vector<std::uint32_t> order_;       // sorted place -> input index
    std::vector<std::uint32_t> cell_start_;  // n_cells + 2 entries: cells, outside bin, end
    std::vector<std::uint32_t> hist_;        // threads x bins counters, then write cursors (parallel build)
    std::vector<std::uint32_t> partial_;     // per-thread bin totals for the scan
    // Hashed index only: compact cell -> dense number (sorted), and the table dense number ->
    // compact cell.
    std::vector<std::uint64_t> cell_key_;
    std::vector<std::uint64_t> table_key_;
    std::vector<std::uint32_t> table_value_;
    std::size_t table_used_ = 0;
    int table_shift_ = 64;
};

// Reorders v into cell order: v_new[k] = v_old[order[k]] for k < n (n defaults to
// order.size(); pass grid.n_inside() to drop the points outside the grid). `scratch` is swapped
// with v, so keeping it alive between steps avoids an allocation per step.
template <class T>
void apply_permutation(std::vector<T>& v, const std::vector<std::uint32_t>& order, std::vector<T>& scratch,
                       std::size_t n = std::numeric_limits<std::size_t>::max()) {
    n = std::min(n, order.size());
    scratch.resize(n);
    const T* MDSL_RESTRICT src = v.data();
    T* MDSL_RESTRICT dst = scratch.data();
    const std::uint32_t* MDSL_RESTRICT idx = order.data();
    const std::ptrdiff_t np = std::ptrdiff_t(n);
    MDSL_OMP_PARALLEL_FOR_STATIC
    for (std::ptrdiff_t k = 0; k < np; ++k) dst[k] = src[idx[k]];
    v.swap(scratch);
}

}  // namespace mdsl
