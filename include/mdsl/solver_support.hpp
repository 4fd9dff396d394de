#pragma once
// What every generated solver does the same way around its scene-specific stages: the output
// clock, the writers, the stability guard, the run record (stats JSON, banner, summary).
// The physics is not here: it is in the generated file and in models/.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli.hpp"
#include "config.hpp"
#include "io/csv.hpp"
#include "io/hdf5_snapshots.hpp"
#include "output_paths.hpp"
#include "particles.hpp"
#include "progress.hpp"
#include "stats.hpp"
#include "threads.hpp"

namespace mdsl {

// Exit statuses of a generated solver (documented in its --help and in docs/design.md).
constexpr int exit_ok = 0;
constexpr int exit_io = 1;        // usage error, or an output that could not be written
constexpr int exit_unstable = 3;  // the guard stopped the run (or its time step collapsed)

// What the second kick of a step found, for the time-step control and the guard.
struct StepSummary {
    real dt_next = 0;
    real max_speed = 0;
    bool unhealthy = false;  // some fluid particle failed `healthy`
};

// The guard: a fluid particle is healthy while its values are finite and its density stays within
// [0.5, 2] rho0. Outside that range the weakly-compressible model no longer describes water (a
// density error of 1% is the design point), so the run is stopped rather than continued.
inline bool healthy(real density_ratio, real finite_check) {
    return density_ratio >= real(0.5) && density_ratio <= real(2) && std::isfinite(finite_check);
}

struct UnhealthyParticle {
    std::uint32_t id = 0;
    real density = 0;
    real speed = 0;
    std::array<real, 3> position{};
};

// The unhealthy fluid particle with the lowest id (a serial scan: it runs once, when a run fails).
template <int Dim>
UnhealthyParticle find_unhealthy(const Particles<Dim>& ps, real rho0) {
    UnhealthyParticle worst;
    bool found = false;
    for (std::size_t i = 0; i < ps.size(); ++i) {
        if (ps.kind[i] != static_cast<std::uint8_t>(Kind::fluid)) continue;
        real speed2 = 0, check = 0;
        for (int d = 0; d < Dim; ++d) {
            speed2 += ps.vel[d][i] * ps.vel[d][i];
            check += ps.pos[d][i];
        }
        if (healthy(ps.rho[i] / rho0, speed2 + check)) continue;
        if (found && ps.id[i] >= worst.id) continue;
        found = true;
        worst.id = ps.id[i];
        worst.density = ps.rho[i];
        worst.speed = std::sqrt(speed2);
        for (int d = 0; d < Dim; ++d) worst.position[d] = ps.pos[d][i];
    }
    return worst;
}

// When to write output: every `every` seconds of simulated time and at the end. Steps are clipped
// so that they land exactly on the output times.
class OutputClock {
public:
    OutputClock(double every, double t_end)
        : every_(every), t_end_(t_end), tol_(1e-9 * std::min(every, t_end)) { next_ = target(1); }

    bool done(double t) const { return t >= t_end_ - tol_; }
    // The step to take from t when the time-step control allows dt: never past the next output
    // time, and when the output is less than two steps away, two equal steps to reach it, so that
    // no step is a sliver (a sliver would be harmless but would spoil the dt statistics).
    double clip(double t, double dt) const {
        const double left = next_ - t;
        if (left <= dt) return left;
        if (left < 2 * dt) return 0.5 * left;
        return dt;
    }
    // t + dt, snapped onto the output time when it lands within round-off of it.
    double advance(double t, double dt) const {
        const double t1 = t + dt;
        return std::abs(t1 - next_) <= tol_ ? next_ : t1;
    }
    bool output_due(double t) {
        if (t < next_ - tol_) return false;
        ++k_;
        next_ = target(k_);
        return true;
    }

private:
    double target(std::uint64_t k) const { return std::min(static_cast<double>(k) * every_, t_end_); }
    double every_, t_end_, tol_, next_ = 0;
    std::uint64_t k_ = 1;
};

// The HDF5/XDMF snapshots and the CSV file of one run.
class Outputs {
public:
    Outputs(const SolverInfo& info, const RunOptions& options) {
        if (!options.out_dir.empty()) snapshots_ = std::make_unique<SnapshotWriter>(options.out_dir, info.scene_name);
        if (!options.csv_path.empty()) {
            csv_ = std::make_unique<CsvWriter>(options.csv_path, info.dim, options.csv_fields);
            csv_path_ = options.csv_path;
        }
    }

    void write(const SnapshotData& s) {
        if (snapshots_) last_snapshot_ = snapshots_->write(s);
        if (csv_) csv_->write(s);
        last_time_ = s.time;
        ++count_;
    }

