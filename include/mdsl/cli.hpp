// Command line of a generated solver.
//
// The scene fixes the physics; the command line only says how long to run and what to write, so
// a compiled solver can be rerun without recompiling. Every mistake is reported with what to fix
// (the closest option name for a typo, the allowed CSV fields, ...), and --help documents every
// option with its default, the output files and the exit statuses.
#pragma once

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "mdsl/io/csv.hpp"

namespace mdsl {

struct RunOptions {
    double t_end;
    double every;
    std::string out_dir;
    std::string csv_path;                 // empty: no CSV
    std::vector<std::string> csv_fields;  // extra CSV columns, validated
    int threads = 0;                      // 0: the default (threads.hpp choose_threads)
    std::string stats_path;               // empty: no statistics file
    bool quiet = false;
    std::uint64_t max_snapshots = 100000;  // --max-snapshots: the most output times a run may have
    std::uint64_t max_steps = 0;           // --max-steps: stop after this many steps; 0 = no limit
    double checkpoint_every = 0;           // --checkpoint-every: simulated seconds between checkpoints; 0 = none
    double checkpoint_wall = 0;            // --checkpoint-wall: wall seconds between checkpoints; 0 = none
    std::string checkpoint_path{};         // --checkpoint: where checkpoints go (default DIR/SCENE_checkpoint.h5)
    std::string restart_path{};            // --restart: the checkpoint to continue; empty = a new run
    int compress = 0;                      // --compress: deflate level of snapshots and checkpoints; 0 = none
};

// What the generated solver knows about itself; t_end, every and out_dir are the defaults.
struct SolverInfo {
    std::string program, scene_name, scene_file;
    int dim;
    double t_end, every;
    std::string out_dir;
    // Run-time parameters (\runtime, include/mdsl/run_parameters.hpp): their section of --help,
    // and the values of the run (name, value) once read; both empty for a solver with none.
    std::string run_parameters_help;
    std::vector<std::pair<std::string, double>> parameters;
};

class UsageError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

namespace detail {

inline std::string format_number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

inline std::string join(const std::vector<std::string>& items, const char* sep) {
    std::string out;
    for (const std::string& s : items) out += (out.empty() ? "" : sep) + s;
    return out;
}

// Levenshtein distance, for "did you mean" suggestions.
inline std::size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diag = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
            diag = up;
        }
    }
    return row[b.size()];
}

struct OptionSpec {
    const char* name;
    const char* metavar;  // nullptr: a flag without value
};

inline const std::vector<OptionSpec>& option_specs() {
    static const std::vector<OptionSpec> specs = {
        {"--t-end", "T"},        {"--every", "DT"},        {"--out", "DIR"},  {"--csv", "FILE"},
        {"--csv-fields", "LIST"}, {"--threads", "N"},       {"--stats", "FILE.json"},
        {"--quiet", nullptr},     {"--max-snapshots", "N"}, {"--max-steps", "N"},
        {"--checkpoint-every", "T"}, {"--checkpoint-wall", "S"}, {"--checkpoint", "FILE.h5"},
        {"--restart", "FILE.h5"}, {"--compress", "LEVEL"}, {"--help", nullptr},
    };
    return specs;
}

inline double parse_positive(const std::string& opt, const std::string& text) {
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || (errno == ERANGE && std::abs(v) > 1) || !std::isfinite(v))
        throw UsageError(opt + " expects a number in seconds, got '" + text + "' (e.g. " + opt + " 0.5)");
    if (errno == ERANGE && v != 0)  // below the smallest normal double: no time step could resolve it
        throw UsageError(opt + " " + text + " is too small to compute with (below 1e-307 s)");
    if (!(v > 0)) throw UsageError(opt + " must be greater than 0, got " + text);
    return v;
}

// Any whole number >= 0; a count beyond int (or beyond what strtol reads) is kept as INT_MAX:
// the run caps it at a few threads per processor anyway and says so (threads.hpp).
inline int parse_threads(const std::string& text) {
    errno = 0;
    char* end = nullptr;
    const long v = std::strtol(text.c_str(), &end, 10);
    if (text.empty() || end != text.c_str() + text.size())
        throw UsageError("--threads expects a whole number, got '" + text + "' (0 = the default: OMP_NUM_THREADS, SLURM_CPUS_PER_TASK or the cores)");
    if (v < 0) throw UsageError("--threads must be 0 (the default) or more, got " + text);
    if (errno == ERANGE || v > long(std::numeric_limits<int>::max())) return std::numeric_limits<int>::max();
    return int(v);
}

inline std::uint64_t parse_count(const std::string& opt, const std::string& text) {
    errno = 0;
    char* end = nullptr;
    const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
    if (text.empty() || text[0] == '-' || end != text.c_str() + text.size() || errno == ERANGE || v == 0)
        throw UsageError(opt + " expects a whole number of at least 1, got '" + text + "'");
    return std::uint64_t(v);
}

