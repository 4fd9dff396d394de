// Snapshot output: one HDF5 file per snapshot, and XDMF files that ParaView opens as a time series
// of two blocks, the fluid and the walls.
//
// HDF5, DIR/BASE_NNNNN.h5 (NNNNN = snapshot number, 0 at the start, 5 digits or more):
//   attributes time (double, s), step (uint64), dim (int32) on the root group, and one double
//   per run-time parameter of the solver (\runtime), named after it, with the value of the run
//   /fluid and /walls, one group per kind of particle (walls: every particle that is not fluid),
//   each with its particles sorted by id:
//     position, velocity   n x 3 double (z = 0 in 2D, so every reader sees 3D points)
//     density, pressure    n double
//     id                   n uint32, the stable particle id
//     kind                 n uint8, 0 fluid, 1 wall
//     connectivity         n uint32 = 0 .. n-1: one vertex cell per particle. XDMF readers need it:
//                          without it the Xdmf3 readers ParaView opens by default make no cells,
//                          and the Points and Surface views show nothing.
//   Values are written as double whatever `mdsl::real` is, so post-processing never depends on
//   how the solver was built. A group with no particles holds empty datasets.
//
// XDMF (XDMFReader, Xdmf3ReaderS and Xdmf3ReaderT all read it). Every XDMF file holds two time
// series side by side, `fluid` and `walls`, so that ParaView shows two blocks that keep their
// place (and a user's hiding or colouring) from one time to the next:
//   DIR/BASE_NNNNN.xmf        snapshot N alone: per kind, a grid of one vertex cell per particle
//   DIR/BASE_FFFFF-LLLLL.xmf  snapshots F..L, a complete group of 10, 100, 1000, ... of them,
//                             XIncluding the ten groups (or snapshots) one level down
//   DIR/BASE.xdmf             the whole run: XIncludes the fewest complete groups that cover it
//                             (1234 snapshots: 0-999, 1000-1099, 1100-1199, 1200-1209, 1210-1219,
//                             1220-1229, then 1230 .. 1233 one by one)
//   DIR/BASE_fluid.xdmf,      the same index with one series only, the fluid's or the walls'.
//   DIR/BASE_walls.xdmf       ParaView's default reader (Xdmf3ReaderS) merges the two series of
//                             BASE.xdmf into one dataset, so colouring it by pressure takes the
//                             walls' range (130 kPa in a corner of the demo); BASE_fluid.xdmf
//                             shows the fluid alone, with the fluid's range, in every reader.
// Every file is written under a temporary name and renamed into place, a group is written once,
// when it is complete, and the index only refers to files already in place: a viewer or a kill
// at any moment sees a whole series. The work per snapshot does not grow with the number of
// snapshots before it (the index lists at most 9 entries per decimal digit of the count, per kind), where
// one index listing every snapshot, rewritten after each, made the cost of a run quadratic.
//
// At the start the writer removes the files of an earlier run of the same BASE in DIR (the names
// above, and their temporary `.tmp` names a killed run leaves behind), so that the folder holds
// one series. Nothing else in DIR is touched.
#pragma once

#include <hdf5.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include "mdsl/config.hpp"
#include "mdsl/io/snapshot.hpp"
#include "mdsl/io/snapshot_names.hpp"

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

