// Progress line for long runs:
//
//   t = 0.1234 / 2.0000 s | dt 8.10e-05 s | step 1234 | 2.1e+03 steps/s | 5.2e+06 particle-steps/s | ETA 0:42
//
// On a terminal the line is rewritten in place (`\r`) at most once a second; in a log file or
// pipe a full line is written at most every 10 s, so logs stay short. Rates and ETA are measured
// over the interval since the previous line, so they follow changes of the time step. update() is
// meant to be called every step: it only reads the clock every `stride_` calls, with the stride
// adapted so the clock is read a few tens of times a second whatever a step costs.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#if defined(_WIN32)
#include <io.h>
#else
#include <unistd.h>
#endif

namespace mdsl {

class Progress {
public:
    Progress(double t_end, bool quiet, std::FILE* out = stderr)
        : t_end_(t_end), quiet_(quiet || out == nullptr), out_(out), start_(Clock::now()) {
        if (!quiet_) {
#if defined(_WIN32)
            tty_ = _isatty(_fileno(out)) != 0;
#else
            tty_ = isatty(fileno(out)) != 0;
#endif
        }
    }

    void update(double t, double dt, std::uint64_t step, std::size_t n_particles) {
        if (quiet_) return;
        t_ = t;
        dt_ = dt;
        step_ = step;
        n_ = n_particles;
        if (!have_ref_) {
            // The first call fixes the reference for rates, so set-up time does not count.
            have_ref_ = true;
            first_ = window_ = Window{Clock::now(), step, t};
            last_check_ = first_.wall;
            return;
        }
        if (++calls_ < stride_) return;
        calls_ = 0;
        const Clock::time_point now = Clock::now();
        const double since_check = seconds(now - last_check_);
        last_check_ = now;
        if (since_check < 0.02)
            stride_ = std::min<std::uint32_t>(stride_ * 2, 1u << 16);
        else if (since_check > 0.2)
            stride_ = std::max<std::uint32_t>(stride_ / 2, 1);
        if (seconds(now - window_.wall) < (tty_ ? 1.0 : 10.0)) return;
        print(now, window_, false);
        window_ = Window{now, step_, t_};
    }

    // Writes the final state (with rates averaged over the whole run) and ends the line.
    void finish() {
        if (quiet_ || finished_) return;
        finished_ = true;
        if (!have_ref_) return;
        print(Clock::now(), first_, true);
    }

    double elapsed_s() const { return seconds(Clock::now() - start_); }

private:
    using Clock = std::chrono::steady_clock;
    struct Window {
        Clock::time_point wall;
        std::uint64_t step;
        double t;
    };

    static double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

    static std::string clock_text(double s) {
        if (!std::isfinite(s) || s < 0 || s > 1e7) return "--:--";
        const long total = std::lround(s);
        char buf[32];
        if (total >= 3600)
            std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", total / 3600, (total / 60) % 60, total % 60);
        else
            std::snprintf(buf, sizeof buf, "%ld:%02ld", total / 60, total % 60);
        return buf;
    }

    void print(Clock::time_point now, const Window& since, bool final) {
        const double wall = seconds(now - since.wall);
        const double steps = double(step_ - std::min(step_, since.step));
        const double steps_per_s = wall > 0 ? steps / wall : 0.0;
        const double sim_per_wall = wall > 0 ? (t_ - since.t) / wall : 0.0;
        const std::string tail = final ? "elapsed " + clock_text(seconds(now - first_.wall))
                                       : "ETA " + clock_text(sim_per_wall > 0 ? (t_end_ - t_) / sim_per_wall : -1.0);
        char line[256];
        const int len = std::snprintf(line, sizeof line,
                                      "t = %.4f / %.4f s | dt %.2e s | step %llu | %.1e steps/s | "
                                      "%.1e particle-steps/s | %s",
                                      t_, t_end_, dt_, static_cast<unsigned long long>(step_), steps_per_s,
                                      steps_per_s * double(n_), tail.c_str());
        if (tty_) {
            // Pad over the rest of a longer previous line instead of relying on terminal escapes.
            const int pad = std::max(0, last_len_ - len);
            std::fprintf(out_, "\r%s%*s%s", line, pad, "", final ? "\n" : "");
            last_len_ = len;
        } else {
            std::fprintf(out_, "%s\n", line);
        }
        std::fflush(out_);
    }

    double t_end_;
    bool quiet_;
    std::FILE* out_;
    bool tty_ = false;
    Clock::time_point start_;
    Clock::time_point last_check_{};
    Window first_{}, window_{};
    bool have_ref_ = false, finished_ = false;
    std::uint32_t calls_ = 0, stride_ = 1;
    int last_len_ = 0;
    double t_ = 0, dt_ = 0;
    std::uint64_t step_ = 0;
    std::size_t n_ = 0;
};

}  // namespace mdsl
