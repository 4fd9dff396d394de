// The thread count of a run: --threads, else OMP_NUM_THREADS, else SLURM_CPUS_PER_TASK, else the
// cores; capped at a few per processor with a note.
#include <catch2/catch.hpp>

#include <climits>
#include <cstdlib>

#include "mdsl/threads.hpp"

namespace {
mdsl::ThreadEnvironment env(const char* omp, const char* slurm) { return mdsl::ThreadEnvironment{omp, slurm}; }
const mdsl::ThreadEnvironment unset = env("", "");
}  // namespace

TEST_CASE("choose_threads keeps sane requests and caps absurd ones with a note", "[threads]") {
    // --threads N within the cap: used as given, no note.
    auto c = mdsl::choose_threads(3, unset, /*processors=*/2);
    CHECK(c.used == 3);
    CHECK(c.requested == 3);
    CHECK(c.source == "--threads");
    CHECK(c.note.empty());
    c = mdsl::choose_threads(8, unset, 2);  // exactly 4 per processor
    CHECK(c.used == 8);
    CHECK(c.note.empty());

    // One more than the cap, far more, and the largest int: capped at 4 per processor, and the
    // note says what was asked, the processor count and what is used.
    for (const int asked : {9, 100000, INT_MAX}) {
        c = mdsl::choose_threads(asked, unset, 2);
        CHECK(c.used == 8);
        CHECK(c.requested == asked);
        CHECK_THAT(c.note, Catch::Contains("--threads " + std::to_string(asked)) &&
                               Catch::Contains("2 processors") && Catch::Contains("using 8 threads"));
    }

    // A default from the environment is capped the same way, and the note names the variable.
    c = mdsl::choose_threads(0, env("100000", ""), 1);
    CHECK(c.used == 4);
    CHECK_THAT(c.note, Catch::Contains("OMP_NUM_THREADS") && Catch::Contains("1 processor here") &&
                           Catch::Contains("using 4 threads"));
    c = mdsl::choose_threads(0, env("", "64"), 2);
    CHECK(c.used == 8);
    CHECK_THAT(c.note, Catch::Contains("SLURM_CPUS_PER_TASK (64 threads)"));

    // Nonsense from the system never gives fewer than one thread.
    CHECK(mdsl::choose_threads(0, unset, 0).used == 1);
    CHECK(mdsl::choose_threads(5, unset, 0).used == 4);

    // A solver built without OpenMP runs on one thread, and says so when asked for more.
    c = mdsl::choose_threads(8, unset, 4, /*openmp=*/false);
    CHECK(c.used == 1);
    CHECK_THAT(c.note, Catch::Contains("without OpenMP"));
    CHECK(mdsl::choose_threads(0, env("3", "5"), 4, false).note.empty());
    CHECK(mdsl::choose_threads(0, env("3", "5"), 4, false).used == 1);
    CHECK(mdsl::choose_threads(1, unset, 4, false).note.empty());

    // This machine: at least one processor, and the cap is 4 per processor.
    CHECK(mdsl::processor_count() >= 1);
    if (mdsl::openmp_enabled()) CHECK(mdsl::choose_threads(INT_MAX).used == 4 * mdsl::processor_count());
}