// Why an HDF5 call failed, then clears HDF5's error stack. HDF5's own printing is switched off by
// SnapshotWriter, so this is the only report. The operating system's reason (HDF5's file driver
// records errno in its message: "errno = 28, error message = 'No space left on device'") comes
// first, as a user can act on it; then the outermost and innermost HDF5 descriptions.
inline std::string h5_error_text() {
    std::vector<std::string> lines;
    auto collect = [](unsigned, const H5E_error2_t* err, void* data) -> herr_t {
        auto* out = static_cast<std::vector<std::string>*>(data);
        if (err && err->desc && *err->desc) out->push_back(err->desc);
        return 0;
    };
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect, &lines);
    H5Eclear2(H5E_DEFAULT);
    std::string reason;
    for (const std::string& line : lines) {
        const std::size_t at = line.find("errno = ");
        if (at == std::string::npos) continue;
        int code = 0;
        const char* first = line.c_str() + at + 8;
        if (std::from_chars(first, line.c_str() + line.size(), code).ec == std::errc() && code > 0) {
            reason = std::strerror(code);
            break;
        }
    }
    // With the reason known, HDF5's outermost description says enough (its innermost one is the
    // driver's long record of the failed call).
    if (!reason.empty()) return ": " + reason + (lines.empty() ? "" : " (HDF5: " + lines.front() + ")");
    if (lines.empty()) return "";
    std::string text = " (HDF5: " + lines.front();
    if (lines.size() > 1 && lines.back() != lines.front()) text += "; " + lines.back();
    return text + ")";
}

// The dataset creation properties of a dataset of dims[0] rows (rank 1 or 2): H5P_DEFAULT
// (contiguous) without compression, else chunks of up to `chunk_rows` rows compressed with deflate
// at `level`. A dataset of no rows stays contiguous (HDF5 refuses chunks of size 0).
inline hid_t compressed_layout(int rank, const hsize_t* dims, std::size_t chunk_rows, int level) {
    if (level <= 0 || dims[0] == 0) return H5Pcopy(H5P_DATASET_CREATE_DEFAULT);
    const hid_t plist = H5Pcreate(H5P_DATASET_CREATE);
    const hsize_t chunk[2] = {std::min<hsize_t>(dims[0], hsize_t(chunk_rows)), rank == 2 ? dims[1] : 1};
    if (plist < 0 || H5Pset_chunk(plist, rank, chunk) < 0 || H5Pset_deflate(plist, unsigned(level)) < 0) {
        if (plist >= 0) H5Pclose(plist);
        return -1;
    }
    return plist;
}

// Whether this HDF5 library can compress (its deflate filter needs zlib).
inline bool deflate_available() { return H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0; }

}  // namespace detail

class SnapshotWriter {
public:
    SnapshotWriter(std::string dir, std::string basename) : dir_(std::move(dir)), basename_(std::move(basename)) {
        if (basename_.empty()) throw std::invalid_argument("SnapshotWriter: empty file basename");
        // The basename goes into file names, XML text and XInclude URIs unescaped.
        for (const char c : basename_)
            if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
                throw std::invalid_argument("SnapshotWriter: the file basename '" + basename_ +
                                            "' may only hold letters, digits, '_', '-' and '.'");
        std::error_code ec;
        std::filesystem::create_directories(dir_, ec);
        if (ec || !std::filesystem::is_directory(dir_))
            throw std::runtime_error("cannot create output directory '" + dir_ + "'" +
                                     (ec ? ": " + ec.message() : std::string(": a file of that name exists")));
        xdmf_path_ = (std::filesystem::path(dir_) / (basename_ + ".xdmf")).string();
        // HDF5 prints its whole error stack to stderr by default; we report failures ourselves.
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
        remove_earlier_run();
    }

