// Progress: silent when quiet, at most one line per 10 s when not on a terminal, and finish()
// writes the final state on a line of its own.
#include <catch2/catch.hpp>

#include <cstdio>
#include <string>

#include "mdsl/progress.hpp"

namespace {

std::string contents(std::FILE* f) {
    std::fflush(f);
    std::rewind(f);
    std::string s;
    char buf[512];
    std::size_t got;
    while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, got);
    return s;
}

}  // namespace

TEST_CASE("Progress to a file: final line only in a short run", "[progress]") {
    std::FILE* f = std::tmpfile();
    REQUIRE(f);
    mdsl::Progress progress(2.0, false, f);
    for (int step = 0; step <= 100000; ++step) progress.update(2.0 * step / 100000, 2e-5, std::uint64_t(step), 1250);
    CHECK(contents(f).empty());  // not a terminal: the first line comes after 10 s
    progress.finish();
    progress.finish();  // idempotent
    const std::string out = contents(f);
    CHECK(out.rfind("t = 2.0000 / 2.0000 s | dt 2.00e-05 s | step 100000 | ", 0) == 0);
    CHECK_THAT(out, Catch::Contains("steps/s | ") && Catch::Contains("particle-steps/s | elapsed 0:0"));
    CHECK(out.find('\r') == std::string::npos);
    CHECK(out.back() == '\n');
    CHECK(out.find('\n') == out.size() - 1);  // one line
    CHECK(progress.elapsed_s() >= 0);
    std::fclose(f);
}

TEST_CASE("Progress quiet writes nothing", "[progress]") {
    std::FILE* f = std::tmpfile();
    REQUIRE(f);
    mdsl::Progress progress(1.0, true, f);
    for (int step = 0; step < 1000; ++step) progress.update(step * 1e-3, 1e-3, std::uint64_t(step), 10);
    progress.finish();
    CHECK(contents(f).empty());
    std::fclose(f);
}
