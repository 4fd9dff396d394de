// The pair interface of the models: what one particle i and one neighbour j within the kernel
// support have, computed once per pair, and what the pairs of a particle add up to.
//
// In the spirit of PySPH's precomputed pair symbols (XIJ, RIJ, DWIJ, VIJ): the sweep
// (sweep.hpp) finds the pair and its distance, the generated code fills a `Pair` from the
// particle arrays and the kernel, and every model's `pair(const Pair&, Rates&)` reads the fields
// its formula needs and adds its term. Fields no chosen model reads cost nothing: the generated
// code is one inlined function, and the compiler drops what is never read.
//
// T is the type of the per-pair values: `real` in the scalar pair loop, a lane vector of several
// pairs in the SIMD loop (include/mdsl/lanes.hpp), where `fluid_j` holds one bit per lane.
//
// Conventions: r_ij = r_i - r_j, v_ij = v_i - v_j, grad_i W_ij = F r_ij (F = W'(r)/r <= 0). W, F
// and L come from the scene's kernel (for the Mueller et al. 2003 set: Poly6, the Spiky gradient
// and the viscosity kernel's Laplacian). The per-pair values a model reads beyond F (W, L) are
// listed in its registry entry (`pair_reads`); codegen fills them only then.
#pragma once

#include <array>
#include <cstdint>

#include "mdsl/config.hpp"
#include "mdsl/lane_math.hpp"

namespace mdsl {

template <int Dim, class T = real>
struct Pair {
    using value_type = T;
    std::uint32_t i, j;         // particle indices (in the current, cell-sorted order; j is 0 in lanes)
    std::array<T, Dim> rij;     // r_i - r_j
    std::array<T, Dim> vij;     // v_i - v_j
    T r2;                       // |r_ij|^2, below the support radius squared
    T r;                        // |r_ij|
    T W;                        // kernel value W(r) (filled only where a chosen model reads it)
    T F;                        // kernel gradient factor: grad_i W_ij = F r_ij
    T L = 0;                    // kernel Laplacian W'' + (Dim-1) W'/r (filled only where a chosen
                                // model reads it)
    T vdotr;                    // v_ij . r_ij
    T mu;                       // Monaghan's mu_ij = h v_ij . r_ij / (r^2 + eta^2)
    lanes::mask_t<T> fluid_j;   // j is a fluid particle (else a wall particle)
    // Per-particle values, read once per pair (i's once per row). Densities are the stored ones:
    // wall densities are kept within the wall model's bounds when they are written.
    T rho_i, rho_j;
    T rho_ji;                   // rho_j - rho_i (in float lanes from the staged rho - rho0, which
                                // keeps the difference's digits)
    T inv_rho_i, inv_rho_j;     // 1 / rho
    T p_rho2_i, p_rho2_j;       // p / rho^2
    T c_i, c_j;                 // sound speeds
    T m_j;                      // mass of j
};

// What the pairs of one particle add up to (in lanes: each lane's share, summed at the row's end).
template <int Dim, class T = real>
struct Rates {
    T drho = 0;                 // d rho_i / dt
    T rho = 0;                  // rho_i itself, for density models that sum it (not integrate it)
    std::array<T, Dim> acc{};   // d v_i / dt
    T approach = 0;             // max_j |mu_ij|, for the acoustic time-step limit
};

}  // namespace mdsl
