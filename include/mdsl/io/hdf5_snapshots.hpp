// Snapshot output: one HDF5 file per snapshot plus an XDMF index that ParaView (Xdmf3 reader)
// opens as a time series.
//
// Each file holds /position and /velocity (n x 3, z = 0 in 2D, so every reader sees 3D points),
// /density and /pressure (n), /id (uint32) and /kind (uint8), and root attributes time, step
// and dim. Values are written as double whatever `mdsl::real` is, so post-processing never
// depends on how the solver was built. The XDMF file is rewritten after every snapshot through a
// temporary file and a rename, and each .h5 file is likewise renamed into place once complete,
// so a viewer watching a running simulation never reads a half-written file.
#pragma once

#include <hdf5.h>

#include <charconv>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include "mdsl/config.hpp"
#include "mdsl/io/snapshot.hpp"

namespace mdsl {

namespace detail {

// Closes an HDF5 handle when it goes out of scope (also on the exception path).
class H5Handle {
public:
    using Closer = herr_t (*)(hid_t);
    H5Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
    H5Handle(const H5Handle&) = delete;
    H5Handle& operator=(const H5Handle&) = delete;
    ~H5Handle() { release(); }
    hid_t get() const { return id_; }
    bool ok() const { return id_ >= 0; }
    // Closes now and reports whether that worked (closing a file flushes it, so it can fail).
    bool release() {
        const bool good = id_ < 0 || closer_(id_) >= 0;
        id_ = -1;
        return good;
    }

private:
    hid_t id_;
    Closer closer_;
};

// The most useful lines of HDF5's error stack (outermost call and innermost cause), then clears
// it. HDF5's own printing is switched off by SnapshotWriter, so this is the only report.
inline std::string h5_error_text() {
    std::vector<std::string> lines;
    auto collect = [](unsigned, const H5E_error2_t* err, void* data) -> herr_t {
        auto* out = static_cast<std::vector<std::string>*>(data);
        if (err && err->desc && *err->desc) out->push_back(err->desc);
        return 0;
    };
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect, &lines);
    H5Eclear2(H5E_DEFAULT);
    if (lines.empty()) return "";
    std::string text = " (HDF5: " + lines.front();
    if (lines.size() > 1 && lines.back() != lines.front()) text += "; " + lines.back();
    return text + ")";
}

inline std::string xml_escape(const std::string& s) {
    std::string out;
    for (const char c : s) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            case '\'': out += "&apos;"; break;
            default: out += c;
        }
    }
    return out;
}

}  // namespace detail

class SnapshotWriter {
public:
    SnapshotWriter(std::string dir, std::string basename) : dir_(std::move(dir)), basename_(std::move(basename)) {
        if (basename_.empty()) throw std::invalid_argument("SnapshotWriter: empty file basename");
        std::error_code ec;
        std::filesystem::create_directories(dir_, ec);
        if (ec || !std::filesystem::is_directory(dir_))
            throw std::runtime_error("cannot create output directory '" + dir_ + "'" +
                                     (ec ? ": " + ec.message() : std::string(": a file of that name exists")));
        xdmf_path_ = (std::filesystem::path(dir_) / (basename_ + ".xdmf")).string();
        // HDF5 prints its whole error stack to stderr by default; we report failures ourselves.
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    }

    // Writes dir/basename_NNNNN.h5 (NNNNN = number of snapshots written before) and rewrites the
    // XDMF index; returns the .h5 path.
    std::string write(const SnapshotData& s) {
        validate(s);
        char number[32];
        std::snprintf(number, sizeof number, "_%05zu.h5", entries_.size());
        const std::string file_name = basename_ + number;
        const std::string path = (std::filesystem::path(dir_) / file_name).string();
        const std::string tmp = path + ".tmp";
        try {
            write_h5(tmp, s);
        } catch (...) {
            std::error_code ignored;
            std::filesystem::remove(tmp, ignored);
            throw;
        }
        std::error_code ec;
        std::filesystem::rename(tmp, path, ec);
        if (ec) throw std::runtime_error("cannot move snapshot into place as '" + path + "': " + ec.message());
        entries_.push_back({file_name, s.time, s.n});
        write_xdmf();
        return path;
    }