// A run writes output at t = 0, every `every` seconds and at t_end, and its steps are cut to land
// on each of these times; so the number of output times bounds how many steps the run takes at
// least, even with no output files. An absurd number (--every 1e-300 gave 1e-300 s steps, a
// snapshot each, forever) is refused with the number, the limit and how to raise it.
inline void check_output_count(const RunOptions& o, bool every_given, bool t_end_given) {
    const double n = std::ceil(o.t_end / o.every) + 1;
    if (n <= double(o.max_snapshots)) return;
    char count[64];
    if (std::isfinite(n))
        std::snprintf(count, sizeof count, n < 1e15 ? "%.0f" : "%.3g", n);
    else
        std::snprintf(count, sizeof count, "more than 1e308");
    const std::string every = "--every " + format_number(o.every) + (every_given ? "" : " (the scene's \\output)");
    const std::string t_end = "--t-end " + format_number(o.t_end) + (t_end_given ? "" : " (the scene's \\endtime)");
    throw UsageError(every + " with " + t_end + " means " + count +
                     " output times, and every step would be cut to land on them; the limit is " +
                     std::to_string(o.max_snapshots) +
                     ": give a larger --every or a smaller --t-end, or raise the limit with --max-snapshots N");
}

inline std::vector<std::string> parse_fields(const std::string& text, int dim) {
    std::vector<std::string> fields;
    std::size_t start = 0;
    for (;;) {
        const std::size_t comma = text.find(',', start);
        std::string f = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        const auto b = f.find_first_not_of(" \t"), e = f.find_last_not_of(" \t");
        f = b == std::string::npos ? "" : f.substr(b, e - b + 1);
        if (f.empty())
            throw UsageError("--csv-fields has an empty entry in '" + text + "'; give a comma-separated list from: " +
                             join(CsvWriter::available_fields(dim), ", "));
        fields.push_back(f);
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    const std::vector<std::string> available = CsvWriter::available_fields(dim);
    for (std::size_t k = 0; k < fields.size(); ++k) {
        const std::string& f = fields[k];
        if (std::find(available.begin(), available.end(), f) == available.end()) {
            const std::string hint = f == "vz" && dim == 2 ? " ('vz' needs a 3D scene)" : "";
            throw UsageError("--csv-fields: unknown field '" + f + "'" + hint + "; available in " +
                             std::to_string(dim) + "D: " + join(available, ", "));
        }
        if (std::find(fields.begin(), fields.begin() + std::ptrdiff_t(k), f) != fields.begin() + std::ptrdiff_t(k))
            throw UsageError("--csv-fields: field '" + f + "' is listed twice");
    }
    return fields;
}

}  // namespace detail

// Where checkpoints go unless --checkpoint says: beside the snapshots, or in the working
// directory for a run without them.
inline std::string default_checkpoint_path(const RunOptions& o, const SolverInfo& info) {
    const std::string name = info.scene_name + "_checkpoint.h5";
    return o.out_dir.empty() ? name : o.out_dir + "/" + name;
}