    // A writer that continues a series of `count` snapshots (a run continued from a checkpoint
    // written after its snapshot count - 1): the snapshots numbered count and up, the groups that
    // reach them and the temporary files of the stopped run are removed, the earlier ones stay,
    // and the indexes list exactly those; the next write() is snapshot `count`.
    struct Continue {
        std::size_t count;
    };
    SnapshotWriter(std::string dir, std::string basename, Continue from)
        : dir_(std::move(dir)), basename_(std::move(basename)) {
        xdmf_path_ = (std::filesystem::path(dir_) / (basename_ + ".xdmf")).string();
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
        std::error_code ec;
        if (!std::filesystem::is_directory(dir_, ec))
            throw std::runtime_error("cannot continue the snapshots in '" + dir_ +
                                     "': the folder is gone (the checkpoint's run wrote " +
                                     std::to_string(from.count) + " snapshots there)");
        std::vector<std::filesystem::path> stale;
        for (std::filesystem::directory_iterator it(dir_, ec), end; !ec && it != end; it.increment(ec)) {
            const std::string name = it->path().filename().string();
            if (!ours(name) || it->is_directory()) continue;
            if (name.size() > 4 && name.compare(name.size() - 4, 4, ".tmp") == 0) stale.push_back(it->path());
            else if (it->path().extension() == ".xdmf") stale.push_back(it->path());  // rewritten below
            else if (last_number(name) >= from.count) stale.push_back(it->path());
        }
        if (ec) throw std::runtime_error("cannot list output directory '" + dir_ + "': " + ec.message());
        std::stable_partition(stale.begin(), stale.end(),
                              [&](const std::filesystem::path& p) { return p.extension() == ".xdmf"; });
        for (const auto& p : stale) {
            std::filesystem::remove(p, ec);
            if (ec) throw std::runtime_error("cannot remove '" + p.string() + "' of the stopped run: " + ec.message());
        }
        for (std::size_t k = from.count > 0 ? from.count - 1 : 0; k < from.count; ++k)
            if (!std::filesystem::exists(in_dir(numbered(k) + ".h5"), ec))
                throw std::runtime_error("cannot continue the snapshots in '" + dir_ + "': " + numbered(k) +
                                         ".h5, written before the checkpoint, is missing");
        count_ = from.count;
        if (count_ > 0) {
            const std::vector<std::string> parts = index_parts(count_);
            write_text(xdmf_path_, series_xml(parts));
            for (const char* kind : kinds) write_text(kind_index_path(kind), series_xml(parts, {kind}));
        }
    }

    // More attributes of the root group of every snapshot (the run-time parameters: name, value).
    void set_attributes(std::vector<std::pair<std::string, double>> attributes) { attributes_ = std::move(attributes); }

    // Writes DIR/BASE_NNNNN.h5 (NNNNN = number of snapshots written before) and its XDMF piece,
    // any group of pieces it completes, and the index; returns the .h5 path.
    std::string write(const SnapshotData& s) {
        validate(s);
        const std::size_t k = count_;
        const std::string h5_name = numbered(k) + ".h5";
        const std::string path = in_dir(h5_name);
        const std::string tmp = path + ".tmp";
        const Blocks blocks = sort_into_blocks(s);
        try {
            write_h5(tmp, path, s, blocks);
        } catch (...) {
            std::error_code ignored;
            std::filesystem::remove(tmp, ignored);
            throw;
        }
        std::error_code ec;
        std::filesystem::rename(tmp, path, ec);
        if (ec) throw std::runtime_error("cannot move snapshot into place as '" + path + "': " + ec.message());

        write_text(in_dir(numbered(k) + ".xmf"), snapshot_xml(h5_name, s.time, blocks));
        // The groups this snapshot completes, smallest first: each includes ten complete ones.
        for (std::size_t size = 10; (k + 1) % size == 0; size *= 10) {
            const std::size_t first = k + 1 - size;
            std::vector<std::string> parts;
            for (std::size_t j = 0; j < 10; ++j) parts.push_back(piece_name(first + j * (size / 10), size / 10));
            write_text(in_dir(piece_name(first, size)), series_xml(parts));
            if (size > std::numeric_limits<std::size_t>::max() / 10) break;
        }
        const std::vector<std::string> parts = index_parts(k + 1);
        write_text(xdmf_path_, series_xml(parts));
        for (const char* kind : kinds) write_text(kind_index_path(kind), series_xml(parts, {kind}));
        ++count_;  // only once the index lists it
        return path;
    }

    // Datasets of the snapshots from now on chunked (a slab of rows per chunk) and compressed with
    // deflate at `level` (1-9; 0 = contiguous and uncompressed, the default). Readers need nothing
    // to be told: HDF5 decompresses on reading, and ParaView's readers go through HDF5.
    void set_compression(int level) { compression_ = level; }

