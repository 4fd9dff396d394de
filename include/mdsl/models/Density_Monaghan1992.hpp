#pragma once
// The density summed from the positions, the SPH interpolant of the density itself (Monaghan
// (1992), "Smoothed particle hydrodynamics", Annu. Rev. Astron. Astrophys. 30:543-574, sec. 2;
// the seed scene's density):
//
//   rho_i = sum_j m_j W_ij,   j over every neighbour within the support, i itself included.
//
// Nothing is integrated: the density sweep writes rho (not drho), the integrators leave it alone
// (their `IntegrateDensity` is false), and the evaluator sums it again whenever the particles have
// moved before it computes the forces. The sum runs over wall particles too (a fluid particle next
// to a wall has a full support, and its density is not a deficit of the wall's making), and wall
// rows sum the same way: a dynamic boundary particle's density rises as fluid approaches it, like
// the continuity equation makes it rise, and is kept at or above rho0 by the wall model (deeper
// layers, whose support is cut off by the end of the wall, then sit at rho0, pressure 0).
//
// No hydrostatic start is possible from a uniform lattice: the density follows from the positions,
// so the column starts at the density its lattice sums to and settles under gravity. Where the
// support is cut by a free surface the sum is low (measured in tests/python/test_density.py), the
// known weakness of summation for free-surface flows that Colagrossi & Landrini's Shepard filter
// (Density_Colagrossi2003.hpp) avoids.
#include "../config.hpp"
#include "../pair.hpp"

namespace mdsl {

struct DensitySummationMonaghan1992 {
    template <int Dim, class T>
    MDSL_INLINE void pair(const Pair<Dim, T>& p, Rates<Dim, T>& out) const {
        out.rho += p.m_j * p.W;
    }
};

}  // namespace mdsl