inline std::string help_text(const SolverInfo& info) {
    const std::string fields = detail::join(CsvWriter::available_fields(info.dim), ", ");
    const std::string fixed = info.dim == 3 ? "t,id,x,y,z,rho" : "t,id,x,y,rho";
    std::string h;
    h += "Usage: " + info.program + " [options]\n\n";
    h += "Weakly-compressible SPH solver for scene '" + info.scene_name + "' (" + info.scene_file + ", " +
         std::to_string(info.dim) + "D), generated by mdsl.\n\n";
    h += "Options (give values as '--opt value' or '--opt=value'):\n";
    h += "  --t-end T          simulated end time in seconds (default: " + detail::format_number(info.t_end) + ")\n";
    h += "  --every DT         write a snapshot every DT seconds of simulated time (default: " +
         detail::format_number(info.every) + ")\n";
    h += "  --out DIR          directory for HDF5 snapshots and the XDMF index, '' for none (default: " +
         info.out_dir + ")\n";
    h += "  --csv FILE         also write fluid particles to a CSV file (default: none)\n";
    h += "  --csv-fields LIST  extra CSV columns, comma-separated, from: " + fields + " (default: none)\n";
    h += "  --threads N        OpenMP threads; 0 = the first of: OMP_NUM_THREADS, Slurm's\n"
         "                     SLURM_CPUS_PER_TASK, the cores this process may use; at most 4 per core\n"
         "                     are used; --stats records the count and where it came from (default: 0)\n";
    h += "  --stats FILE.json  write run statistics (steps, timings, particle counts, where fluid left the\n"
         "                     domain, fluid that passed through walls, and with a fixed time step how\n"
         "                     often it exceeded the CFL limit) as JSON (default: none)\n";
    h += "  --quiet            no progress line on stderr (default: progress shown)\n";
    h += "  --max-snapshots N  the most output times (t_end/every + 1) a run may have: steps are cut to\n"
         "                     land on each, so a tiny --every is refused rather than run (default: 100000)\n";
    h += "  --max-steps N      stop after N time steps even before the end time (for benchmarks: the\n"
         "                     stats' t_end is then the time reached) (default: no limit)\n";
    h += "  --checkpoint-every T  write a checkpoint every T seconds of simulated time (default: none)\n";
    h += "  --checkpoint-wall S   write a checkpoint every S seconds of wall time (default: none)\n";
    h += "  --checkpoint FILE.h5  where checkpoints go (default: DIR/" + info.scene_name +
         "_checkpoint.h5, or\n"
         "                     ./" + info.scene_name + "_checkpoint.h5 with --out ''); each replaces the one before,\n"
         "                     written under FILE.h5.tmp and renamed, so a kill leaves the last one whole\n";
    h += "  --restart FILE.h5  continue the run a checkpoint holds: give the same --out, --csv,\n"
         "                     --csv-fields and --every as the run that wrote it (--t-end may be later);\n"
         "                     its snapshots after the checkpoint are replaced, its CSV file cut back\n"
         "                     and continued: the result equals an uninterrupted run's bit for bit\n";
    h += "  --compress LEVEL   chunk and compress (deflate, 1-9) the snapshots' and checkpoints' datasets;\n"
         "                     every HDF5 reader (h5py, ParaView) reads them as they are (default: 0, none)\n";
    h += "  -h, --help         show this help and exit\n\n";
    h += info.run_parameters_help;
    h += "Signals:\n";
    h += "  SIGTERM, SIGINT    finish the step, write a checkpoint (--checkpoint), exit with status 5;\n"
         "                     a second SIGINT stops at once (the outputs written so far stay readable)\n";
    h += "  SIGUSR1            write a checkpoint after the step and go on\n"
         "  Under Slurm: sbatch --signal=B:TERM@120 sends SIGTERM 2 minutes before the time limit\n\n";
    h += "Outputs:\n";
    h += "  DIR/" + info.scene_name + "_NNNNN.h5  one HDF5 file per snapshot (00000 = the start): groups /fluid and\n";
    h += "      /walls, each with its particles in id order: position, velocity (n x 3, z = 0 in 2D),\n";
    h += "      density, pressure, id, kind (0 fluid, 1 wall), connectivity (0..n-1, one vertex cell per\n";
    h += "      particle); attributes time, step, dim. Output times are DT multiples as written: 0.7,\n";
    h += "      not 0.7000000000000001\n";
    h += "  DIR/" + info.scene_name + ".xdmf      the whole run for ParaView: two time series, fluid and walls.\n";
    h += "      Open it with";
    h += " 'XDMF Reader' (blocks fluid and walls) or 'Xdmf3ReaderT' (Block 0 fluid,\n";
    h += "      Block 1 walls); 'Xdmf3ReaderS' merges the two (tell them apart by kind). Show as\n";
    h += "      Points; hide the walls block before colouring by pressure, or the walls set the range.\n";
    h += "  DIR/" + info.scene_name + "_fluid.xdmf, DIR/" + info.scene_name +
         "_walls.xdmf  one series alone, in every reader: open the\n";
    h += "      _fluid one to colour the water by pressure with the water's own range\n";
    h += "      It XIncludes DIR/" + info.scene_name + "_NNNNN.xmf (one snapshot each, also openable alone)\n";
    h += "      and groups of 10, 100, ... of them (" + info.scene_name + "_FFFFF-LLLLL.xmf)\n";
    h += "  A run first removes the files above (and the *.tmp files of a killed run) that an earlier\n";
    h += "      run of this scene left in DIR; nothing else there is touched\n";
    h += "  CSV (with --csv)   header " + fixed + " then the extra fields; one block of rows per snapshot,\n";
    h += "      fluid particles only, sorted by id\n\n";
    h += "Exit status:\n";
    h += "  0  the run reached the end time\n";
    h += "  1  usage error: a bad option, or outputs that cannot be written or would overwrite each\n"
         "     other, the snapshots, the scene or the solver (all checked before the run starts);\n"
         "     or an output that failed during the run (e.g. a full disk; the reason is given), or\n"
         "     the scene needs more memory than the machine has\n";
    h += "  3  the run became unstable and was stopped: a fluid particle left the guard's band (finite\n"
         "     values, density within 0.5-2 rho0), or the time step collapsed (below 1e-4 of the start's,\n"
         "     or too small to advance t); the last snapshot written is good and stays\n";
    h += "  4  the start state fails that guard (or gives no usable time step): a problem of the scene,\n"
         "     found before the first step; nothing is written but --stats\n";
    h += "  5  stopped by SIGTERM or SIGINT after writing a checkpoint: continue with --restart FILE.h5\n";
    h += "  A warning (exit status unchanged) says when fluid passed through all the layers of a wall;\n"
         "  the summary and --stats say where the fluid that left the domain went out.\n";
    return h;
}