    const std::string& xdmf_path() const { return xdmf_path_; }
    // The index of one kind's series alone ("fluid" or "walls").
    std::string kind_index_path(const std::string& kind) const { return in_dir(basename_ + "_" + kind + ".xdmf"); }
    std::size_t count() const { return count_; }
    // Bytes of XDMF text written so far (pieces, groups, index): what the cost of the index is made of.
    std::uintmax_t xml_bytes_written() const { return xml_bytes_; }

private:
    // Particles of one kind: rows [begin, end) of order_, sorted by id.
    struct Block {
        const char* name;
        std::size_t begin, end;
        std::size_t size() const { return end - begin; }
    };
    using Blocks = std::array<Block, 2>;

    std::string in_dir(const std::string& name) const { return (std::filesystem::path(dir_) / name).string(); }

    std::string numbered(std::size_t k) const {
        char number[32];
        std::snprintf(number, sizeof number, "_%05zu", k);
        return basename_ + number;
    }

    // The XDMF file of snapshots first .. first + size - 1 (size 1: one snapshot).
    std::string piece_name(std::size_t first, std::size_t size) const {
        if (size == 1) return numbered(first) + ".xmf";
        char range[48];
        std::snprintf(range, sizeof range, "-%05zu.xmf", first + size - 1);
        return numbered(first) + range;
    }

    bool ours(const std::string& name) const { return is_snapshot_file(basename_, name); }

    // The last snapshot number a file of ours holds: N of BASE_NNNNN.h5 or .xmf, L of
    // BASE_FFFFF-LLLLL.xmf (0 for the indexes).
    std::size_t last_number(const std::string& name) const {
        if (name.rfind(basename_ + "_", 0) != 0) return 0;
        std::string rest = name.substr(basename_.size() + 1);
        rest = rest.substr(0, rest.find('.'));
        const std::size_t dash = rest.find('-');
        if (dash != std::string::npos) rest = rest.substr(dash + 1);
        std::size_t n = 0;
        for (const char c : rest) {
            if (c < '0' || c > '9') return 0;
            n = 10 * n + std::size_t(c - '0');
        }
        return n;
    }

    void remove_earlier_run() const {
        std::vector<std::filesystem::path> found;
        std::error_code ec;
        for (std::filesystem::directory_iterator it(dir_, ec), end; !ec && it != end; it.increment(ec)) {
            const std::string name = it->path().filename().string();
            if (ours(name) && !it->is_directory()) found.push_back(it->path());
        }
        if (ec) throw std::runtime_error("cannot list output directory '" + dir_ + "': " + ec.message());
        // The indexes first, so that no index ever refers to a file already gone.
        std::stable_partition(found.begin(), found.end(),
                              [&](const std::filesystem::path& p) { return p.extension() == ".xdmf"; });
        for (const auto& p : found) {
            std::filesystem::remove(p, ec);
            if (ec)
                throw std::runtime_error("cannot remove '" + p.string() + "' of an earlier run: " + ec.message());
        }
    }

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

    // order_ = the particle rows, fluid first, each kind sorted by id (the solver reorders
    // particles every step; sorted, row i of a block is the same particle from one snapshot to
    // the next as long as none leaves).
    Blocks sort_into_blocks(const SnapshotData& s) {
        if (s.n > std::size_t(std::numeric_limits<std::uint32_t>::max()))
            throw std::length_error("SnapshotWriter: more than 2^32-1 particles");
        order_.resize(s.n);
        std::iota(order_.begin(), order_.end(), std::uint32_t(0));
        auto is_wall = [&](std::size_t i) { return s.kind[i] != SnapshotData::fluid; };
        std::sort(order_.begin(), order_.end(), [&](std::uint32_t a, std::uint32_t b) {
            return std::make_pair(is_wall(a), s.id[a]) < std::make_pair(is_wall(b), s.id[b]);
        });
        const std::size_t n_fluid =
            std::size_t(std::find_if(order_.begin(), order_.end(), is_wall) - order_.begin());
        return {Block{"fluid", 0, n_fluid}, Block{"walls", n_fluid, s.n}};
    }

    [[noreturn]] void fail(const std::string& what, const std::string& path) const {
        throw std::runtime_error("cannot write snapshot '" + path + "': " + what + detail::h5_error_text());
    }

