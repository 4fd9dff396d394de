// CSV output of fluid particles, for quick looks and for comparisons with published data in
// scripts (pandas, numpy.loadtxt) without an HDF5 reader.
//
// One header line, `t,id,x,y,rho` (2D) or `t,id,x,y,z,rho` (3D) followed by the requested extra
// fields, then one block of rows per snapshot: fluid particles only, sorted by id so that blocks
// line up row by row although the solver reorders particles every step. Numbers use %.9g, enough
// to round-trip a float and to resolve double results far below SPH's discretisation error; the
// time is written in its shortest exact form (0.7, and 0.7000000000000001 only if it were that),
// so that it reads back as the same double as the snapshot's time attribute.
#pragma once

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <stdexcept>
#include <string>
#include <vector>

#include "mdsl/config.hpp"
#include "mdsl/io/error_text.hpp"
#include "mdsl/io/snapshot.hpp"

namespace mdsl {

class CsvWriter {
public:
    CsvWriter(const std::string& path, int dim, const std::vector<std::string>& extra_fields)
        : path_(path), dim_(dim) {
        if (dim != 2 && dim != 3)
            throw std::invalid_argument("CsvWriter: dim must be 2 or 3, got " + std::to_string(dim));
        const std::vector<std::string> available = available_fields(dim);
        for (const std::string& f : extra_fields) {
            const auto it = std::find(available.begin(), available.end(), f);
            if (it == available.end()) throw std::invalid_argument(unknown_field_message(f, dim));
            if (std::find(fields_.begin(), fields_.end(), field_of(f)) != fields_.end())
                throw std::invalid_argument("CSV field '" + f + "' is listed twice");
            fields_.push_back(field_of(f));
        }
        file_ = std::fopen(path.c_str(), "w");
        if (!file_) throw std::runtime_error("cannot open CSV file '" + path + "' for writing: " + system_error_text(errno));
        std::string header = dim == 2 ? "t,id,x,y,rho" : "t,id,x,y,z,rho";
        for (const std::string& f : extra_fields) header += "," + f;
        header += "\n";
        put(header.c_str());
        flush();
    }

    // A writer that continues the file of a run stopped after `bytes` bytes of it (a checkpoint's
    // record): what the stopped run wrote after that is cut off, and the rows go on from there.
    struct Continue {
        std::uint64_t bytes;
    };
    CsvWriter(const std::string& path, int dim, const std::vector<std::string>& extra_fields, Continue from)
        : path_(path), dim_(dim) {
        for (const std::string& f : extra_fields) fields_.push_back(field_of(f));
        std::error_code ec;
        const std::uintmax_t size = std::filesystem::file_size(path, ec);
        if (ec || size < from.bytes)
            throw std::runtime_error("cannot continue CSV file '" + path + "': " +
                                     (ec ? ec.message() : "it is shorter (" + std::to_string(size) +
                                                              " bytes) than when the checkpoint was written (" +
                                                              std::to_string(from.bytes) + " bytes)"));
        std::filesystem::resize_file(path, from.bytes, ec);
        if (ec) throw std::runtime_error("cannot cut CSV file '" + path + "' back to the checkpoint: " + ec.message());
        file_ = std::fopen(path.c_str(), "ab");
        if (!file_) throw std::runtime_error("cannot open CSV file '" + path + "' for writing: " + system_error_text(errno));
        bytes_ = from.bytes;
    }

    // Bytes written so far (the header and the complete snapshots' rows).
    std::uint64_t bytes() const { return bytes_; }

    CsvWriter(const CsvWriter&) = delete;
    CsvWriter& operator=(const CsvWriter&) = delete;
    ~CsvWriter() {
        if (file_) std::fclose(file_);
    }

    // Extra columns that can follow the fixed ones, in the order they are documented.
    static std::vector<std::string> available_fields(int dim) {
        if (dim == 3) return {"vx", "vy", "vz", "p", "speed", "kind"};
        return {"vx", "vy", "p", "speed", "kind"};
    }

