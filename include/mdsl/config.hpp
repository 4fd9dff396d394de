// mdsl runtime configuration: the floating-point type, and every compiler pragma the runtime and
// the generated solvers use.
//
// All `#pragma` spellings live in the one table below (as Devito keeps its OpenMP spellings in one
// mapper), so switching a schedule or porting to another programming model touches one file, and a
// build without OpenMP sees no unknown pragmas at all.
#pragma once

#include <limits>

#if defined(_OPENMP)
#include <omp.h>
#endif

// The particle arithmetic type. A solver may be built with -DMDSL_REAL=float; I/O stays double.
#ifndef MDSL_REAL
#define MDSL_REAL double
#endif

// Pointer arguments of hot loops that never alias (lets the compiler vectorise without checks).
// For the small functions of the SIMD lanes (lane_math.hpp), which GCC otherwise leaves as calls
// that pass 512-bit vectors through memory.
// MDSL_FLATTEN: a function into which everything it calls is inlined (the SIMD sweep's row loop).
#if defined(__GNUC__)
#define MDSL_INLINE inline __attribute__((always_inline))
#define MDSL_FLATTEN __attribute__((flatten))
#else
#define MDSL_INLINE inline
#define MDSL_FLATTEN
#endif

#ifndef MDSL_RESTRICT
#define MDSL_RESTRICT __restrict__
#endif

namespace mdsl {
using real = MDSL_REAL;
// A limit a scene does not have (a model constructor's optional argument), e.g. the viscous
// time-step limit of an inviscid scene.
inline constexpr real no_limit = std::numeric_limits<real>::infinity();
}  // namespace mdsl

// ---------------------------------------------------------------------------------------------
// Pragma table. `_Pragma` lets a macro expand to a pragma; without OpenMP every entry is empty.
// ---------------------------------------------------------------------------------------------
#define MDSL_PRAGMA(text) _Pragma(#text)

#if defined(_OPENMP)
// Loops whose iterations cost the same (per-particle updates).
#define MDSL_OMP_PARALLEL_FOR_STATIC MDSL_PRAGMA(omp parallel for schedule(static))
// Loops whose iterations vary in cost (pair loops over cells of different occupancy); chunks of
// 64 keep the scheduling overhead small against the work of one chunk.
#define MDSL_OMP_PARALLEL_FOR_DYNAMIC MDSL_PRAGMA(omp parallel for schedule(dynamic, 64))
#define MDSL_OMP_PARALLEL MDSL_PRAGMA(omp parallel)
#define MDSL_OMP_FOR_DYNAMIC MDSL_PRAGMA(omp for schedule(dynamic, 64))
#define MDSL_OMP_PARALLEL_FOR_REDUCE_MAX(...) \
    MDSL_PRAGMA(omp parallel for schedule(static) reduction(max : __VA_ARGS__))
#define MDSL_OMP_PARALLEL_FOR_REDUCE_SUM(var) \
    MDSL_PRAGMA(omp parallel for schedule(static) reduction(+ : var))
#define MDSL_OMP_SIMD MDSL_PRAGMA(omp simd)
#define MDSL_OMP_SIMD_REDUCE_SUM(...) MDSL_PRAGMA(omp simd reduction(+ : __VA_ARGS__))
// Building blocks for hand-partitioned parallel regions (the neighbour grid's counting sort).
#define MDSL_OMP_PARALLEL_NUM_THREADS(n) MDSL_PRAGMA(omp parallel num_threads(n))
#define MDSL_OMP_BARRIER MDSL_PRAGMA(omp barrier)
#else
#define MDSL_OMP_PARALLEL_FOR_STATIC
#define MDSL_OMP_PARALLEL_FOR_DYNAMIC
#define MDSL_OMP_PARALLEL
#define MDSL_OMP_FOR_DYNAMIC
#define MDSL_OMP_PARALLEL_FOR_REDUCE_MAX(...)
#define MDSL_OMP_PARALLEL_FOR_REDUCE_SUM(var)
#define MDSL_OMP_SIMD
#define MDSL_OMP_SIMD_REDUCE_SUM(...)
#define MDSL_OMP_PARALLEL_NUM_THREADS(n)
#define MDSL_OMP_BARRIER
#endif

namespace mdsl {

// Threads the next parallel region will use (1 without OpenMP).
inline int max_threads() {
#if defined(_OPENMP)
    return omp_get_max_threads();
#else
    return 1;
#endif
}

// Sets the thread count of later parallel regions; n <= 0 keeps the OpenMP default
// (OMP_NUM_THREADS or all cores), which is what `--threads 0` means.
inline void set_threads(int n) {
#if defined(_OPENMP)
    if (n > 0) omp_set_num_threads(n);
#else
    (void)n;
#endif
}

// Index of the calling thread in its team, and the team size (0 and 1 outside parallel regions).
inline int thread_num() {
#if defined(_OPENMP)
    return omp_get_thread_num();
#else
    return 0;
#endif
}

inline int team_size() {
#if defined(_OPENMP)
    return omp_get_num_threads();
#else
    return 1;
#endif
}

}  // namespace mdsl