    // A dataset of dims[0] rows of `cols` values each (rank 1: cols = 1), written in slabs of
    // slab_rows rows: fill(buf, r0, r1) puts rows [r0, r1) into buf. The conversion buffer is
    // one slab, not the whole dataset: a snapshot costs O(slab) memory beyond the particles,
    // where whole-dataset buffers cost 45 bytes per particle at the run's peak.
    template <class T, class Fill>
    void write_dataset(hid_t group, const char* name, int rank, const hsize_t* dims, hid_t file_type,
                       hid_t mem_type, std::vector<T>& buf, Fill&& fill, const std::string& path) const {
        detail::H5Handle space(H5Screate_simple(rank, dims, nullptr), H5Sclose);
        if (!space.ok()) fail(std::string("cannot create dataspace for ") + name, path);
        const std::size_t rows = std::size_t(dims[0]);
        const std::size_t cols = rank == 2 ? std::size_t(dims[1]) : 1;
        detail::H5Handle create(detail::compressed_layout(rank, dims, slab_rows, compression_), H5Pclose);
        detail::H5Handle set(H5Dcreate2(group, name, file_type, space.get(), H5P_DEFAULT, create.get(), H5P_DEFAULT),
                             H5Dclose);
        if (!set.ok()) fail(std::string("cannot create dataset ") + name, path);
        // Zero particles: an empty dataset, nothing to transfer.
        for (std::size_t r0 = 0; r0 < rows; r0 += slab_rows) {
            const std::size_t r1 = std::min(rows, r0 + slab_rows);
            buf.resize((r1 - r0) * cols);
            fill(buf.data(), r0, r1);
            const hsize_t start[2] = {hsize_t(r0), 0}, count[2] = {hsize_t(r1 - r0), hsize_t(cols)};
            detail::H5Handle mem(H5Screate_simple(rank, count, nullptr), H5Sclose);
            if (!mem.ok() || H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr) < 0 ||
                H5Dwrite(set.get(), mem_type, mem.get(), space.get(), H5P_DEFAULT, buf.data()) < 0)
                fail(std::string("cannot write dataset ") + name, path);
        }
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

