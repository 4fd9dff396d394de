// How many OpenMP threads a run uses: what --threads (or OMP_NUM_THREADS) asked for, capped at a
// few per processor.
//
// Why a cap: libgomp builds a team's bookkeeping on the stack of the thread that starts it, so a
// team of 100 000 threads overflows the stack and the solver dies with a segfault before the
// first step; far fewer already fail to start for lack of memory. And more threads than
// processors never make this solver faster: every stage is split evenly over the particles or
// cells, so extra threads only take turns on the same cores. Four per processor still lets a
// user try oversubscription (hyperthreads are already counted as processors by OpenMP) and is
// far below what breaks.
#pragma once

#include <string>

#include "mdsl/config.hpp"

namespace mdsl {

constexpr int max_threads_per_processor = 4;

// Processors this process may run on (omp_get_num_procs honours the affinity mask; 1 without
// OpenMP).
inline int processor_count() {
#if defined(_OPENMP)
    return omp_get_num_procs();
#else
    return 1;
#endif
}

struct ThreadChoice {
    int used = 1;       // threads the run starts with
    int requested = 0;  // what was asked for: --threads N, or the OpenMP default for 0
    std::string note;   // why `used` differs from `requested`; empty when it does not
};

// Whether this solver was built with OpenMP (mdslc --no-openmp, MDSL_OPENMP=OFF: it was not).
constexpr bool openmp_enabled() {
#if defined(_OPENMP)
    return true;
#else
    return false;
#endif
}

// `requested` is --threads N (0: the OpenMP default, i.e. OMP_NUM_THREADS or all processors,
// passed in as `openmp_default`).
inline ThreadChoice choose_threads(int requested, int processors = processor_count(),
                                   int openmp_default = max_threads(), bool openmp = openmp_enabled()) {
    ThreadChoice c;
    const int procs = processors > 0 ? processors : 1;
    const bool from_option = requested > 0;
    c.requested = from_option ? requested : openmp_default;
    if (!openmp) {
        c.used = 1;
        if (from_option && requested > 1)
            c.note = "--threads " + std::to_string(requested) + " has no effect: this solver was built without "
                     "OpenMP and runs on 1 thread";
        return c;
    }
    const long limit = long(max_threads_per_processor) * long(procs);
    c.used = c.requested;
    if (long(c.requested) > limit) {
        c.used = int(limit);
        const std::string asked = from_option ? "--threads " + std::to_string(c.requested)
                                              : "OMP_NUM_THREADS (" + std::to_string(c.requested) + " threads)";
        c.note = asked + " is more than " + std::to_string(max_threads_per_processor) + " threads per processor (" +
                 std::to_string(procs) + " processor" + (procs == 1 ? "" : "s") + " here); using " +
                 std::to_string(c.used) + " threads";
    }
    if (c.used < 1) c.used = 1;
    return c;
}

}  // namespace mdsl
