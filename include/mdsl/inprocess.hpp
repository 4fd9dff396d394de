// The generated solver as a Python extension module (pybind11): the run of the standalone solver,
// run_solver(argc, argv, hooks) of templates/stages/main.j2, called in the interpreter's process.
//
// mechanics_dsl/_inprocess.py writes a small .cpp that includes the generated solver (built with
// MDSL_INPROCESS, so it has no main), then this header, and calls define_module() from its
// PYBIND11_MODULE. Nothing of the run is repeated here: the options are the solver's command
// line, the time loop is the solver's; this file only turns what the hooks receive into NumPy
// arrays and the interpreter's Ctrl-C into a clean stop.
//
//   run(args, progress, dt_max, initial_only) -> dict   the whole run; args are the solver's options
//   dim, scene, precision                                 what the module was built from
//
// The GIL is released while the solver runs and taken again only to call `progress` (at most
// every 0.1 s of wall time) and to look for a pending signal (PyErr_CheckSignals, after every
// step): Ctrl-C raises KeyboardInterrupt in the interpreter as usual, the run stops after the step
// under way, and run() raises it once the solver has returned.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "mdsl/config.hpp"
#include "mdsl/io/snapshot.hpp"
#include "mdsl/run_hooks.hpp"

namespace mdsl::inprocess {

namespace py = pybind11;

// One output time, the particles in id order (the solver reorders them every step).
struct Frame {
    double time = 0;
    std::uint64_t step = 0;
    std::vector<std::uint32_t> id;
    std::vector<std::uint8_t> kind;
    std::array<std::vector<real>, 3> pos, vel;
    std::vector<real> rho, p;
};

inline Frame copy_sorted(const SnapshotData& s) {
    Frame f;
    f.time = s.time;
    f.step = s.step;
    // Ids are unique and below the start's particle count (some may be gone): a bucket per id
    // puts them in order in linear time, where a sort per output would cost n log n.
    std::uint32_t max_id = 0;
    for (std::size_t i = 0; i < s.n; ++i) max_id = std::max(max_id, s.id[i]);
    std::vector<std::size_t> order;
    order.reserve(s.n);
    if (s.n > 0) {
        constexpr std::size_t none = ~std::size_t(0);
        std::vector<std::size_t> slot(std::size_t(max_id) + 1, none);
        for (std::size_t i = 0; i < s.n; ++i) slot[s.id[i]] = i;
        for (const std::size_t i : slot)
            if (i != none) order.push_back(i);
    }
    auto gather = [&](auto* from, auto& to) {
        to.resize(s.n);
        for (std::size_t k = 0; k < s.n; ++k) to[k] = from[order[k]];
    };
    gather(s.id, f.id);
    gather(s.kind, f.kind);
    for (int d = 0; d < s.dim; ++d) {
        gather(s.pos[std::size_t(d)], f.pos[std::size_t(d)]);
        gather(s.vel[std::size_t(d)], f.vel[std::size_t(d)]);
    }
    gather(s.density, f.rho);
    gather(s.pressure, f.p);
    return f;
}

// A 1-D NumPy array that owns the vector's buffer (moved, not copied): the capsule deletes it
// when the array is collected.
template <class T>
py::array_t<T> adopt(std::vector<T>&& v) {
    auto* owned = new std::vector<T>(std::move(v));
    py::capsule owner(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
    return py::array_t<T>({static_cast<py::ssize_t>(owned->size())}, {static_cast<py::ssize_t>(sizeof(T))},
                          owned->data(), owner);
}

inline py::dict to_dict(Frame&& f, int dim) {
    static const char* const pos_names[3] = {"x", "y", "z"};
    static const char* const vel_names[3] = {"vx", "vy", "vz"};
    py::dict d;
    d["id"] = adopt(std::move(f.id));
    d["kind"] = adopt(std::move(f.kind));
    for (int k = 0; k < dim; ++k) d[pos_names[k]] = adopt(std::move(f.pos[std::size_t(k)]));
    for (int k = 0; k < dim; ++k) d[vel_names[k]] = adopt(std::move(f.vel[std::size_t(k)]));
    d["rho"] = adopt(std::move(f.rho));
    d["p"] = adopt(std::move(f.p));
    return d;
}

#if defined(__GNUC__)
#define MDSL_INPROCESS_HIDDEN __attribute__((visibility("hidden")))  // as pybind11's own types
#else
#define MDSL_INPROCESS_HIDDEN
#endif

class MDSL_INPROCESS_HIDDEN PythonHooks final : public RunHooks {
public:
    PythonHooks(py::object progress, bool initial_only) : progress_(std::move(progress)), initial_only_(initial_only) {}

    bool particles_made(const SnapshotData& s) override {
        if (!initial_only_) return true;
        start_ = copy_sorted(s);
        return false;
    }
    void output(const SnapshotData& s) override { frames_.push_back(copy_sorted(s)); }
    void finished(const SnapshotData& s) override {
        if (!frames_.empty() && frames_.back().step == s.step) return;  // the last output is the end state
        final_ = copy_sorted(s);
        have_final_ = true;
    }

    bool progress(double t, double t_end, double dt, std::uint64_t step, std::size_t n) override {
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) return keep_error();
        const auto now = std::chrono::steady_clock::now();
        if (progress_.is_none() || now - last_call_ < std::chrono::milliseconds(100)) return true;
        last_call_ = now;
        try {
            progress_(t, t_end, dt, step, n);
        } catch (py::error_already_set& e) {
            e.restore();
            return keep_error();
        }
        return true;
    }

    // After the run, with the GIL: the Python error that stopped it, if any, is raised.
    void raise_pending() {
        if (pending_) {
            pending_->restore();
            pending_.reset();
            throw py::error_already_set();
        }
    }

    py::dict result(int status, int dim) {
        py::dict r;
        r["status"] = status;
        r["error"] = error;
        py::list frames, times;
        for (Frame& f : frames_) {
            times.append(f.time);
            frames.append(to_dict(std::move(f), dim));
        }
        frames_.clear();
        r["times"] = times;
        r["frames"] = frames;
        r["final"] = have_final_ ? py::object(to_dict(std::move(final_), dim)) : py::object(py::none());
        r["start"] = initial_only_ ? py::object(to_dict(std::move(start_), dim)) : py::object(py::none());
        r["steps_control_below_max"] = steps_control_below_max;
        r["dt_control_min"] = dt_control_min;
        return r;
    }

private:
    // The error indicator set (by a signal handler or the callback) is fetched and kept for
    // raise_pending; the run is asked to stop.
    bool keep_error() {
        PyObject *type = nullptr, *value = nullptr, *trace = nullptr;
        PyErr_Fetch(&type, &value, &trace);
        pending_ = std::make_unique<Pending>(type, value, trace);
        return false;
    }
    struct Pending {
        PyObject *type, *value, *trace;
        Pending(PyObject* a, PyObject* b, PyObject* c) : type(a), value(b), trace(c) {}
        void restore() {
            PyErr_Restore(type, value, trace);  // steals the references
            type = value = trace = nullptr;
        }
        ~Pending() {
            Py_XDECREF(type);
            Py_XDECREF(value);
            Py_XDECREF(trace);
        }
    };

    py::object progress_;
    bool initial_only_;
    std::chrono::steady_clock::time_point last_call_{};
    std::vector<Frame> frames_;
    Frame final_, start_;
    bool have_final_ = false;
    std::unique_ptr<Pending> pending_;
};

// The module's functions; `run_solver` is the generated solver's, `dim` and `scene` its scene's.
template <class RunSolver>
void define_module(py::module_& m, RunSolver run_solver, int dim, const char* scene) {
    m.doc() = "An mdsl solver built as a Python module (mechanics_dsl._inprocess)";
    m.attr("dim") = dim;
    m.attr("scene") = scene;
    m.attr("precision") = sizeof(real) == sizeof(double) ? "double" : "float";
    m.def(
        "run",
        [run_solver, dim](const std::vector<std::string>& args, py::object progress, double dt_max,
                          bool initial_only) {
            std::vector<std::string> words = args;
            std::vector<char*> argv;
            for (std::string& w : words) argv.push_back(w.data());
            argv.push_back(nullptr);
            PythonHooks hooks(std::move(progress), initial_only);
            hooks.dt_max = dt_max;
            int status;
            {
                py::gil_scoped_release released;
#if defined(_OPENMP)
                // The run sets the thread count of this thread's later parallel regions
                // (omp_set_num_threads); other OpenMP code of the process gets its own back.
                const int threads_before = omp_get_max_threads();
#endif
                status = run_solver(static_cast<int>(words.size()), argv.data(), &hooks);
#if defined(_OPENMP)
                omp_set_num_threads(threads_before);
#endif
            }
            hooks.raise_pending();
            return hooks.result(status, dim);
        },
        py::arg("args"), py::arg("progress") = py::none(), py::arg("dt_max") = std::numeric_limits<double>::infinity(),
        py::arg("initial_only") = false,
        "Run the solver with the command-line options `args` (args[0]: the program name); returns a dict "
        "with 'status' (the exit status), 'error', 'times', 'frames' (dicts of NumPy arrays, in id order), "
        "'final' (None when the last frame is the end state), 'start' (initial_only) and the dt counts.");
}

}  // namespace mdsl::inprocess
