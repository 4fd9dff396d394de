// Command-line parsing of generated solvers: defaults, both value forms, and usage errors that
// say what to fix.
#include <catch2/catch.hpp>

#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "mdsl/cli.hpp"

namespace {

const mdsl::SolverInfo info{"./dam_break", "dam_break", "examples/dam_break.mdsl", 2, 2.0, 0.02, "out/dam_break", {}, {}};

std::optional<mdsl::RunOptions> parse(std::vector<std::string> args, const mdsl::SolverInfo& si = info) {
    args.insert(args.begin(), si.program);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    return mdsl::parse_run_options(int(args.size()), argv.data(), si);
}

std::string usage_error(std::vector<std::string> args) {
    try {
        parse(std::move(args));
    } catch (const mdsl::UsageError& e) {
        return e.what();
    }
    return "(no error)";
}

}  // namespace

TEST_CASE("CLI defaults come from the scene", "[cli]") {
    const auto o = parse({});
    REQUIRE(o);
    CHECK(o->t_end == 2.0);
    CHECK(o->every == 0.02);
    CHECK(o->out_dir == "out/dam_break");
    CHECK(o->csv_path.empty());
    CHECK(o->csv_fields.empty());
    CHECK(o->threads == 0);
    CHECK(o->stats_path.empty());
    CHECK_FALSE(o->quiet);
}

TEST_CASE("CLI accepts '--opt value' and '--opt=value'", "[cli]") {
    const auto o = parse({"--t-end=3.5", "--every", "0.5", "--out", "results", "--csv=run.csv", "--csv-fields",
                          "vx, p,speed", "--threads=4", "--stats", "stats.json", "--quiet"});
    REQUIRE(o);
    CHECK(o->t_end == 3.5);
    CHECK(o->every == 0.5);
    CHECK(o->out_dir == "results");
    CHECK(o->csv_path == "run.csv");
    CHECK(o->csv_fields == std::vector<std::string>{"vx", "p", "speed"});
    CHECK(o->threads == 4);
    CHECK(o->stats_path == "stats.json");
    CHECK(o->quiet);
    CHECK(parse({"--t-end", "1e-3", "--t-end", "7"})->t_end == 7.0);  // the last one wins
}

TEST_CASE("CLI --max-steps caps the steps of a run (for benchmarks), and 0 and negatives are refused", "[cli]") {
    CHECK(parse({})->max_steps == 0);  // no limit unless asked
    CHECK(parse({"--max-steps", "250"})->max_steps == 250);
    CHECK_THAT(usage_error({"--max-steps", "0"}), Catch::Contains("at least 1"));
    CHECK_THAT(usage_error({"--max-steps", "-3"}), Catch::Contains("at least 1"));
    CHECK_THAT(usage_error({"--max-steps", "2.5"}), Catch::Contains("whole number"));
}

TEST_CASE("CLI refuses an absurd number of output times, saying the number, the limit and the way out", "[cli]") {
    // --every 1e-300 took 1e-300 s steps forever, writing a snapshot each.
    CHECK_THAT(usage_error({"--every", "1e-300"}),
               Catch::Contains("--every 1e-300") && Catch::Contains("--t-end 2 (the scene's \\endtime)") &&
                   Catch::Contains("2e+300 output times") && Catch::Contains("limit is 100000") &&
                   Catch::Contains("--max-snapshots N"));
    CHECK_THAT(usage_error({"--t-end", "1e6"}),
               Catch::Contains("--every 0.02 (the scene's \\output)") && Catch::Contains("50000001 output times"));
    CHECK_THAT(usage_error({"--every", "1e-307", "--t-end", "1e10"}), Catch::Contains("more than 1e308 output times"));
    CHECK_THAT(usage_error({"--every", "4.9e-324"}), Catch::Contains("too small to compute with"));
    // At the limit it runs; above, the limit can be raised.
    CHECK(parse({"--every", "0.001", "--t-end", "99.999"}));
    CHECK_THAT(usage_error({"--every", "0.001", "--t-end", "100"}), Catch::Contains("100001 output times"));
    const auto raised = parse({"--every", "0.001", "--t-end", "100", "--max-snapshots", "200000"});
    REQUIRE(raised);
    CHECK(raised->max_snapshots == 200000);
    CHECK_THAT(usage_error({"--max-snapshots", "0"}), Catch::Contains("at least 1"));
    CHECK_THAT(usage_error({"--max-snapshots", "-5"}), Catch::Contains("at least 1"));
    // The scene's own values are checked too (a solver built from a scene with a tiny \output).
    const mdsl::SolverInfo tiny{"./s", "s", "s.mdsl", 2, 1.0, 1e-300, "out", {}, {}};
    try {
        parse({}, tiny);
        FAIL("no error");
    } catch (const mdsl::UsageError& e) {
        CHECK_THAT(std::string(e.what()), Catch::Contains("(the scene's \\output)") && Catch::Contains("1e+300"));
    }
}

