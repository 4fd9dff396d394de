// How many OpenMP threads a run uses: what --threads asked for, else OMP_NUM_THREADS, else Slurm's
// SLURM_CPUS_PER_TASK, else the cores this process may use; capped at a few per processor.
//
// Why a cap: libgomp builds a team's bookkeeping on the stack of the thread that starts it, so a
// team of 100 000 threads overflows the stack and the solver dies with a segfault before the
// first step; far fewer already fail to start for lack of memory. And more threads than
// processors never make this solver faster: every stage is split evenly over the particles or
// cells, so extra threads only take turns on the same cores. Four per processor still lets a
// user try oversubscription (hyperthreads are already counted as processors by OpenMP) and is
// far below what breaks.
#pragma once

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <limits>
#include <string>

#if defined(__linux__)
#include <unistd.h>
#endif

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
    int used = 1;        // threads the run starts with
    int requested = 0;   // what was asked for: --threads N, or the default below for 0
    std::string source;  // where `requested` came from: "--threads", "OMP_NUM_THREADS",
                         // "SLURM_CPUS_PER_TASK" or "cores"
    std::string note;    // why `used` differs from `requested`, or a variable that was ignored;
                         // empty when there is nothing to say
};

// Whether this solver was built with OpenMP (mdslc --no-openmp, MDSL_OPENMP=OFF: it was not).
constexpr bool openmp_enabled() {
#if defined(_OPENMP)
    return true;
#else
    return false;
#endif
}

// The environment variables the default thread count is read from; an unset variable is empty.
struct ThreadEnvironment {
    std::string omp_num_threads;      // OMP_NUM_THREADS: the user's own OpenMP setting
    std::string slurm_cpus_per_task;  // SLURM_CPUS_PER_TASK: what a Slurm job was given (-c N)

    static ThreadEnvironment current() {
        auto get = [](const char* name) {
            const char* v = std::getenv(name);
            return std::string(v ? v : "");
        };
        return ThreadEnvironment{get("OMP_NUM_THREADS"), get("SLURM_CPUS_PER_TASK")};
    }
};

namespace detail {
// The thread count a variable holds: its first comma-separated entry (OMP_NUM_THREADS may list
// one count per nesting level, as "4,2"), a whole number > 0 with optional blanks around it;
// 0 when it is not one (unset, empty, "abc", "0", "-2", "1e3"). Counts beyond INT_MAX read as
// INT_MAX, for the cap to deal with.
inline int thread_count_in(const std::string& text) {
    std::size_t k = 0;
    while (k < text.size() && std::isspace(static_cast<unsigned char>(text[k]))) ++k;
    long long v = 0;
    bool digits = false;
    while (k < text.size() && std::isdigit(static_cast<unsigned char>(text[k]))) {
        v = std::min<long long>(v * 10 + (text[k] - '0'), std::numeric_limits<int>::max());
        digits = true;
        ++k;
    }
    while (k < text.size() && std::isspace(static_cast<unsigned char>(text[k]))) ++k;
    if (!digits || (k < text.size() && text[k] != ',')) return 0;
    return int(v);
}
}  // namespace detail

// The thread count of a run. `requested` is --threads N; 0 (the default) takes, in this order,
//   1. OMP_NUM_THREADS, where set: the user's explicit OpenMP setting;
//   2. SLURM_CPUS_PER_TASK, where set: the cores a Slurm job step was given (srun -c N). Slurm
//      binds the task to them, but a job run without binding would otherwise start one thread
//      per core of the whole node and share the node with its neighbours' jobs;
//   3. the cores this process may run on (its affinity mask: taskset, cgroups, a batch system).
// A variable that holds no thread count (empty, "abc", "0") is passed over, with a note. The
// result is capped at max_threads_per_processor per processor, with a note saying so.
inline ThreadChoice choose_threads(int requested, const ThreadEnvironment& env = ThreadEnvironment::current(),
                                   int processors = processor_count(), bool openmp = openmp_enabled()) {
    ThreadChoice c;
    const int procs = processors > 0 ? processors : 1;
    std::string ignored;
    auto take = [&](const char* name, const std::string& value) {
        if (value.empty() || c.requested > 0) return;
        const int n = detail::thread_count_in(value);
        if (n > 0) {
            c.requested = n;
            c.source = name;
        } else {
            ignored += std::string(ignored.empty() ? "" : "; ") + name + "='" + value +
                       "' is not a thread count and was ignored";
        }
    };
    if (requested > 0) {
        c.requested = requested;
        c.source = "--threads";
    } else {
        take("OMP_NUM_THREADS", env.omp_num_threads);
        take("SLURM_CPUS_PER_TASK", env.slurm_cpus_per_task);
        if (c.requested == 0) {
            c.requested = procs;
            c.source = "cores";
        }
    }
    const bool from_option = requested > 0;
    if (!openmp) {
        c.used = 1;
        if (from_option && requested > 1)
            c.note = "--threads " + std::to_string(requested) + " has no effect: this solver was built without "
                     "OpenMP and runs on 1 thread";
        return c;
    }
    c.note = ignored;
    const long limit = long(max_threads_per_processor) * long(procs);
    c.used = c.requested;
    if (long(c.requested) > limit) {
        c.used = int(limit);
        const std::string asked = from_option ? "--threads " + std::to_string(c.requested)
                                              : c.source + " (" + std::to_string(c.requested) + " threads)";
        c.note += std::string(c.note.empty() ? "" : "; ") + asked + " is more than " +
                  std::to_string(max_threads_per_processor) + " threads per processor (" + std::to_string(procs) +
                  " processor" + (procs == 1 ? "" : "s") + " here); using " + std::to_string(c.used) + " threads";
    }
    if (c.used < 1) c.used = 1;
    return c;
}

