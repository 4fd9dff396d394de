// The guard on the time step: a run whose step has collapsed is stopped, not continued forever.
//
// The step is CFL x min(sqrt(h/|a|), h/(c + max_ij |mu_ij|)) (Monaghan & Kos 1999), and
// 0.125 h^2/nu with laminar viscosity. A scene whose numbers underflow (\density{1e-320} gives a
// particle mass and a viscous limit of 0) or a run gone wrong gave a step of 0, NaN, or one so
// small that t + dt == t: the solver then looped forever, writing a snapshot per step when the
// output interval was as small. Such a step is a guard stop: the run ends with the step, the time
// and the particle that limits dt, keeps its last good output, and exits 3 (at the start, where
// nothing ran yet, it is a scene error instead: exit 4, see RunRecord::fail_start).
//
// Collapse threshold: the step may shrink to 1e-4 of the start's and no further. While the guard
// holds (density within [0.5, 2] rho0) the sound speed c = c0 (rho/rho0)^3 is at most 8 c0, and
// |mu_ij| <= 5 |v_ij| (PairApproach_Monaghan1992.hpp), so the acoustic limit h/(c + max |mu_ij|)
// falls 10^4-fold below the start's (which is at most CFL h/c0) only at flow speeds of ~10^3 c0:
// a Mach number 10^4 times the weakly-compressible design point of 0.1. The force limit falls as
// far only under accelerations 10^8 times c0^2/h. Neither is water any more, and a run going on
// at such steps would need 10^4 times the steps it was planned with. Valid runs stay far from it
// (the seed dam break, examples/seed_dam_break.mdsl, over its 1 s: the smallest step, 4.4e-5 s,
// is half the largest, 8.9e-5 s).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>

#include "mdsl/config.hpp"
#include "mdsl/particles.hpp"

namespace mdsl {

// The limits of one time-step control, each as a step in seconds (CFL applied where it applies);
// a limit the scene does not have is infinite.
struct TimeStepLimits {
    real force = std::numeric_limits<real>::infinity();     // CFL sqrt(h / max |a|)
    real acoustic = std::numeric_limits<real>::infinity();  // CFL h / (max c + max |mu_ij|)
    real viscous = std::numeric_limits<real>::infinity();   // 0.125 h^2 / nu

    enum class Which { force, acoustic, viscous };
    // The limit that sets the step (the smallest; a NaN one first, as it spoils the step).
    Which smallest() const {
        if (std::isnan(force)) return Which::force;
        if (std::isnan(acoustic)) return Which::acoustic;
        if (std::isnan(viscous)) return Which::viscous;
        if (viscous < force && viscous < acoustic) return Which::viscous;
        return force < acoustic ? Which::force : Which::acoustic;
    }
    static const char* describe(Which w) {
        switch (w) {
            case Which::force: return "the force limit CFL sqrt(h/|a|)";
            case Which::acoustic: return "the acoustic limit CFL h/(c + max |mu_ij|)";
            default: return "the viscous limit 0.125 h^2/nu";
        }
    }
    real value(Which w) const { return w == Which::force ? force : w == Which::acoustic ? acoustic : viscous; }
};

// What a step ends with, for the time-step control and the guard.
struct StepSummary {
    real dt_next = 0;
    TimeStepLimits limits;  // the limits dt_next is the smallest of, for the time-step guard's message
    real max_speed = 0;
    bool unhealthy = false;  // some fluid particle failed `healthy`

