// Checkpoints: the whole state of a run in one HDF5 file, so that a run killed at a cluster's time
// limit (or stopped by a signal) continues with `--restart FILE` as if it had never stopped.
//
// What is in it: every array of the particles (the state, the start-of-step copies, what the
// integrator carries from step to step, the rates of the last evaluation), the time, the step,
// the time-step control's last answer, the output clock, the run record's counters (particles
// removed, wall penetrations, dt extremes, ...), the outputs written so far (snapshot count, CSV
// length) and the checkpoint schedule. With it, the continued run takes the same steps with the
// same numbers: its snapshots, CSV rows and final state equal an uninterrupted run's bit for bit
// (tests/python/test_checkpoint.py).
//
// Layout (one file, flat): scalars and texts are attributes of the root group, arrays are 1-D
// datasets of the root group, all named `object.member` (e.g. `particles.pos.0`, `record.removed`),
// each in the type the solver holds it in. The attributes `scene`, `fingerprint`, `precision` and
// `mdsl_version` say which build wrote it; a solver continues only a checkpoint of its own build
// (CheckpointIdentity::refusal says why not otherwise).
//
// Writing is crash-safe: the file is written to `FILE.tmp` and renamed onto FILE once it is
// closed, so a kill at any instant leaves the previous checkpoint whole.
//
// Every object that holds run state has one `template <class Archive> void checkpoint(Archive& a)`
// that names its members once, for both directions: `a.value(name, x)`, `a.values(name, vector)`,
// `a.text(name, string)` write x with a CheckpointWriter and read into x with a CheckpointReader.
#pragma once

#include <hdf5.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>
#include <type_traits>
#include <vector>

#include "mdsl/config.hpp"
#include "mdsl/io/hdf5_snapshots.hpp"

namespace mdsl {

// A checkpoint that cannot be written, read or continued; the message says which file and why.
class CheckpointError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

namespace detail {

// The HDF5 memory type of a value the solver holds (bools are stored as one byte).
template <class T>
hid_t h5_native_type() {
    if constexpr (std::is_same_v<T, bool>) return H5T_NATIVE_UINT8;
    else if constexpr (std::is_floating_point_v<T>) return sizeof(T) == 8 ? H5T_NATIVE_DOUBLE : H5T_NATIVE_FLOAT;
    else if constexpr (std::is_integral_v<T> && std::is_signed_v<T>)
        return sizeof(T) == 8 ? H5T_NATIVE_INT64 : sizeof(T) == 4 ? H5T_NATIVE_INT32 : H5T_NATIVE_INT8;
    else {
        static_assert(std::is_integral_v<T>, "a checkpoint holds numbers, bools and texts");
        return sizeof(T) == 8 ? H5T_NATIVE_UINT64 : sizeof(T) == 4 ? H5T_NATIVE_UINT32 : H5T_NATIVE_UINT8;
    }
}

}  // namespace detail

// Which build wrote a checkpoint, and whether this one may continue it.
struct CheckpointIdentity {
    std::string scene;        // the scene's \system name
    std::string fingerprint;  // SHA-256 of the generated C++ (the scene, mdsl's version, its options)
    std::string precision;    // "double" or "float": mdsl::real of the build
    std::string version;      // the mdsl that generated the solver

    static std::string precision_of_build() { return sizeof(real) == sizeof(double) ? "double" : "float"; }

    template <class Archive>
    void checkpoint(Archive& a) {
        a.text("scene", scene);
        a.text("fingerprint", fingerprint);
        a.text("precision", precision);
        a.text("mdsl_version", version);
    }

    // Why a build of identity `ours` must not continue a checkpoint of identity `file` (empty: it may).
    static std::string refusal(const CheckpointIdentity& ours, const CheckpointIdentity& file) {
        if (file.scene != ours.scene)
            return "it was written by the solver of another scene, '" + file.scene + "' (this one is '" + ours.scene +
                   "')";
        if (file.precision != ours.precision)
            return "it was written by a " + file.precision + " build and this solver computes in " + ours.precision +
                   " (build with the same -DMDSL_REAL)";
        if (file.version != ours.version)
            return "it was written by a solver from mdsl " + file.version + " and this one is from mdsl " + ours.version;
        if (file.fingerprint != ours.fingerprint)
            return "the scene or the compiler's options changed since it was written (its generated code differs: " +
                   file.fingerprint.substr(0, 12) + " there, " + ours.fingerprint.substr(0, 12) +
                   " here); continue it with the solver that wrote it";
        return "";
    }
};

// Writes one checkpoint: to PATH.tmp, renamed onto PATH by commit(). A writer that is destroyed
// without commit() (an error on the way) removes its temporary file and leaves PATH as it was.
class CheckpointWriter {
public:
    static constexpr bool loading = false;