    const std::string& xdmf_path() const { return xdmf_path_; }
    std::size_t count() const { return entries_.size(); }

private:
    struct Entry {
        std::string file;  // relative to dir_, so the output folder can be moved
        double time;
        std::size_t n;
    };

    static void validate(const SnapshotData& s) {
        if (s.dim < 1 || s.dim > 3)
            throw std::invalid_argument("SnapshotWriter: dim must be 1, 2 or 3, got " + std::to_string(s.dim));
        if (s.n == 0) return;
        for (int d = 0; d < s.dim; ++d)
            if (!s.pos[std::size_t(d)] || !s.vel[std::size_t(d)])
                throw std::invalid_argument("SnapshotWriter: missing position or velocity component " +
                                            std::to_string(d));
        if (!s.density || !s.pressure || !s.id || !s.kind)
            throw std::invalid_argument("SnapshotWriter: missing density, pressure, id or kind array");
    }

    void fail(const std::string& what, const std::string& path) const {
        throw std::runtime_error("cannot write snapshot '" + path + "': " + what + detail::h5_error_text());
    }

    void write_dataset(hid_t file, const char* name, int rank, const hsize_t* dims, hid_t file_type,
                       hid_t mem_type, const void* data, const std::string& path) const {
        detail::H5Handle space(H5Screate_simple(rank, dims, nullptr), H5Sclose);
        if (!space.ok()) fail(std::string("cannot create dataspace for ") + name, path);
        detail::H5Handle set(H5Dcreate2(file, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                             H5Dclose);
        if (!set.ok()) fail(std::string("cannot create dataset ") + name, path);
        // Zero particles: an empty dataset, nothing to transfer.
        if (dims[0] > 0 && H5Dwrite(set.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
            fail(std::string("cannot write dataset ") + name, path);
        if (!set.release()) fail(std::string("cannot close dataset ") + name, path);
    }

    template <class T>
    void write_attribute(hid_t file, const char* name, hid_t file_type, hid_t mem_type, const T& value,
                         const std::string& path) const {
        detail::H5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
        detail::H5Handle attr(H5Acreate2(file, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
        if (!space.ok() || !attr.ok() || H5Awrite(attr.get(), mem_type, &value) < 0)
            fail(std::string("cannot write attribute ") + name, path);
    }

    // n x 3 doubles, point-major, with the components past dim set to 0.
    const double* interleave(const std::array<const real*, 3>& comp, const SnapshotData& s) {
        xyz_.assign(3 * s.n, 0.0);
        for (int d = 0; d < s.dim; ++d) {
            const real* src = comp[std::size_t(d)];
            for (std::size_t i = 0; i < s.n; ++i) xyz_[3 * i + std::size_t(d)] = double(src[i]);
        }
        return xyz_.data();
    }

    // A template so that the branch not taken is discarded (real = double copies nothing).
    template <class T>
    const double* as_double(const T* src, std::size_t n) {
        if constexpr (std::is_same_v<T, double>) {
            return src;
        } else {
            scalar_.resize(n);
            for (std::size_t i = 0; i < n; ++i) scalar_[i] = double(src[i]);
            return scalar_.data();
        }
    }

    void write_h5(const std::string& path, const SnapshotData& s) {
        detail::H5Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
        if (!file.ok()) fail("cannot create file", path);
        const hsize_t vec_dims[2] = {hsize_t(s.n), 3};
        const hsize_t dims[1] = {hsize_t(s.n)};
        const hid_t f = file.get();
        write_dataset(f, "position", 2, vec_dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, interleave(s.pos, s), path);
        write_dataset(f, "velocity", 2, vec_dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, interleave(s.vel, s), path);
        write_dataset(f, "density", 1, dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, as_double(s.density, s.n), path);
        write_dataset(f, "pressure", 1, dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, as_double(s.pressure, s.n), path);
        write_dataset(f, "id", 1, dims, H5T_STD_U32LE, H5T_NATIVE_UINT32, s.id, path);
        write_dataset(f, "kind", 1, dims, H5T_STD_U8LE, H5T_NATIVE_UINT8, s.kind, path);
        const double time = s.time;
        const std::uint64_t step = s.step;
        const std::int32_t dim = s.dim;
        write_attribute(f, "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, time, path);
        write_attribute(f, "step", H5T_STD_U64LE, H5T_NATIVE_UINT64, step, path);
        write_attribute(f, "dim", H5T_STD_I32LE, H5T_NATIVE_INT32, dim, path);
        if (!file.release()) fail("cannot close (flush) file", path);
    }

    // Shortest text that reads back as the same double (0.1, not 0.10000000000000001).
    static std::string shortest(double v) {
        char buf[32];
        const auto res = std::to_chars(buf, buf + sizeof buf, v);
        return std::string(buf, res.ptr);
    }

    void write_xdmf() const {
        std::ostringstream x;
        const std::string base = detail::xml_escape(basename_);
        x << "<?xml version=\"1.0\" ?>\n"
          << "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n"
          << "  <Domain>\n"
          << "    <Grid Name=\"" << base << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
        for (std::size_t k = 0; k < entries_.size(); ++k) {
            const Entry& e = entries_[k];
            const std::string file = detail::xml_escape(e.file);
            auto item = [&](const char* set, const char* number_type, int precision, bool vector) {
                x << "          <DataItem Dimensions=\"" << e.n << (vector ? " 3" : "") << "\" NumberType=\""
                  << number_type << "\" Precision=\"" << precision << "\" Format=\"HDF\">" << file << ":/" << set
                  << "</DataItem>\n";
            };
            auto attribute = [&](const char* name, const char* type, const char* number_type, int precision) {
                const bool vector = std::string(type) == "Vector";
                x << "        <Attribute Name=\"" << name << "\" AttributeType=\"" << type << "\" Center=\"Node\">\n";
                item(name, number_type, precision, vector);
                x << "        </Attribute>\n";
            };
            x << "      <Grid Name=\"" << base << "_" << k << "\" GridType=\"Uniform\">\n"
              << "        <Time Value=\"" << shortest(e.time) << "\"/>\n"
              << "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << e.n
              << "\" NodesPerElement=\"1\"/>\n"
              << "        <Geometry GeometryType=\"XYZ\">\n";
            item("position", "Float", 8, true);
            x << "        </Geometry>\n";
            attribute("velocity", "Vector", "Float", 8);
            attribute("density", "Scalar", "Float", 8);
            attribute("pressure", "Scalar", "Float", 8);
            attribute("id", "Scalar", "UInt", 4);
            attribute("kind", "Scalar", "UChar", 1);
            x << "      </Grid>\n";
        }
        x << "    </Grid>\n  </Domain>\n</Xdmf>\n";

        const std::string tmp = xdmf_path_ + ".tmp";
        {
            std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
            out << x.str();
            out.close();
            if (!out) throw std::runtime_error("cannot write XDMF index '" + tmp + "'");
        }
        std::error_code ec;
        std::filesystem::rename(tmp, xdmf_path_, ec);
        if (ec) throw std::runtime_error("cannot move XDMF index into place as '" + xdmf_path_ + "': " + ec.message());
    }

    std::string dir_, basename_, xdmf_path_;
    std::vector<Entry> entries_;
    std::vector<double> xyz_, scalar_;  // conversion buffers, reused between snapshots
};

}  // namespace mdsl
