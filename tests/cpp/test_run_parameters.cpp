// Run-time parameters (include/mdsl/run_parameters.hpp): --set taken out of the command line, the
// values checked against the compiler's range rules, the defaults kept, the help section.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "mdsl/run_parameters.hpp"

namespace {

const mdsl::RunParameterSpec specs[] = {
    {"alpha", mdsl::RunRule::nonnegative, "0 or more", 0.01, "default 0.01 (no \\parameter{alpha})"},
    {"cfl", mdsl::RunRule::courant, "greater than 0 and at most 1", 0.2, "\\parameter{cfl}{0.2} (line 9)"},
    {"verlet_every", mdsl::RunRule::count, "a whole number, 1 or more", 40, "default 40 (no \\parameter{verlet_every})"},
};

struct Args {
    std::vector<std::string> text;
    std::vector<char*> argv;
    explicit Args(std::vector<std::string> a) : text(std::move(a)) {
        text.insert(text.begin(), "./solver");
        for (auto& s : text) argv.push_back(s.data());
        argv.push_back(nullptr);
    }
    int argc() const { return int(text.size()); }
};

std::vector<double> values(std::vector<std::string> args, mdsl::SolverInfo& info) {
    Args a(std::move(args));
    const mdsl::RunSettings settings(a.argc(), a.argv.data());
    return settings.values(specs, info);
}

std::string error_of(std::vector<std::string> args) {
    mdsl::SolverInfo info{};
    try {
        values(std::move(args), info);
    } catch (const mdsl::UsageError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST_CASE("satisfies: the rules of frontend/check.py at their edges", "[run_parameters]") {
    using mdsl::RunRule;
    CHECK(mdsl::satisfies(RunRule::positive, 1e-300));
    CHECK_FALSE(mdsl::satisfies(RunRule::positive, 0.0));
    CHECK(mdsl::satisfies(RunRule::nonnegative, 0.0));
    CHECK_FALSE(mdsl::satisfies(RunRule::nonnegative, -1e-300));
    CHECK(mdsl::satisfies(RunRule::courant, 1.0));
    CHECK_FALSE(mdsl::satisfies(RunRule::courant, 1.0000000000000002));
    CHECK_FALSE(mdsl::satisfies(RunRule::courant, 0.0));
    CHECK(mdsl::satisfies(RunRule::at_least_one, 1.0));
    CHECK_FALSE(mdsl::satisfies(RunRule::at_least_one, 0.9999999999999999));
    CHECK(mdsl::satisfies(RunRule::count, 3.0));
    CHECK_FALSE(mdsl::satisfies(RunRule::count, 2.5));
    CHECK_FALSE(mdsl::satisfies(RunRule::count, 0.0));
    CHECK_FALSE(mdsl::satisfies(RunRule::count, 3e9));  // more than an int holds
}

TEST_CASE("RunSettings: --set leaves the command line, defaults stay, the last one wins", "[run_parameters]") {
    Args a({"--out", "x", "--set", "cfl=0.1", "--quiet", "--set=alpha=0.5", "--set", "alpha=0.25"});
    const mdsl::RunSettings settings(a.argc(), a.argv.data());
    REQUIRE(settings.argc() == 4);
    CHECK(std::string(settings.argv()[0]) == "./solver");
    CHECK(std::string(settings.argv()[1]) == "--out");
    CHECK(std::string(settings.argv()[2]) == "x");
    CHECK(std::string(settings.argv()[3]) == "--quiet");
    CHECK(settings.argv()[4] == nullptr);
    mdsl::SolverInfo info{};
    CHECK(settings.values(specs, info) == std::vector<double>{0.25, 0.1, 40});
    REQUIRE(info.parameters.size() == 3);
    CHECK(info.parameters[0] == std::pair<std::string, double>{"alpha", 0.25});
    CHECK(info.parameters[2] == std::pair<std::string, double>{"verlet_every", 40});
}

TEST_CASE("RunSettings: bad settings are usage errors that name the parameters", "[run_parameters]") {
    CHECK(error_of({"--set", "alhpa=1"}) ==
          "--set: 'alhpa' is not a run-time parameter of this solver; did you mean 'alpha'? (run-time parameters: "
          "alpha, cfl, verlet_every; the scene makes a \\parameter one with \\runtime{name})");
    CHECK(error_of({"--set", "=1"}).rfind("--set expects NAME=VALUE, got '=1'", 0) == 0);
    CHECK(error_of({"--set", "cfl=0x1p-3"}) == "--set cfl expects a finite number, got '0x1p-3'");
    CHECK(error_of({"--set", "cfl=nan"}) == "--set cfl expects a finite number, got 'nan'");
    CHECK(error_of({"--set", "cfl="}) == "--set cfl expects a finite number, got ''");
    CHECK(error_of({"--set", "cfl= 0.1"}) == "--set cfl expects a finite number, got ' 0.1'");
    CHECK(error_of({"--set", "cfl=.5e"}) == "--set cfl expects a finite number, got '.5e'");
    CHECK(error_of({"--set", "cfl=inf"}) == "--set cfl expects a finite number, got 'inf'");
    CHECK(error_of({"--set", "cfl=.5", "--set", "alpha=+1E-2", "--set", "verlet_every=2."}).empty());
    CHECK(error_of({"--set", "cfl=2"}) == "--set cfl must be greater than 0 and at most 1, got 2");
    CHECK(error_of({"--set", "verlet_every=1.5"}) == "--set verlet_every must be a whole number, 1 or more, got 1.5");
    CHECK(error_of({"--set", "alpha=1e-320"}).find("too small") != std::string::npos);
    CHECK(error_of({"--set"}) == "--set needs a value: --set NAME=VALUE");
    CHECK(error_of({"--set", "--quiet"}) == "--set needs a value: --set NAME=VALUE");
}

TEST_CASE("run_parameters_help lists each parameter with its rule and default", "[run_parameters]") {
    const std::string h = mdsl::run_parameters_help(specs);
    CHECK(h.find("  --set alpha=X      0 or more (default 0.01 (no \\parameter{alpha}))\n") != std::string::npos);
    CHECK(h.find("  --set cfl=X        greater than 0 and at most 1 (default 0.2: \\parameter{cfl}{0.2} (line 9))\n") !=
          std::string::npos);
    CHECK(h.find("  --set verlet_every=N  a whole number, 1 or more") != std::string::npos);
}

TEST_CASE("a solver without run-time parameters refuses --set", "[run_parameters]") {
    const mdsl::SolverInfo info{"./s", "s", "s.mdsl", 2, 1.0, 0.1, "out", {}, {}};
    Args a({"--set", "alpha=1"});
    try {
        mdsl::parse_run_options(a.argc(), a.argv.data(), info);
        FAIL("no error");
    } catch (const mdsl::UsageError& e) {
        CHECK(std::string(e.what()).rfind("--set: this solver has no run-time parameters", 0) == 0);
    }
}