    // `compression`: deflate level of the arrays (0 = none; --compress).
    explicit CheckpointWriter(std::string path, int compression = 0)
        : path_(std::move(path)), tmp_(path_ + ".tmp"), file_(create(tmp_), H5Fclose), compression_(compression) {
        if (!file_.ok()) fail("cannot create the file");
    }
    CheckpointWriter(const CheckpointWriter&) = delete;
    CheckpointWriter& operator=(const CheckpointWriter&) = delete;
    ~CheckpointWriter() {
        if (committed_) return;
        file_.release();
        std::error_code ignored;
        std::filesystem::remove(tmp_, ignored);
    }

    template <class T>
    void value(const char* name, const T& v) {
        const auto stored = store(v);
        detail::H5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
        detail::H5Handle attr(
            H5Acreate2(file_.get(), name, detail::h5_native_type<decltype(stored)>(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
            H5Aclose);
        if (!space.ok() || !attr.ok() || H5Awrite(attr.get(), detail::h5_native_type<decltype(stored)>(), &stored) < 0)
            fail(std::string("cannot write '") + name + "'");
    }

    void text(const char* name, const std::string& s) {
        detail::H5Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
        if (!type.ok() || H5Tset_size(type.get(), s.empty() ? 1 : s.size()) < 0) fail("cannot make a text type");
        detail::H5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
        detail::H5Handle attr(H5Acreate2(file_.get(), name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
        const std::string padded = s.empty() ? std::string(1, '\0') : s;
        if (!space.ok() || !attr.ok() || H5Awrite(attr.get(), type.get(), padded.data()) < 0)
            fail(std::string("cannot write '") + name + "'");
    }

    template <class T>
    void values(const char* name, const std::vector<T>& v) {
        static_assert(!std::is_same_v<T, bool>, "store a vector<bool> as bytes");
        const hsize_t n = v.size();
        detail::H5Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
        const hid_t type = detail::h5_native_type<T>();
        detail::H5Handle create(detail::compressed_layout(1, &n, 65536, compression_), H5Pclose);
        detail::H5Handle set(H5Dcreate2(file_.get(), name, type, space.get(), H5P_DEFAULT, create.get(), H5P_DEFAULT),
                             H5Dclose);
        if (!space.ok() || !set.ok() || (n > 0 && H5Dwrite(set.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0))
            fail(std::string("cannot write '") + name + "'");
        if (!set.release()) fail(std::string("cannot close '") + name + "'");
        bytes_ += n * sizeof(T);
    }

    // Closes the file (flushing it) and moves it onto PATH: from here on PATH is this checkpoint.
    void commit() {
        if (!file_.release()) fail("cannot close (flush) the file");
        std::error_code ec;
        std::filesystem::rename(tmp_, path_, ec);
        if (ec) throw CheckpointError("cannot move the checkpoint into place as '" + path_ + "': " + ec.message());
        committed_ = true;
    }

    const std::string& path() const { return path_; }
    std::uint64_t array_bytes() const { return bytes_; }  // the payload of the arrays, for the stats

private:
    static hid_t create(const std::string& tmp) {
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // failures are reported by us, with the file's name
        return H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    }

    template <class T>
    static auto store(const T& v) {
        if constexpr (std::is_same_v<T, bool>) return std::uint8_t(v ? 1 : 0);
        else return v;
    }

    [[noreturn]] void fail(const std::string& what) const {
        throw CheckpointError("cannot write checkpoint '" + path_ + "': " + what + detail::h5_error_text());
    }

    std::string path_, tmp_;
    detail::H5Handle file_;
    int compression_ = 0;
    bool committed_ = false;
    std::uint64_t bytes_ = 0;
};

// Reads one checkpoint into the objects that name their members (the same `checkpoint(a)` that
// wrote them). A missing item means the file is not a checkpoint of this solver.
class CheckpointReader {
public:
    static constexpr bool loading = true;

    explicit CheckpointReader(std::string path) : path_(std::move(path)), file_(open(path_), H5Fclose) {
        if (!file_.ok()) fail("cannot open it");
        if (H5Aexists(file_.get(), "fingerprint") <= 0)
            throw CheckpointError("cannot restart from '" + path_ +
                                  "': it is an HDF5 file but not an mdsl checkpoint (a snapshot?); checkpoints are "
                                  "written by --checkpoint-every, --checkpoint-wall or a SIGTERM");
    }

    template <class T>
    void value(const char* name, T& v) {
        using Stored = std::conditional_t<std::is_same_v<T, bool>, std::uint8_t, T>;
        Stored s{};
        detail::H5Handle attr(open_attribute(name), H5Aclose);
        if (H5Aread(attr.get(), detail::h5_native_type<Stored>(), &s) < 0) fail(std::string("cannot read '") + name + "'");
        if constexpr (std::is_same_v<T, bool>) v = s != 0;
        else v = s;
    }

    void text(const char* name, std::string& s) {
        detail::H5Handle attr(open_attribute(name), H5Aclose);
        detail::H5Handle type(H5Aget_type(attr.get()), H5Tclose);
        if (!type.ok() || H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) > 0)
            fail(std::string("'") + name + "' is not a text");
        std::string buf(H5Tget_size(type.get()), '\0');
        if (H5Aread(attr.get(), type.get(), buf.data()) < 0) fail(std::string("cannot read '") + name + "'");
        s.assign(buf.c_str());
    }

    template <class T>
    void values(const char* name, std::vector<T>& v) {
        if (H5Lexists(file_.get(), name, H5P_DEFAULT) <= 0) missing(name);
        detail::H5Handle set(H5Dopen2(file_.get(), name, H5P_DEFAULT), H5Dclose);
        detail::H5Handle space(set.ok() ? H5Dget_space(set.get()) : -1, H5Sclose);
        if (!set.ok() || !space.ok() || H5Sget_simple_extent_ndims(space.get()) != 1)
            fail(std::string("cannot read '") + name + "'");
        hsize_t n = 0;
        H5Sget_simple_extent_dims(space.get(), &n, nullptr);
        v.resize(std::size_t(n));
        if (n > 0 && H5Dread(set.get(), detail::h5_native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
            fail(std::string("cannot read '") + name + "'");
    }

    const std::string& path() const { return path_; }

private:
    static hid_t open(const std::string& path) {
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
        std::error_code ec;
        if (!std::filesystem::is_regular_file(path, ec))
            throw CheckpointError("cannot restart from '" + path + "': " +
                                  (std::filesystem::exists(path, ec) ? "it is not a file" : "no such file"));
        if (H5Fis_hdf5(path.c_str()) <= 0)
            throw CheckpointError("cannot restart from '" + path + "': it is not an HDF5 file (a checkpoint is one)");
        return H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    }

    hid_t open_attribute(const char* name) {
        if (H5Aexists(file_.get(), name) <= 0) missing(name);
        const hid_t a = H5Aopen(file_.get(), name, H5P_DEFAULT);
        if (a < 0) fail(std::string("cannot open '") + name + "'");
        return a;
    }
    [[noreturn]] void missing(const char* name) const {
        throw CheckpointError("cannot restart from '" + path_ + "': it holds no '" + name +
                              "' (it was not written by a solver of this mdsl version)");
    }
    [[noreturn]] void fail(const std::string& what) const {
        throw CheckpointError("cannot restart from '" + path_ + "': " + what + detail::h5_error_text());
    }

    std::string path_;
    detail::H5Handle file_;
};

// When to write checkpoints: every `every` seconds of simulated time (--checkpoint-every) and/or
// every `wall_every` seconds of wall time (--checkpoint-wall); 0 = not on that clock. The
// simulated schedule is part of the checkpoint, so a continued run writes its checkpoints at the
// same times; the wall clock starts again with each run.
class CheckpointClock {
public:
    CheckpointClock(double every, double wall_every)
        : every_(every), wall_every_(wall_every), next_t_(every), last_(std::chrono::steady_clock::now()) {}

    bool enabled() const { return every_ > 0 || wall_every_ > 0; }

    // Whether a checkpoint is due after the step that reached t; moves the schedules on if so.
    bool due(double t) {
        bool now = false;
        if (every_ > 0 && t >= next_t_ * (1 - 1e-12)) {
            now = true;
            while (next_t_ <= t * (1 + 1e-12)) next_t_ += every_;  // one checkpoint however many times passed
        }
        if (wall_every_ > 0 &&
            std::chrono::duration<double>(std::chrono::steady_clock::now() - last_).count() >= wall_every_)
            now = true;
        if (now) written();
        return now;
    }
    // A checkpoint was written (on schedule or asked for by a signal): the wall clock starts again.
    void written() { last_ = std::chrono::steady_clock::now(); }

    template <class Archive>
    void checkpoint(Archive& a) {
        // A continued run may give another interval: its next checkpoint is still at the time the
        // stopped run had planned, and the new interval counts from there.
        double next = next_t_;
        a.value("checkpoints.next_t", next);
        if (every_ > 0 && next > 0) next_t_ = next;
    }

private:
    double every_, wall_every_, next_t_;
    std::chrono::steady_clock::time_point last_;
};

}  // namespace mdsl