    // Appends one snapshot's fluid particles; flushed so that a crashed run keeps its output.
    void write(const SnapshotData& s) {
        if (s.dim != dim_)
            throw std::invalid_argument("CsvWriter: snapshot is " + std::to_string(s.dim) + "D, file was opened for " +
                                        std::to_string(dim_) + "D");
        rows_.clear();
        for (std::size_t i = 0; i < s.n; ++i)
            if (s.kind[i] == SnapshotData::fluid) rows_.push_back(i);
        std::sort(rows_.begin(), rows_.end(), [&](std::size_t a, std::size_t b) { return s.id[a] < s.id[b]; });

        char buf[64];
        const auto time_end = std::to_chars(buf, buf + sizeof buf, s.time);
        const std::string time_text(buf, time_end.ptr);
        std::string line;
        auto num = [&](double v) {
            std::snprintf(buf, sizeof buf, ",%.9g", v);
            line += buf;
        };
        for (const std::size_t i : rows_) {
            std::snprintf(buf, sizeof buf, ",%lu", static_cast<unsigned long>(s.id[i]));
            line.assign(time_text).append(buf);
            for (int d = 0; d < dim_; ++d) num(double(s.pos[std::size_t(d)][i]));
            num(double(s.density[i]));
            for (const Field f : fields_) {
                switch (f) {
                    case Field::vx: num(double(s.vel[0][i])); break;
                    case Field::vy: num(double(s.vel[1][i])); break;
                    case Field::vz: num(double(s.vel[2][i])); break;
                    case Field::p: num(double(s.pressure[i])); break;
                    case Field::speed: {
                        double v2 = 0;
                        for (int d = 0; d < dim_; ++d) v2 += double(s.vel[std::size_t(d)][i]) * double(s.vel[std::size_t(d)][i]);
                        num(std::sqrt(v2));
                        break;
                    }
                    case Field::kind:
                        std::snprintf(buf, sizeof buf, ",%u", unsigned(s.kind[i]));
                        line += buf;
                        break;
                }
            }
            line += '\n';
            put(line.c_str());
        }
        flush();
    }

private:
    enum class Field { vx, vy, vz, p, speed, kind };

    static Field field_of(const std::string& f) {
        if (f == "vx") return Field::vx;
        if (f == "vy") return Field::vy;
        if (f == "vz") return Field::vz;
        if (f == "p") return Field::p;
        if (f == "speed") return Field::speed;
        return Field::kind;
    }

    static std::string unknown_field_message(const std::string& f, int dim) {
        std::string list;
        for (const std::string& a : available_fields(dim)) list += (list.empty() ? "" : ", ") + a;
        const std::string where = " (available in " + std::to_string(dim) + "D: " + list + ")";
        if (f == "vz" && dim == 2) return "CSV field 'vz' needs a 3D scene" + where;
        return "unknown CSV field '" + f + "'" + where;
    }

    // A full disk shows up at fputs or, with a buffered stream, only at fflush; either way the
    // message says why (errno is read right after the call that failed).
    void put(const char* text) {
        errno = 0;
        if (std::fputs(text, file_) < 0) fail(errno);
    }
    void flush() {
        errno = 0;
        if (std::fflush(file_) != 0) fail(errno);
        const long at = std::ftell(file_);
        if (at >= 0) bytes_ = std::uint64_t(at);
    }
    [[noreturn]] void fail(int err) const {
        throw std::runtime_error("cannot write CSV file '" + path_ + "': " + system_error_text(err));
    }

    std::string path_;
    int dim_;
    std::vector<Field> fields_;
    std::FILE* file_ = nullptr;
    std::uint64_t bytes_ = 0;
    std::vector<std::size_t> rows_;  // fluid rows in id order, reused between snapshots
};

}  // namespace mdsl