TEST_CASE("the default thread count: --threads, then OMP_NUM_THREADS, then SLURM_CPUS_PER_TASK, then the cores",
          "[threads]") {
    // Each source wins over every later one (counts chosen distinct, so a swapped order fails).
    auto c = mdsl::choose_threads(2, env("3", "5"), 16);
    CHECK(c.used == 2);
    CHECK(c.source == "--threads");
    c = mdsl::choose_threads(0, env("3", "5"), 16);
    CHECK(c.used == 3);
    CHECK(c.source == "OMP_NUM_THREADS");
    c = mdsl::choose_threads(0, env("", "5"), 16);
    CHECK(c.used == 5);
    CHECK(c.source == "SLURM_CPUS_PER_TASK");
    c = mdsl::choose_threads(0, unset, 16);
    CHECK(c.used == 16);
    CHECK(c.source == "cores");
    CHECK(c.note.empty());

    // OMP_NUM_THREADS as OpenMP spells it: a list per nesting level (the first is this level's),
    // blanks around the number.
    CHECK(mdsl::choose_threads(0, env("4,2", "5"), 16).used == 4);
    CHECK(mdsl::choose_threads(0, env(" 6 ", "5"), 16).used == 6);

    // A variable that holds no thread count is passed over for the next source, with a note.
    for (const char* bad : {"abc", "0", "-2", "1e3", "2x", " ", ","}) {
        c = mdsl::choose_threads(0, env(bad, "5"), 16);
        CHECK(c.used == 5);
        CHECK(c.source == "SLURM_CPUS_PER_TASK");
        CHECK_THAT(c.note, Catch::Contains("OMP_NUM_THREADS='" + std::string(bad) + "' is not a thread count"));
        c = mdsl::choose_threads(0, env("", bad), 16);
        CHECK(c.used == 16);
        CHECK(c.source == "cores");
        CHECK_THAT(c.note, Catch::Contains("SLURM_CPUS_PER_TASK='"));
    }
    // A count the processors cannot take is still the user's choice: capped, not passed over.
    c = mdsl::choose_threads(0, env("", "99"), 2);
    CHECK(c.used == 8);
    CHECK(c.source == "SLURM_CPUS_PER_TASK");

    // The process's own environment is what the default reads (restored afterwards).
    const char* omp_was = std::getenv("OMP_NUM_THREADS");
    const char* slurm_was = std::getenv("SLURM_CPUS_PER_TASK");
    const std::string omp_old = omp_was ? omp_was : "", slurm_old = slurm_was ? slurm_was : "";
    ::setenv("OMP_NUM_THREADS", "3", 1);
    ::setenv("SLURM_CPUS_PER_TASK", "2", 1);
    CHECK(mdsl::ThreadEnvironment::current().omp_num_threads == "3");
    CHECK(mdsl::choose_threads(0, mdsl::ThreadEnvironment::current(), 16).source == "OMP_NUM_THREADS");
    ::unsetenv("OMP_NUM_THREADS");
    CHECK(mdsl::choose_threads(0, mdsl::ThreadEnvironment::current(), 16).used == 2);
    ::unsetenv("SLURM_CPUS_PER_TASK");
    CHECK(mdsl::choose_threads(0, mdsl::ThreadEnvironment::current(), 16).source == "cores");
    if (omp_was) ::setenv("OMP_NUM_THREADS", omp_old.c_str(), 1);
    if (slurm_was) ::setenv("SLURM_CPUS_PER_TASK", slurm_old.c_str(), 1);
}

TEST_CASE("the wait policy: the user's OMP_WAIT_POLICY or GOMP_SPINCOUNT wins over mdsl's passive default",
          "[threads]") {
    const char* names[] = {"OMP_WAIT_POLICY", "GOMP_SPINCOUNT", mdsl::wait_policy_marker};
    std::string saved[3];
    bool had[3];
    for (int k = 0; k < 3; ++k) {
        const char* v = std::getenv(names[k]);
        had[k] = v != nullptr;
        saved[k] = v ? v : "";
        ::unsetenv(names[k]);
    }
    auto policy = [] {
        const auto w = mdsl::current_wait_policy();
        return w.value + " / " + w.source;
    };
    CHECK(policy() == "libgomp default / none");
    ::setenv("OMP_WAIT_POLICY", "passive", 1);
    ::setenv(mdsl::wait_policy_marker, "1", 1);  // as apply_wait_policy_default leaves it
    CHECK(policy() == "passive / mdsl default");
    ::unsetenv(mdsl::wait_policy_marker);
    ::setenv("OMP_WAIT_POLICY", "active", 1);
    CHECK(policy() == "active / OMP_WAIT_POLICY");
    ::setenv("GOMP_SPINCOUNT", "10000", 1);  // libgomp: GOMP_SPINCOUNT overrides the policy's count
    CHECK(policy() == "GOMP_SPINCOUNT=10000 / GOMP_SPINCOUNT");
    // A policy already set: apply_wait_policy_default returns without executing anything.
    char arg0[] = "not-a-program";
    char* argv[] = {arg0, nullptr};
    mdsl::apply_wait_policy_default(argv);
    CHECK(std::string(std::getenv("OMP_WAIT_POLICY")) == "active");
    for (int k = 0; k < 3; ++k) {
        if (had[k]) ::setenv(names[k], saved[k].c_str(), 1);
        else ::unsetenv(names[k]);
    }
}