    std::size_t count() const { return count_; }
    double last_time() const { return last_time_; }
    const std::string& last_snapshot() const { return last_snapshot_; }
    std::string xdmf() const { return snapshots_ ? snapshots_->xdmf_path() : std::string(); }
    const std::string& csv() const { return csv_path_; }

private:
    std::unique_ptr<SnapshotWriter> snapshots_;
    std::unique_ptr<CsvWriter> csv_;
    std::string last_snapshot_, csv_path_;
    double last_time_ = 0;
    std::size_t count_ = 0;
};

// Counts, timings and extremes of one run; writes the stats JSON and the closing summary.
class RunRecord {
public:
    RunRecord(const SolverInfo& info, const RunOptions& options, real mass)
        : info_(info), options_(options), mass_(mass) {}

    std::size_t removed = 0;

    void count_initial(const std::vector<std::uint8_t>& kind) {
        n_fluid_ = static_cast<std::size_t>(
            std::count(kind.begin(), kind.end(), static_cast<std::uint8_t>(Kind::fluid)));
        n_boundary_ = kind.size() - n_fluid_;
    }

    // Called once the particles and the first rates exist: prints the banner, starts the clock.
    void start(real c0, real rho0, std::size_t n_cells, int threads, real h, real dx) {
        c0_ = c0;
        rho0_ = rho0;
        threads_ = threads;
        if (!options_.quiet) {
            std::fprintf(stderr,
                         "%s: %dD weakly-compressible SPH from %s\n"
                         "  particles: %zu fluid + %zu wall; h = %g m, dx = %g m, c0 = %g m/s, %zu cells\n"
                         "  run: t_end = %g s, output every %g s, %d thread%s%s%s\n",
                         info_.scene_name.c_str(), info_.dim, info_.scene_file.c_str(), n_fluid_, n_boundary_,
                         static_cast<double>(h), static_cast<double>(dx), static_cast<double>(c0), n_cells,
                         options_.t_end, options_.every, threads, threads == 1 ? "" : "s",
                         options_.out_dir.empty() ? "" : ", snapshots in ",
                         options_.out_dir.c_str());
            if (removed > 0)
                std::fprintf(stderr, "  note: %zu particles lie outside the domain at the start and were removed\n",
                             removed);
        }
        started_ = std::chrono::steady_clock::now();
    }

    void after_step(std::uint64_t, double, real dt, std::size_t n_particles, const StepSummary& s) {
        particle_steps_ += static_cast<double>(n_particles);
        dt_min_ = std::min(dt_min_, static_cast<double>(dt));
        dt_max_ = std::max(dt_max_, static_cast<double>(dt));
        max_speed_ = std::max(max_speed_, static_cast<double>(s.max_speed));
    }

    int finish(double t, std::uint64_t steps, const std::vector<std::uint8_t>& kind, const Outputs& out) {
        const double wall = elapsed();
        const std::size_t n_fluid_now = static_cast<std::size_t>(
            std::count(kind.begin(), kind.end(), static_cast<std::uint8_t>(Kind::fluid)));
        JsonObject stats = common(t, steps, wall, n_fluid_now, "ok", out);
        if (!options_.quiet) {
            std::fprintf(stderr,
                         "%s: finished t = %g s in %llu steps, %.2f s wall, %.3g particle-steps/s\n"
                         "  dt %.3g .. %.3g s, max speed %.3g m/s, %zu particles left the domain\n",
                         info_.scene_name.c_str(), t, static_cast<unsigned long long>(steps), wall,
                         rate(wall), dt_min_ == inf() ? 0.0 : dt_min_, dt_max_, max_speed_, removed);
            print_outputs(out);
        }
        return conclude(stats, exit_ok);
    }

    int fail_unstable(std::uint64_t step, double t, const UnhealthyParticle& p, Outputs& out) {
        char message[512];
        std::snprintf(message, sizeof message,
                      "the run became unstable at step %llu, t = %.6g s: fluid particle %u at (%g, %g, %g) has "
                      "density %.6g kg/m^3 (%.3g rho0, allowed 0.5-2) and speed %.4g m/s",
                      static_cast<unsigned long long>(step), t, p.id, static_cast<double>(p.position[0]),
                      static_cast<double>(p.position[1]), static_cast<double>(p.position[2]),
                      static_cast<double>(p.density), static_cast<double>(p.density / rho0_),
                      static_cast<double>(p.speed));
        std::fprintf(stderr, "%s: error: %s\n", info_.scene_name.c_str(), message);
        if (out.count() > 0 && !out.last_snapshot().empty())
            std::fprintf(stderr, "  the last good snapshot is %s (t = %g s)\n", out.last_snapshot().c_str(),
                         out.last_time());
        std::fprintf(stderr, "  help: a smaller \\parameter{cfl}, a larger \\soundspeed or more artificial "
                             "viscosity (\\parameter{alpha}) usually helps\n");
        const double wall = elapsed();
        JsonObject stats = common(t, step, wall, n_fluid_ - removed, "unstable", out);
        stats.add("message", std::string(message));
        return conclude(stats, exit_unstable);
    }