    void write_block(hid_t file, const SnapshotData& s, const Block& b, const std::string& path) {
        detail::H5Handle group(H5Gcreate2(file, b.name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
        if (!group.ok()) fail(std::string("cannot create group ") + b.name, path);
        const hid_t g = group.get();
        const hsize_t vec_dims[2] = {hsize_t(b.size()), 3};
        const hsize_t dims[1] = {hsize_t(b.size())};
        const std::uint32_t* rows = order_.data() + b.begin;
        // Rows [r0, r1) of the block of a vector field as 3 doubles each, components past dim = 0.
        auto xyz = [&](const std::array<const real*, 3>& comp) {
            return [&, comp](double* out, std::size_t r0, std::size_t r1) {
                for (std::size_t j = r0; j < r1; ++j)
                    for (std::size_t d = 0; d < 3; ++d)
                        out[3 * (j - r0) + d] = int(d) < s.dim ? double(comp[d][rows[j]]) : 0.0;
            };
        };
        auto column = [&](auto* src) {
            return [&, src](auto* out, std::size_t r0, std::size_t r1) {
                using Out = std::remove_pointer_t<decltype(out)>;
                for (std::size_t j = r0; j < r1; ++j) out[j - r0] = static_cast<Out>(src[rows[j]]);
            };
        };
        write_dataset(g, "position", 2, vec_dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, real_buf_, xyz(s.pos), path);
        write_dataset(g, "velocity", 2, vec_dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, real_buf_, xyz(s.vel), path);
        write_dataset(g, "density", 1, dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, real_buf_, column(s.density), path);
        write_dataset(g, "pressure", 1, dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, real_buf_, column(s.pressure), path);
        write_dataset(g, "id", 1, dims, H5T_STD_U32LE, H5T_NATIVE_UINT32, index_, column(s.id), path);
        write_dataset(g, "kind", 1, dims, H5T_STD_U8LE, H5T_NATIVE_UINT8, kind_, column(s.kind), path);
        write_dataset(g, "connectivity", 1, dims, H5T_STD_U32LE, H5T_NATIVE_UINT32, index_,
                      [](std::uint32_t* out, std::size_t r0, std::size_t r1) {
                          for (std::size_t j = r0; j < r1; ++j) out[j - r0] = std::uint32_t(j);
                      },
                      path);
        if (!group.release()) fail(std::string("cannot close group ") + b.name, path);
    }

    // Writes the snapshot to `tmp`; errors name `path`, the file the user will look for.
    void write_h5(const std::string& tmp, const std::string& path, const SnapshotData& s, const Blocks& blocks) {
        detail::H5Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
        if (!file.ok()) fail("cannot create file", path);
        const hid_t f = file.get();
        const double time = s.time;
        const std::uint64_t step = s.step;
        const std::int32_t dim = s.dim;
        write_attribute(f, "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, time, path);
        write_attribute(f, "step", H5T_STD_U64LE, H5T_NATIVE_UINT64, step, path);
        write_attribute(f, "dim", H5T_STD_I32LE, H5T_NATIVE_INT32, dim, path);
        for (const auto& [name, value] : attributes_)
            write_attribute(f, name.c_str(), H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, value, path);
        for (const Block& b : blocks) write_block(f, s, b, path);
        if (!file.release()) fail("cannot close (flush) file", path);
    }

    // Shortest text that reads back as the same double (0.1, not 0.10000000000000001).
    static std::string shortest(double v) {
        char buf[32];
        const auto res = std::to_chars(buf, buf + sizeof buf, v);
        return std::string(buf, res.ptr);
    }

    static constexpr const std::array<const char*, 2>& kinds = snapshot_kinds;  // the order of the Blocks

    static std::string document(const std::string& collections) {
        return "<?xml version=\"1.0\" ?>\n"
               "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n"
               "  <Domain>\n" +
               collections + "  </Domain>\n</Xdmf>\n";
    }

    // One time series per kind of particle, side by side in the domain. As separate series (not
    // one series of fluid-and-walls snapshots) each kind is one block with the same name at every
    // time, so that ParaView keeps a hidden or recoloured block so when the time changes.
    static std::string collection(const std::string& kind, const std::string& entries) {
        return "    <Grid Name=\"" + kind + "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n" +
               entries + "    </Grid>\n";
    }

    // The series of the XDMF files `parts` (snapshots or groups), in order, through XIncludes.
    // Both Xdmf3 (which resolves XIncludes itself, and only with an xpointer, and fails on one
    // that selects nothing) and libxml2 (for the legacy XDMFReader) read this form: the xpointer
    // takes the children of a kind's series in the included file, which are the includes of a
    // group as they are (Xdmf3 follows them in turn) or one snapshot's grid.
    // `which`: the kinds whose series to list (both for BASE.xdmf and the groups).
    static std::string series_xml(const std::vector<std::string>& parts,
                                  const std::vector<std::string>& which = {kinds.begin(), kinds.end()}) {
        std::string collections;
        for (const std::string& kind : which) {
            std::string entries;
            for (const std::string& file : parts)
                entries += "      <xi:include href=\"" + file + "\" xpointer=\"xpointer(/Xdmf/Domain/Grid[@Name='" +
                           kind + "']/*)\"/>\n";
            collections += collection(kind, entries);
        }
        return document(collections);
    }

    // One snapshot: per kind, a grid of vertex cells with the time, or, with no particles of that
    // kind, an empty collection with the time (XDMFReader rejects a grid of no elements; Xdmf3
    // rejects an include that selects nothing).
    static std::string snapshot_xml(const std::string& h5, double time, const Blocks& blocks) {
        const std::string time_xml = "          <Time Value=\"" + shortest(time) + "\"/>\n";
        std::string collections;
        for (const Block& b : blocks) {
            std::string x;
            if (b.size() == 0) {
                x = std::string("        <Grid Name=\"") + b.name +
                    "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n" + time_xml + "        </Grid>\n";
                collections += collection(b.name, x);
                continue;
            }
            const std::string n = std::to_string(b.size());
            const std::string at = h5 + ":/" + b.name + "/";
            auto item = [&](const char* set, const char* number_type, int precision, bool vector) {
                return "<DataItem Dimensions=\"" + n + (vector ? " 3" : "") + "\" NumberType=\"" + number_type +
                       "\" Precision=\"" + std::to_string(precision) + "\" Format=\"HDF\">" + at + set +
                       "</DataItem>\n";
            };
            auto attribute = [&](const char* name, const char* type, const char* number_type, int precision) {
                return "          <Attribute Name=\"" + std::string(name) + "\" AttributeType=\"" + type +
                       "\" Center=\"Node\">\n            " +
                       item(name, number_type, precision, std::string(type) == "Vector") + "          </Attribute>\n";
            };
            x = "        <Grid Name=\"" + std::string(b.name) + "\" GridType=\"Uniform\">\n" + time_xml +
                "          <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" + n +
                "\" NodesPerElement=\"1\">\n            " + item("connectivity", "UInt", 4, false) +
                "          </Topology>\n"
                "          <Geometry GeometryType=\"XYZ\">\n            " + item("position", "Float", 8, true) +
                "          </Geometry>\n" +
                attribute("velocity", "Vector", "Float", 8) + attribute("density", "Scalar", "Float", 8) +
                attribute("pressure", "Scalar", "Float", 8) + attribute("id", "Scalar", "UInt", 4) +
                attribute("kind", "Scalar", "UChar", 1) + "        </Grid>\n";
            collections += collection(b.name, x);
        }
        return document(collections);
    }

    // What the index of `count` snapshots includes: the largest complete groups first, then the
    // rest by tens.
    std::vector<std::string> index_parts(std::size_t count) const {
        std::size_t size = 1;
        while (size <= count / 10) size *= 10;
        std::vector<std::string> parts;
        std::size_t first = 0;
        for (; size >= 1; size /= 10) {
            for (; first + size <= count; first += size) parts.push_back(piece_name(first, size));
            if (size == 1) break;
        }
        return parts;
    }

    // Writes `text` to path.tmp and renames it onto path; errors name the operating system's reason.
    void write_text(const std::string& path, const std::string& text) {
        const std::string tmp = path + ".tmp";
        auto fail_io = [&](const char* what, int err) {
            std::error_code ignored;
            std::filesystem::remove(tmp, ignored);
            throw std::runtime_error(std::string("cannot ") + what + " XDMF file '" + path + "': " + std::strerror(err));
        };
        std::FILE* out = std::fopen(tmp.c_str(), "wb");
        if (!out) fail_io("create", errno);
        errno = 0;
        const bool written = std::fwrite(text.data(), 1, text.size(), out) == text.size() && std::fflush(out) == 0;
        const int write_err = errno;
        const bool closed = std::fclose(out) == 0;
        if (!written) fail_io("write", write_err ? write_err : EIO);
        if (!closed) fail_io("close (flush)", errno ? errno : EIO);
        std::error_code ec;
        std::filesystem::rename(tmp, path, ec);
        if (ec) throw std::runtime_error("cannot move XDMF file into place as '" + path + "': " + ec.message());
        xml_bytes_ += text.size();
    }

    std::string dir_, basename_, xdmf_path_;
    std::vector<std::pair<std::string, double>> attributes_;  // more root attributes (set_attributes)
    std::size_t count_ = 0;
    int compression_ = 0;
    std::uintmax_t xml_bytes_ = 0;
    // Rows of one slab: 3 doubles each at most, 384 KiB of conversion buffer.
    static constexpr std::size_t slab_rows = 16384;
    std::vector<std::uint32_t> order_;              // particle rows, fluid first, each kind by id
    std::vector<double> real_buf_;                  // conversion buffers of one slab, reused
    std::vector<std::uint32_t> index_;
    std::vector<std::uint8_t> kind_;
};

}  // namespace mdsl
