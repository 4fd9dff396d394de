// One output snapshot as seen by the writers (HDF5/XDMF and CSV): borrowed pointers into the
// solver's structure-of-arrays, so writing copies nothing it does not have to.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "mdsl/config.hpp"

namespace mdsl {

struct SnapshotData {
    // Values of kind[i] (the same numbers as mdsl::Kind in particles.hpp).
    static constexpr std::uint8_t fluid = 0, boundary = 1;

    double time = 0;         // simulated time [s]
    std::uint64_t step = 0;  // time step count
    std::size_t n = 0;       // particles
    int dim = 0;             // 1, 2 or 3
    std::array<const real*, 3> pos{};  // pos[d][i] for d < dim; the others are unused
    std::array<const real*, 3> vel{};
    const real* density = nullptr;
    const real* pressure = nullptr;
    const std::uint32_t* id = nullptr;   // stable particle id (particles are reordered every step)
    const std::uint8_t* kind = nullptr;  // fluid or boundary
};

}  // namespace mdsl