    template <class Archive>
    void checkpoint(Archive& a) {
        a.value("step.dt_next", dt_next);
        a.value("step.limit_force", limits.force);
        a.value("step.limit_acoustic", limits.acoustic);
        a.value("step.limit_viscous", limits.viscous);
        a.value("step.max_speed", max_speed);
        a.value("step.unhealthy", unhealthy);
    }
};

// The guard: a fluid particle is healthy while its values are finite and its density stays within
// [0.5, 2] rho0. Outside that range the weakly-compressible model no longer describes water (a
// density error of 1% is the design point), so the run is stopped rather than continued.
inline bool healthy(real density_ratio, real finite_check) {
    return density_ratio >= real(0.5) && density_ratio <= real(2) && std::isfinite(finite_check);
}

// The extremes of the fluid at the end of a step: what the time-step rules read, and the guard.
struct StepMaxima {
    real acc = 0;       // max |a|
    real speed = 0;     // max |v|
    real sound = 0;     // max c
    real approach = 0;  // max_ij |mu_ij|
    bool unhealthy = false;
};

template <int Dim>
StepMaxima measure(const Particles<Dim>& ps, real rho0) {
    const std::int64_t n = static_cast<std::int64_t>(ps.size());
    const std::uint8_t* MDSL_RESTRICT kind = ps.kind.data();
    const real* MDSL_RESTRICT rho = ps.rho.data();
    const real* MDSL_RESTRICT sound = ps.sound.data();
    const real* MDSL_RESTRICT approach = ps.approach.data();
    std::array<const real*, Dim> a, v;
    for (int d = 0; d < Dim; ++d) a[d] = ps.acc[d].data(), v[d] = ps.vel[d].data();
    real acc2_max = 0, speed2_max = 0, sound_max = 0, approach_max = 0;
    real unhealthy = 0;  // 1 once any fluid particle fails the guard
    MDSL_OMP_PARALLEL_FOR_REDUCE_MAX(acc2_max, speed2_max, sound_max, approach_max, unhealthy)
    for (std::int64_t i = 0; i < n; ++i) {
        if (kind[i] != static_cast<std::uint8_t>(Kind::fluid)) continue;
        real acc2 = 0, speed2 = 0;
        for (int d = 0; d < Dim; ++d) {
            acc2 += a[d][i] * a[d][i];
            speed2 += v[d][i] * v[d][i];
        }
        acc2_max = std::max(acc2_max, acc2);
        speed2_max = std::max(speed2_max, speed2);
        sound_max = std::max(sound_max, sound[i]);
        approach_max = std::max(approach_max, approach[i]);
        if (!healthy(rho[i] / rho0, acc2 + speed2)) unhealthy = 1;
    }
    return StepMaxima{std::sqrt(acc2_max), std::sqrt(speed2_max), sound_max, approach_max, unhealthy > 0};
}

class TimeStepGuard {
public:
    static constexpr double collapse_ratio = 1e-4;

    // What is wrong with the step the control gives at the start (nullopt: nothing).
    static std::optional<std::string> start_problem(double dt) {
        if (!std::isfinite(dt)) return "the time step at the start is not finite (" + text(dt) + " s)";
        if (!(dt > 0)) return "the time step at the start is " + text(dt) + " s";
        return std::nullopt;
    }

    explicit TimeStepGuard(double dt_start) : dt_start_(dt_start) {}

    // What is wrong with the step from t: `dt_next` is what the control asked for, `dt` the step
    // after clipping to the next output time, `t_next` where it lands.
    std::optional<std::string> problem(double t, double dt_next, double dt, double t_next) const {
        if (!std::isfinite(dt_next) || !std::isfinite(dt)) return "the time step is not finite (" + text(dt_next) + " s)";
        if (!(dt_next > 0) || !(dt > 0)) return "the time step is " + text(dt_next > 0 ? dt : dt_next) + " s";
        if (!(t_next > t))
            return "the time step " + text(dt) + " s no longer advances the time t = " + text(t) + " s (it is below "
                   "the round-off of t)";
        if (dt_next < collapse_ratio * dt_start_)
            return "the time step collapsed to " + text(dt_next) + " s, less than " + text(collapse_ratio) +
                   " of the start's " + text(dt_start_) + " s";
        return std::nullopt;
    }

    double dt_start() const { return dt_start_; }

private:
    static std::string text(double v) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.4g", v);
        return buf;
    }
    double dt_start_;
};

}  // namespace mdsl
