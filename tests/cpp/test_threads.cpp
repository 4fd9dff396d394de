// The thread count of a run: what was asked for, capped at a few per processor with a note.
#include <catch2/catch.hpp>

#include <climits>

#include "mdsl/threads.hpp"

TEST_CASE("choose_threads keeps sane requests and caps absurd ones with a note", "[threads]") {
    // --threads N within the cap: used as given, no note.
    auto c = mdsl::choose_threads(3, /*processors=*/2, /*openmp_default=*/2);
    CHECK(c.used == 3);
    CHECK(c.requested == 3);
    CHECK(c.note.empty());
    c = mdsl::choose_threads(8, 2, 2);  // exactly 4 per processor
    CHECK(c.used == 8);
    CHECK(c.note.empty());

    // One more than the cap, far more, and the largest int: capped at 4 per processor, and the
    // note says what was asked, the processor count and what is used.
    for (const int asked : {9, 100000, INT_MAX}) {
        c = mdsl::choose_threads(asked, 2, 2);
        CHECK(c.used == 8);
        CHECK(c.requested == asked);
        CHECK_THAT(c.note, Catch::Contains("--threads " + std::to_string(asked)) &&
                               Catch::Contains("2 processors") && Catch::Contains("using 8 threads"));
    }

    // --threads 0: the OpenMP default (OMP_NUM_THREADS), capped the same way.
    c = mdsl::choose_threads(0, 16, 16);
    CHECK(c.used == 16);
    CHECK(c.note.empty());
    c = mdsl::choose_threads(0, 1, 100000);
    CHECK(c.used == 4);
    CHECK_THAT(c.note, Catch::Contains("OMP_NUM_THREADS") && Catch::Contains("1 processor here") &&
                           Catch::Contains("using 4 threads"));

    // Nonsense from the system never gives fewer than one thread.
    CHECK(mdsl::choose_threads(0, 0, 0).used == 1);
    CHECK(mdsl::choose_threads(5, 0, 1).used == 4);

    // A solver built without OpenMP runs on one thread, and says so when asked for more.
    c = mdsl::choose_threads(8, 4, 1, /*openmp=*/false);
    CHECK(c.used == 1);
    CHECK_THAT(c.note, Catch::Contains("without OpenMP"));
    CHECK(mdsl::choose_threads(0, 4, 1, false).note.empty());
    CHECK(mdsl::choose_threads(1, 4, 1, false).note.empty());

    // This machine: at least one processor, and the cap is 4 per processor.
    CHECK(mdsl::processor_count() >= 1);
    if (mdsl::openmp_enabled()) CHECK(mdsl::choose_threads(INT_MAX).used == 4 * mdsl::processor_count());
}
