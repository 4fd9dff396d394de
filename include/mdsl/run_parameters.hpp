// Run-time parameters: the solver's option --set NAME=VALUE (repeatable), for the parameters a
// scene marks \runtime{NAME} (docs/language.md). The generated code lists them in a table of
// RunParameterSpec (name, range rule, default, where the default is written); this header takes
// the --set arguments out of the command line (RunSettings), checks each against the table and
// its rule (the rule frontend/check.py checks \parameter values with), and gives the values of
// the run in the table's order. Every problem is a UsageError (exit status 1) that names the
// run-time parameters of the solver.
//
// A solver whose scene marks no parameter \runtime has no table and never includes this header;
// its command line refuses --set (cli.hpp).
#pragma once

#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "mdsl/cli.hpp"
#include "mdsl/config.hpp"

namespace mdsl {

// The range rules of frontend/check.py's _RULES, by the same names.
enum class RunRule { positive, nonnegative, courant, at_least_one, count };

struct RunParameterSpec {
    const char* name;
    RunRule rule;
    const char* requirement;  // the rule as a message reads it ("greater than 0 and at most 1")
    double default_value;     // the scene's value (written, or the model's default)
    const char* origin;       // where the scene gives it: "\parameter{alpha}{0.05} (line 9)" or "default ..."
};

// Whether v satisfies the rule, as frontend/check.py tests it (a count is also at most INT_MAX:
// the generated code holds it in an int).
inline bool satisfies(RunRule rule, double v) {
    switch (rule) {
        case RunRule::positive: return v > 0;
        case RunRule::nonnegative: return v >= 0;
        case RunRule::courant: return 0 < v && v <= 1;
        case RunRule::at_least_one: return v >= 1;
        case RunRule::count:
            return v >= 1 && v == std::floor(v) && v <= double(std::numeric_limits<int>::max());
    }
    return false;
}

// A whole-number run-time parameter (a count of steps) handed to a model's constructor: the model
// holds it as an int or as a real; either list-initialises from this without a narrowing
// conversion (the value, at most INT_MAX, is exact in both), as from the constexpr int a
// compile-time count is.
struct RunCount {
    int value;
    constexpr operator int() const { return value; }
    constexpr operator real() const { return static_cast<real>(value); }
};

namespace detail {

template <std::size_t N>
std::string run_parameter_names(const RunParameterSpec (&specs)[N]) {
    std::string out;
    for (std::size_t k = 0; k < N; ++k) out += (k ? ", " : "") + std::string(specs[k].name);
    return out;
}

// Whether text is a number as a scene writes one (frontend/check.py's _NUMBER): ASCII digits, an
// optional sign, point and exponent; no spaces, hex, inf or nan, which strtod would also take.
inline bool plain_number(const std::string& text) {
    std::size_t i = 0, n = text.size();
    auto digits = [&] {
        const std::size_t start = i;
        while (i < n && text[i] >= '0' && text[i] <= '9') ++i;
        return i - start;
    };
    if (i < n && (text[i] == '+' || text[i] == '-')) ++i;
    std::size_t mantissa = digits();
    if (i < n && text[i] == '.') {
        ++i;
        mantissa += digits();
    }
    if (mantissa == 0) return false;
    if (i < n && (text[i] == 'e' || text[i] == 'E')) {
        ++i;
        if (i < n && (text[i] == '+' || text[i] == '-')) ++i;
        if (digits() == 0) return false;
    }
    return i == n;
}

inline std::string shortest_number(double v) {
    char buf[32];
    for (int digits = 1; digits <= 17; ++digits) {
        std::snprintf(buf, sizeof buf, "%.*g", digits, v);
        if (std::strtod(buf, nullptr) == v) break;
    }
    return buf;
}

}  // namespace detail

// The --help section of a solver with run-time parameters (SolverInfo::run_parameters_help).
template <std::size_t N>
std::string run_parameters_help(const RunParameterSpec (&specs)[N]) {
    std::string h = "Run-time parameters (the scene's \\runtime; give each as --set NAME=VALUE, repeatable):\n";
    for (const RunParameterSpec& s : specs) {
        std::string left = "  --set " + std::string(s.name) + "=" + (s.rule == RunRule::count ? "N" : "X");
        if (left.size() < 21) left.resize(21, ' ');
        else left += "  ";
        const std::string origin = s.origin;  // "default 0.1 (no \parameter{delta})" or the command
        h += left + s.requirement + " (" +
             (origin.rfind("default", 0) == 0 ? origin
                                              : "default " + detail::shortest_number(s.default_value) + ": " + origin) +
             ")\n";
    }
    return h + "  The values of the run are printed in the banner, written to --stats (\"parameters\") and\n"
               "  as attributes of every HDF5 snapshot (one double each, named after the parameter)\n\n";
}

// The command line without its --set arguments (for parse_run_options), and the settings, in
// the order given: "--set NAME=VALUE" or "--set=NAME=VALUE".
class RunSettings {
public:
    RunSettings(int argc, char** argv) {
        for (int a = 0; a < argc; ++a) {
            const std::string arg = argv[a];
            if (a > 0 && arg == "--set") {
                if (a + 1 >= argc || std::string(argv[a + 1]).rfind("--", 0) == 0)
                    throw UsageError("--set needs a value: --set NAME=VALUE");
                settings_.emplace_back(argv[++a]);
            } else if (a > 0 && arg.rfind("--set=", 0) == 0) {
                settings_.push_back(arg.substr(6));
            } else {
                rest_.push_back(argv[a]);
            }
        }
        rest_.push_back(nullptr);
    }
    RunSettings(const RunSettings&) = delete;  // rest_ points into argv
    RunSettings& operator=(const RunSettings&) = delete;

