// Signals a batch system or a user sends a running solver, served between steps.
//
//   SIGTERM, SIGINT  stop: the step under way is finished, a checkpoint written, the outputs are
//                    already flushed (every snapshot and CSV block is complete once written), and the
//                    solver exits with status 5 (exit_stopped). Slurm sends SIGTERM before the time
//                    limit with `sbatch --signal=B:TERM@SECONDS`, and at the limit itself.
//   second SIGINT    stops at once (status 130): a user who pressed Ctrl-C twice means it. Every
//                    file written so far stays readable (each is renamed into place whole).
//   SIGUSR1          a checkpoint after the step under way; the run goes on.
//
// A handler may only set flags of type volatile sig_atomic_t; these two are the solver's only
// state outside its objects, read by the time loop after each step (main in the generated file).
#pragma once

#include <csignal>
#include <cstring>

#if defined(__unix__) || defined(__APPLE__)
#include <unistd.h>
#endif

namespace mdsl {

constexpr int exit_stopped = 5;  // stopped by SIGTERM or SIGINT after writing a checkpoint

namespace detail {

inline volatile std::sig_atomic_t stop_signal = 0;        // the stopping signal received, or 0
inline volatile std::sig_atomic_t checkpoint_signal = 0;  // SIGUSR1 received and not yet served

inline void on_signal(int sig) {
#if defined(SIGUSR1)
    if (sig == SIGUSR1) {
        checkpoint_signal = 1;
        return;
    }
#endif
#if defined(__unix__) || defined(__APPLE__)
    if (sig == SIGINT && stop_signal == SIGINT) {
        static const char msg[] = "\nsecond SIGINT: stopping at once; the files written so far stay readable\n";
        const ssize_t ignored = write(2, msg, sizeof msg - 1);
        (void)ignored;
        _exit(130);
    }
#endif
    stop_signal = sig;
}

}  // namespace detail

class RunSignals {
public:
    // Installs the handlers (for the whole process: call once, from main).
    RunSignals() {
#if defined(__unix__) || defined(__APPLE__)
        struct sigaction action;
        std::memset(&action, 0, sizeof action);
        action.sa_handler = detail::on_signal;
        sigemptyset(&action.sa_mask);
        action.sa_flags = SA_RESTART;  // a write under way when the signal comes is not cut short
        sigaction(SIGTERM, &action, nullptr);
        sigaction(SIGINT, &action, nullptr);
        sigaction(SIGUSR1, &action, nullptr);
#else
        std::signal(SIGTERM, detail::on_signal);
        std::signal(SIGINT, detail::on_signal);
#endif
    }

    // The stopping signal received so far (SIGTERM or SIGINT), or 0.
    int stop() const { return detail::stop_signal; }
    // Whether SIGUSR1 asked for a checkpoint since the last call.
    bool checkpoint_asked() {
        if (!detail::checkpoint_signal) return false;
        detail::checkpoint_signal = 0;
        return true;
    }
    static const char* name(int sig) {
        if (sig == SIGTERM) return "SIGTERM";
        if (sig == SIGINT) return "SIGINT";
        return "a signal";
    }
};

}  // namespace mdsl