// Parses the command line. Returns nullopt after printing --help to stdout (exit 0); throws
// UsageError, whose message says what to fix, on any mistake.
inline std::optional<RunOptions> parse_run_options(int argc, char** argv, const SolverInfo& info) {
    RunOptions o;
    o.t_end = info.t_end;
    o.every = info.every;
    o.out_dir = info.out_dir;
    bool fields_given = false, every_given = false, t_end_given = false;

    for (int a = 1; a < argc; ++a) {
        const std::string arg = argv[a];
        if (arg == "-h" || arg == "--help") {
            std::cout << help_text(info);
            std::cout.flush();
            return std::nullopt;
        }
    }

    const auto& specs = detail::option_specs();
    for (int a = 1; a < argc; ++a) {
        const std::string arg = argv[a];
        if (arg.size() < 2 || arg[0] != '-')
            throw UsageError("unexpected argument '" + arg + "'; the scene is built into this solver, options start with '--' (see --help)");
        const std::size_t eq = arg.find('=');
        const std::string name = arg.substr(0, eq);
        const detail::OptionSpec* spec = nullptr;
        for (const auto& s : specs)
            if (name == s.name) spec = &s;
        if (!spec && name == "--set")  // a solver with run-time parameters takes --set out before
            throw UsageError("--set: this solver has no run-time parameters (its scene marks none with "
                             "\\runtime{name}; every number is compiled in)");
        if (!spec) {
            std::string best;
            std::size_t best_d = std::string::npos;
            for (const auto& s : specs) {
                const std::size_t d = detail::edit_distance(name, s.name);
                if (d < best_d) best_d = d, best = s.name;
            }
            std::string msg = "unknown option '" + name + "'";
            if (best_d <= std::max<std::size_t>(2, name.size() / 3)) msg += "; did you mean '" + best + "'?";
            throw UsageError(msg + " (see --help)");
        }
        std::string value;
        if (!spec->metavar) {
            if (eq != std::string::npos) throw UsageError(name + " takes no value, got '" + arg + "'");
        } else if (eq != std::string::npos) {
            value = arg.substr(eq + 1);
            if (value.empty()) throw UsageError(name + " needs a value: " + name + "=" + spec->metavar);
        } else {
            // A following '--option' is taken as a forgotten value, not as the value; a single
            // dash is allowed so that a negative number reaches the range check.
            if (a + 1 >= argc || std::string(argv[a + 1]).rfind("--", 0) == 0)
                throw UsageError(name + " needs a value: " + name + " " + spec->metavar);
            value = argv[++a];
        }

        if (name == "--t-end") {
            o.t_end = detail::parse_positive(name, value);
            t_end_given = true;
        } else if (name == "--every") {
            o.every = detail::parse_positive(name, value);
            every_given = true;
        } else if (name == "--max-snapshots") {
            o.max_snapshots = detail::parse_count(name, value);
        } else if (name == "--max-steps") {
            o.max_steps = detail::parse_count(name, value);
        } else if (name == "--out") {
            o.out_dir = value;
        } else if (name == "--csv") {
            o.csv_path = value;
        } else if (name == "--csv-fields") {
            o.csv_fields = detail::parse_fields(value, info.dim);
            fields_given = true;
        } else if (name == "--threads") {
            o.threads = detail::parse_threads(value);
        } else if (name == "--stats") {
            o.stats_path = value;
        } else if (name == "--quiet") {
            o.quiet = true;
        } else if (name == "--checkpoint-every") {
            o.checkpoint_every = detail::parse_positive(name, value);
        } else if (name == "--checkpoint-wall") {
            o.checkpoint_wall = detail::parse_positive(name, value);
        } else if (name == "--checkpoint") {
            o.checkpoint_path = value;
        } else if (name == "--restart") {
            o.restart_path = value;
        } else if (name == "--compress") {
            if (value.size() != 1 || value[0] < '0' || value[0] > '9')
                throw UsageError("--compress expects a deflate level from 0 (none) to 9 (smallest), got '" + value +
                                 "' (4 is a good trade: about 2x smaller at little cost)");
            o.compress = value[0] - '0';
        }
    }
    if (o.checkpoint_path.empty()) o.checkpoint_path = default_checkpoint_path(o, info);
    if (fields_given && o.csv_path.empty())
        throw UsageError("--csv-fields has no effect without --csv FILE; add --csv out.csv");
    detail::check_output_count(o, every_given, t_end_given);
    return o;
}

}  // namespace mdsl