    int argc() const { return static_cast<int>(rest_.size()) - 1; }
    char** argv() const { return const_cast<char**>(rest_.data()); }

    // The value of every parameter of `specs`, in their order: the last --set of it, else its
    // default. Checks every setting; records the values in info.parameters (for the banner, the
    // stats JSON and the snapshots' attributes).
    template <std::size_t N>
    std::vector<double> values(const RunParameterSpec (&specs)[N], SolverInfo& info) const {
        std::vector<double> out;
        for (const RunParameterSpec& s : specs) out.push_back(s.default_value);
        const std::string names = detail::run_parameter_names(specs);
        for (const std::string& setting : settings_) {
            const std::size_t eq = setting.find('=');
            const std::string name = setting.substr(0, eq);
            if (eq == std::string::npos || name.empty())
                throw UsageError("--set expects NAME=VALUE, got '" + setting + "' (run-time parameters: " + names + ")");
            std::size_t k = 0;
            while (k < N && name != specs[k].name) ++k;
            if (k == N) {
                std::string best;
                std::size_t best_d = std::string::npos;
                for (const RunParameterSpec& s : specs) {
                    const std::size_t d = detail::edit_distance(name, s.name);
                    if (d < best_d) best_d = d, best = s.name;
                }
                std::string msg = "--set: '" + name + "' is not a run-time parameter of this solver";
                if (best_d <= std::max<std::size_t>(2, name.size() / 3)) msg += "; did you mean '" + best + "'?";
                throw UsageError(msg + " (run-time parameters: " + names +
                                 "; the scene makes a \\parameter one with \\runtime{name})");
            }
            out[k] = parse(specs[k], setting.substr(eq + 1));
        }
        info.parameters.clear();
        for (std::size_t k = 0; k < N; ++k) info.parameters.emplace_back(specs[k].name, out[k]);
        return out;
    }

private:
    static double parse(const RunParameterSpec& s, const std::string& text) {
        const std::string opt = "--set " + std::string(s.name);
        errno = 0;
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        const bool number = detail::plain_number(text) && end == text.c_str() + text.size();
        if (!number || !std::isfinite(v) || (errno == ERANGE && std::abs(v) > 1))
            throw UsageError(opt + " expects a finite number, got '" + text + "'");
        if (errno == ERANGE && v != 0)
            throw UsageError(opt + "=" + text + " is too small to compute with (below the smallest normal double)");
        if (!satisfies(s.rule, v))
            throw UsageError(opt + " must be " + s.requirement + ", got " + text +
                             (s.rule == RunRule::count && v > double(std::numeric_limits<int>::max())
                                  ? " (at most " + std::to_string(std::numeric_limits<int>::max()) + ")"
                                  : std::string()));
        return v;
    }

    std::vector<std::string> settings_;
    std::vector<const char*> rest_;
};

}  // namespace mdsl