    // Writes one snapshot to every output; false (with the reason kept for fail_output) when a
    // writer failed, e.g. on a full disk.
    bool write(Outputs& out, const SnapshotData& s) {
        try {
            out.write(s);
            return true;
        } catch (const std::exception& e) {
            output_error_ = e.what();
            return false;
        }
    }

    // The run stops because an output could not be written (exit 1); what was written before stays.
    int fail_output(std::uint64_t step, double t, const Outputs& out) {
        std::fprintf(stderr, "%s: error: %s\n  the run stopped at step %llu, t = %.6g s", info_.scene_name.c_str(),
                     output_error_.c_str(), static_cast<unsigned long long>(step), t);
        if (out.count() > 0) std::fprintf(stderr, "; the outputs up to t = %g s were written", out.last_time());
        std::fprintf(stderr, "\n");
        JsonObject stats = common(t, step, elapsed(), n_fluid_ - removed, "output_error", out);
        stats.add("message", output_error_);
        return conclude(stats, exit_io);
    }

private:
    // Writes the statistics (when asked for) and returns the exit status. A failed write makes an
    // otherwise good run an I/O error (1), but never hides a more important status: an unstable
    // run still exits 3, and the message says both.
    int conclude(JsonObject& stats, int status) const {
        stats.add("exit_status", static_cast<std::int64_t>(status));
        if (options_.stats_path.empty()) return status;
        try {
            stats.write_file(options_.stats_path);
            return status;
        } catch (const std::exception& e) {
            std::fprintf(stderr, "%s: error: %s\n", info_.scene_name.c_str(), e.what());
            if (status == exit_ok) {
                std::fprintf(stderr, "  the run itself finished; only its statistics are lost (exit status %d)\n",
                             exit_io);
                return exit_io;
            }
            std::fprintf(stderr, "  the statistics are lost; the exit status stays %d (%s)\n", status,
                         status_text(status));
            return status;
        }
    }

    static const char* status_text(int status) {
        switch (status) {
            case exit_ok: return "the run finished";
            case exit_io: return "an output could not be written";
            case exit_unstable: return "the run became unstable";
            default: return "see --help";
        }
    }

    static double inf() { return std::numeric_limits<double>::infinity(); }
    double elapsed() const {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
    }
    double rate(double wall) const { return wall > 0 ? particle_steps_ / wall : 0.0; }

    JsonObject common(double t, std::uint64_t steps, double wall, std::size_t n_fluid_now, const char* status,
                      const Outputs& out) const {
        JsonObject j;
        j.add("scene", info_.scene_name);
        j.add("dim", static_cast<std::int64_t>(info_.dim));
        j.add("status", std::string(status));
        j.add("n_fluid", static_cast<std::uint64_t>(n_fluid_));
        j.add("n_boundary", static_cast<std::uint64_t>(n_boundary_));
        j.add("n_removed", static_cast<std::uint64_t>(removed));
        j.add("steps", static_cast<std::uint64_t>(steps));
        j.add("t_end", t);
        j.add("wall_s", wall);
        j.add("particle_steps_per_s", rate(wall));
        j.add("mass_initial", static_cast<double>(mass_) * static_cast<double>(n_fluid_));
        j.add("mass_final", static_cast<double>(mass_) * static_cast<double>(n_fluid_now));
        j.add("mass_removed", static_cast<double>(mass_) * static_cast<double>(removed));
        j.add("max_speed", max_speed_);
        j.add("dt_min", dt_min_ == inf() ? 0.0 : dt_min_);
        j.add("dt_max", dt_max_);
        j.add("c0", static_cast<double>(c0_));
        j.add("rho0", static_cast<double>(rho0_));
        j.add("threads", static_cast<std::int64_t>(threads_));
        j.add("outputs", static_cast<std::uint64_t>(out.count()));
        j.add("xdmf", out.xdmf());
        j.add("csv", out.csv());
        return j;
    }

    void print_outputs(const Outputs& out) const {
        if (!out.xdmf().empty())
            std::fprintf(stderr, "  snapshots: %s (%zu times; open it in ParaView)\n", out.xdmf().c_str(),
                         out.count());
        if (!out.csv().empty()) std::fprintf(stderr, "  csv: %s\n", out.csv().c_str());
        if (!options_.stats_path.empty()) std::fprintf(stderr, "  stats: %s\n", options_.stats_path.c_str());
    }

    SolverInfo info_;
    RunOptions options_;
    std::string output_error_;
    real mass_;
    real c0_ = 0, rho0_ = 0;
    int threads_ = 1;
    std::size_t n_fluid_ = 0, n_boundary_ = 0;
    double particle_steps_ = 0, dt_min_ = inf(), dt_max_ = 0, max_speed_ = 0;
    std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
};

}  // namespace mdsl