TEST_CASE("CLI usage errors say what to fix", "[cli]") {
    CHECK_THAT(usage_error({"--t-ned", "1"}), Catch::Contains("unknown option '--t-ned'") && Catch::Contains("'--t-end'"));
    CHECK_THAT(usage_error({"--evry=1"}), Catch::Contains("did you mean '--every'"));
    CHECK_THAT(usage_error({"--frobnicate"}), Catch::Contains("unknown option") && !Catch::Contains("did you mean"));
    CHECK_THAT(usage_error({"--t-end"}), Catch::Contains("--t-end needs a value"));
    CHECK_THAT(usage_error({"--out", "--quiet"}), Catch::Contains("--out needs a value"));
    CHECK_THAT(usage_error({"--every="}), Catch::Contains("--every needs a value"));
    CHECK_THAT(usage_error({"--t-end", "abc"}), Catch::Contains("expects a number") && Catch::Contains("'abc'"));
    CHECK_THAT(usage_error({"--t-end", "2s"}), Catch::Contains("expects a number"));
    CHECK_THAT(usage_error({"--t-end", "nan"}), Catch::Contains("expects a number"));
    CHECK_THAT(usage_error({"--t-end", "0"}), Catch::Contains("--t-end must be greater than 0"));
    CHECK_THAT(usage_error({"--every", "-1"}), Catch::Contains("--every must be greater than 0"));
    CHECK_THAT(usage_error({"--threads", "-1"}), Catch::Contains("--threads must be 0"));
    CHECK_THAT(usage_error({"--threads", "2.5"}), Catch::Contains("whole number"));
    CHECK_THAT(usage_error({"--threads", "-99999999999999999999"}), Catch::Contains("--threads must be 0"));
    // Counts beyond int are not an error here: the run caps every request (threads.hpp) and says so.
    CHECK(parse({"--threads", "99999999999999999999"})->threads == std::numeric_limits<int>::max());
    CHECK(parse({"--threads", "2000000"})->threads == 2000000);
    CHECK_THAT(usage_error({"--csv", "a.csv", "--csv-fields", "vz"}),
               Catch::Contains("'vz'") && Catch::Contains("3D") && Catch::Contains("vx, vy, p, speed, kind"));
    CHECK_THAT(usage_error({"--csv", "a.csv", "--csv-fields", "vx,,p"}), Catch::Contains("empty entry"));
    CHECK_THAT(usage_error({"--csv-fields", "vx"}), Catch::Contains("without --csv"));
    CHECK_THAT(usage_error({"--quiet=yes"}), Catch::Contains("--quiet takes no value"));
    CHECK_THAT(usage_error({"scene.mdsl"}), Catch::Contains("unexpected argument 'scene.mdsl'"));
    // 3D scenes allow vz.
    mdsl::SolverInfo info3 = info;
    info3.dim = 3;
    CHECK(parse({"--csv", "a.csv", "--csv-fields", "vz"}, info3)->csv_fields == std::vector<std::string>{"vz"});
}

TEST_CASE("CLI --help prints everything and asks the caller to exit", "[cli]") {
    std::ostringstream captured;
    std::streambuf* saved = std::cout.rdbuf(captured.rdbuf());
    const auto o = parse({"--t-end", "5", "--help"});
    const auto o2 = parse({"-h"});
    std::cout.rdbuf(saved);
    CHECK_FALSE(o);
    CHECK_FALSE(o2);
    const std::string help = captured.str();
    for (const char* s : {"Usage: ./dam_break", "dam_break", "examples/dam_break.mdsl", "--t-end", "--every", "--out",
                          "--csv ", "--csv-fields", "--threads", "--stats", "--quiet", "--help", "default: 2)",
                          "default: 0.02)", "default: out/dam_break)", "ParaView", "XDMF", ".h5", "t,id,x,y,rho",
                          "vx, vy, p, speed, kind", "Exit status", "0 ", "1 ", "3 ", "/fluid", "/walls",
                          "connectivity", "'XDMF Reader'", "'Xdmf3ReaderT'", "dam_break_NNNNN.xmf",
                          "OMP_NUM_THREADS, Slurm's\n                     SLURM_CPUS_PER_TASK, the cores"})
        CHECK_THAT(help, Catch::Contains(s));
}
