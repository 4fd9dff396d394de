// A test cloud for the sweeps: n uniform random points in the unit square, a grid of the given
// cell size built on them, and the points in the grid's (cell-sorted) order, as a solver keeps
// its particles.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "mdsl/neighbour_grid.hpp"

namespace mdsl_test {

struct SortedSquare {
    mdsl::CellGrid<2> grid;
    std::array<std::vector<mdsl::real>, 2> pos;  // in the grid's order

    SortedSquare(std::size_t n, std::uint32_t seed, mdsl::real cell)
        : grid({mdsl::real(0), mdsl::real(0)}, {mdsl::real(1), mdsl::real(1)}, cell) {
        std::mt19937 rng(seed);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        std::array<std::vector<mdsl::real>, 2> x;
        for (std::size_t i = 0; i < n; ++i)
            for (int d = 0; d < 2; ++d) x[d].push_back(mdsl::real(u(rng)));
        grid.build({x[0].data(), x[1].data()}, n);
        for (int d = 0; d < 2; ++d)
            for (std::size_t k = 0; k < n; ++k) pos[d].push_back(x[d][grid.order()[k]]);
    }
    std::array<const mdsl::real*, 2> pointers() const { return {pos[0].data(), pos[1].data()}; }
};

}  // namespace mdsl_test