// How idle OpenMP threads wait, and who chose it.
//
// libgomp's default (OMP_WAIT_POLICY unset) is to spin for about 300 000 iterations at every
// barrier before sleeping. A step of this solver has some 35 parallel regions (one per stage:
// the grid's counting sort, the reorder, the sweeps, the integrator's updates), so the threads
// never sleep. On a node where another CPU-bound process runs, a spinning thread keeps its core
// busy and its partner, sharing a core with the other process, waits a whole scheduler slice at
// every barrier: measured on a 2-core machine with one competing process, 2 threads took 4x as
// long as 1 (docs/design.md, "Threads"). A passive policy puts a waiting thread to
// sleep at once; it then wakes with the scheduler's credit of a thread that slept and the run
// keeps its speed-up. On a quiet node the cost is a futex wake per region, within the noise.
//
// libgomp reads its environment once, when it is loaded, before main and before any constructor
// of the program, so the solver cannot set the policy for itself in-process. Instead main() calls
// apply_wait_policy_default() first: when neither OMP_WAIT_POLICY nor GOMP_SPINCOUNT is set, it
// sets OMP_WAIT_POLICY=passive and executes the solver again (same pid, arguments and open
// files), with a marker so that it does so once. A policy the user set is never touched, and
// MDSL_WAIT_POLICY_DEFAULT=0 keeps libgomp's own default.
struct WaitPolicy {
    std::string value;   // "passive", "active", or GOMP_SPINCOUNT's value; "libgomp default"
    std::string source;  // "mdsl default", "OMP_WAIT_POLICY", "GOMP_SPINCOUNT", or "none"
};

constexpr const char* wait_policy_marker = "MDSL_WAIT_POLICY_DEFAULT";

// What the run's threads wait with, read from the environment (after apply_wait_policy_default).
inline WaitPolicy current_wait_policy() {
    auto get = [](const char* name) {
        const char* v = std::getenv(name);
        return std::string(v ? v : "");
    };
    const std::string policy = get("OMP_WAIT_POLICY"), spin = get("GOMP_SPINCOUNT");
    if (!policy.empty() && get(wait_policy_marker) == "1") return {policy, "mdsl default"};
    if (!spin.empty()) return {"GOMP_SPINCOUNT=" + spin, "GOMP_SPINCOUNT"};
    if (!policy.empty()) return {policy, "OMP_WAIT_POLICY"};
    return {"libgomp default", "none"};
}

// Called first thing in main(): see WaitPolicy. Returns only when no re-execution was needed (or
// it failed, in which case the run goes on with libgomp's default policy).
inline void apply_wait_policy_default(char** argv) {
#if defined(_OPENMP) && defined(__linux__)
    if (std::getenv(wait_policy_marker)) return;  // already done (or the user asked us not to)
    if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT")) return;  // the user's choice
    if (::setenv("OMP_WAIT_POLICY", "passive", 1) != 0 || ::setenv(wait_policy_marker, "1", 1) != 0) return;
    ::execv("/proc/self/exe", argv);
    // Still here: the exec failed (no /proc). Run on with what libgomp already chose.
    ::unsetenv("OMP_WAIT_POLICY");
    ::unsetenv(wait_policy_marker);
#else
    (void)argv;
#endif
}

}  // namespace mdsl
