// What a run tells the code that called it when the solver is not a process of its own.
//
// The generated solver's whole run is `run_solver(argc, argv, hooks)` (templates/stages/main.j2);
// the standalone solver's main() passes nullptr and behaves as it always did. The in-process
// entry of the Python API (include/mdsl/inprocess.hpp, mechanics_dsl/_inprocess.py) passes a
// RunHooks of its own: it is handed a view of the particles at every output time, is asked after
// every step whether the run may go on (Ctrl-C in the interpreter), and may bound the time step
// from above. With hooks the run installs no signal handlers (the interpreter owns SIGINT) and
// prints no progress line of its own (the caller draws one).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>

#include "mdsl/config.hpp"
#include "mdsl/io/snapshot.hpp"

namespace mdsl {

struct RunHooks {
    virtual ~RunHooks() = default;

    // The particles as make_particles made them, before anything else touches them. Returning
    // false ends the run there with status 0 (nothing is written; initial_particles()).
    virtual bool particles_made(const SnapshotData&) { return true; }
    // After each output time was written to the run's files (t = 0 included); the view is valid
    // only during the call.
    virtual void output(const SnapshotData&) {}
    // The state the run ends with, when it finished (status 0), before the summary.
    virtual void finished(const SnapshotData&) {}
    // After every step: false asks the run to stop after it (status exit_stopped, no checkpoint).
    virtual bool progress(double /*t*/, double /*t_end*/, double /*dt*/, std::uint64_t /*step*/,
                          std::size_t /*n_particles*/) {
        return true;
    }

    // An upper bound on the time step, s (simulate(dt=...)); infinity: none. The step is
    // min(dt_max, the step the scene's time-step control asks for), so a dt above the stable
    // step never makes the run unstable: those steps take the control's step, and are counted.
    double dt_max = std::numeric_limits<double>::infinity();
    std::uint64_t steps_control_below_max = 0;  // steps whose control step was below dt_max
    double dt_control_min = std::numeric_limits<double>::infinity();  // the smallest of those

    // The time step of the next step: the control's, bounded by dt_max.
    real limit_dt(real dt_control) {
        if (static_cast<double>(dt_control) > dt_max) return static_cast<real>(dt_max);  // NaN passes on, to the guard
        if (dt_max < std::numeric_limits<double>::infinity()) {
            ++steps_control_below_max;
            if (static_cast<double>(dt_control) < dt_control_min) dt_control_min = static_cast<double>(dt_control);
        }
        return dt_control;
    }

    // The message of an error the run caught (a usage error, an exception), as the standalone
    // solver prints it after "error: "; the stats hold the message of a guard stop.
    std::string error;
};

}  // namespace mdsl
