// SnapshotWriter: files read back with the plain HDF5 C API (no code shared with the writer),
// and the XDMF index lists every snapshot.
#include <catch2/catch.hpp>

#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mdsl/io/hdf5_snapshots.hpp"
#include "test_support.hpp"

using mdsl::real;

namespace {

struct Particles {
    std::size_t n;
    int dim;
    std::array<std::vector<real>, 3> x, v;
    std::vector<real> rho, p;
    std::vector<std::uint32_t> id;
    std::vector<std::uint8_t> kind;

    Particles(std::size_t count, int dimension, double seed) : n(count), dim(dimension) {
        for (int d = 0; d < dim; ++d)
            for (std::size_t i = 0; i < n; ++i) {
                x[d].push_back(real(seed + 0.1 * double(i) + d));
                v[d].push_back(real(-0.5 * double(i) + 0.25 * d));
            }
        for (std::size_t i = 0; i < n; ++i) {
            rho.push_back(real(1000 + double(i) / 3.0));
            p.push_back(real(-20 + double(i)));
            id.push_back(std::uint32_t(100 + (i * 7) % n));
            kind.push_back(std::uint8_t(i % 3 == 0));
        }
    }
    mdsl::SnapshotData view(double time, std::uint64_t step) const {
        mdsl::SnapshotData s;
        s.time = time;
        s.step = step;
        s.n = n;
        s.dim = dim;
        for (int d = 0; d < dim; ++d) {
            s.pos[std::size_t(d)] = x[d].data();
            s.vel[std::size_t(d)] = v[d].data();
        }
        s.density = rho.data();
        s.pressure = p.data();
        s.id = id.data();
        s.kind = kind.data();
        return s;
    }
};

// Reads a whole dataset as `mem_type`, checking its shape.
template <class T>
std::vector<T> read_dataset(hid_t file, const char* name, hid_t mem_type, std::vector<hsize_t> expected_dims) {
    const hid_t set = H5Dopen2(file, name, H5P_DEFAULT);
    REQUIRE(set >= 0);
    const hid_t space = H5Dget_space(set);
    const int rank = H5Sget_simple_extent_ndims(space);
    REQUIRE(rank == int(expected_dims.size()));
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    H5Sget_simple_extent_dims(space, dims.data(), nullptr);
    CHECK(dims == expected_dims);
    std::size_t count = 1;
    for (const hsize_t d : dims) count *= std::size_t(d);
    std::vector<T> out(count);
    if (count > 0) CHECK(H5Dread(set, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) >= 0);
    // On disk the floating-point data must be double whatever mdsl::real is.
    const hid_t type = H5Dget_type(set);
    if (H5Tget_class(type) == H5T_FLOAT) CHECK(H5Tget_size(type) == 8);
    H5Tclose(type);
    H5Sclose(space);
    H5Dclose(set);
    return out;
}

template <class T>
T read_attribute(hid_t file, const char* name, hid_t mem_type) {
    const hid_t attr = H5Aopen(file, name, H5P_DEFAULT);
    REQUIRE(attr >= 0);
    T value{};
    CHECK(H5Aread(attr, mem_type, &value) >= 0);
    H5Aclose(attr);
    return value;
}

void check_file(const std::string& path, const Particles& P, double time, std::uint64_t step) {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    REQUIRE(file >= 0);
    const hsize_t n = P.n;
    const auto pos = read_dataset<double>(file, "/position", H5T_NATIVE_DOUBLE, {n, 3});
    const auto vel = read_dataset<double>(file, "/velocity", H5T_NATIVE_DOUBLE, {n, 3});
    const auto rho = read_dataset<double>(file, "/density", H5T_NATIVE_DOUBLE, {n});
    const auto p = read_dataset<double>(file, "/pressure", H5T_NATIVE_DOUBLE, {n});
    const auto id = read_dataset<std::uint32_t>(file, "/id", H5T_NATIVE_UINT32, {n});
    const auto kind = read_dataset<std::uint8_t>(file, "/kind", H5T_NATIVE_UINT8, {n});
    for (std::size_t i = 0; i < P.n; ++i) {
        for (int d = 0; d < 3; ++d) {
            // Exact: real -> double is lossless; the components past dim are 0.
            CHECK(pos[3 * i + std::size_t(d)] == (d < P.dim ? double(P.x[d][i]) : 0.0));
            CHECK(vel[3 * i + std::size_t(d)] == (d < P.dim ? double(P.v[d][i]) : 0.0));
        }
        CHECK(rho[i] == double(P.rho[i]));
        CHECK(p[i] == double(P.p[i]));
        CHECK(id[i] == P.id[i]);
        CHECK(kind[i] == P.kind[i]);
    }
    CHECK(read_attribute<double>(file, "time", H5T_NATIVE_DOUBLE) == time);
    CHECK(read_attribute<std::uint64_t>(file, "step", H5T_NATIVE_UINT64) == step);
    CHECK(read_attribute<std::int32_t>(file, "dim", H5T_NATIVE_INT32) == P.dim);
    H5Fclose(file);
}

std::size_t count_of(const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
}

}  // namespace

TEST_CASE("SnapshotWriter writes HDF5 that reads back, and a growing XDMF series", "[io][hdf5]") {
    mdsl_test::TempDir tmp("h5");
    const std::string dir = tmp.str("out/nested");  // created by the writer
    mdsl::SnapshotWriter writer(dir, "dam");
    CHECK(writer.count() == 0);
    CHECK(writer.xdmf_path() == (std::filesystem::path(dir) / "dam.xdmf").string());

    const Particles a(37, 2, 0.0), b(41, 2, 5.0);
    const std::string first = writer.write(a.view(0.0, 0));
    CHECK(first == (std::filesystem::path(dir) / "dam_00000.h5").string());
    check_file(first, a, 0.0, 0);
    std::string xdmf = mdsl_test::read_text(writer.xdmf_path());
    CHECK(count_of(xdmf, "GridType=\"Uniform\"") == 1);

    const std::string second = writer.write(b.view(0.125, 1234));
    CHECK(second == (std::filesystem::path(dir) / "dam_00001.h5").string());
    check_file(second, b, 0.125, 1234);
    CHECK(writer.count() == 2);

    xdmf = mdsl_test::read_text(writer.xdmf_path());
    CHECK(xdmf.rfind("<?xml", 0) == 0);
    CHECK(xdmf.find("<Xdmf Version=\"3.0\"") != std::string::npos);
    CHECK(xdmf.find("CollectionType=\"Temporal\"") != std::string::npos);
    CHECK(count_of(xdmf, "GridType=\"Uniform\"") == 2);
    CHECK(count_of(xdmf, "TopologyType=\"Polyvertex\"") == 2);
    CHECK(xdmf.find("NumberOfElements=\"37\"") != std::string::npos);
    CHECK(xdmf.find("NumberOfElements=\"41\"") != std::string::npos);
    CHECK(xdmf.find("<Time Value=\"0\"/>") != std::string::npos);
    CHECK(xdmf.find("<Time Value=\"0.125\"/>") != std::string::npos);
    // Relative references, so the output folder can be moved.
    CHECK(count_of(xdmf, ">dam_00000.h5:/") == 6);
    CHECK(count_of(xdmf, ">dam_00001.h5:/") == 6);
    for (const char* attr : {"velocity", "density", "pressure", "id", "kind"})
        CHECK(count_of(xdmf, std::string("Attribute Name=\"") + attr + "\"") == 2);
    CHECK(xdmf.find("Dimensions=\"41 3\"") != std::string::npos);
    CHECK(xdmf.find("GeometryType=\"XYZ\"") != std::string::npos);

    // Nothing half-written is left behind.
    for (const auto& entry : std::filesystem::directory_iterator(dir))
        CHECK(entry.path().extension() != ".tmp");
}

TEST_CASE("SnapshotWriter in 3D and with no particles", "[io][hdf5]") {
    mdsl_test::TempDir tmp("h5_3d");
    mdsl::SnapshotWriter writer(tmp.str(), "cube");
    const Particles c(10, 3, 1.0);
    check_file(writer.write(c.view(2.5, 99)), c, 2.5, 99);
    const Particles empty(0, 3, 0.0);
    check_file(writer.write(empty.view(3.0, 100)), empty, 3.0, 100);
    CHECK(mdsl_test::read_text(writer.xdmf_path()).find("NumberOfElements=\"0\"") != std::string::npos);
}

TEST_CASE("SnapshotWriter reports failures with a clear message", "[io][hdf5]") {
    mdsl_test::TempDir tmp("h5_err");
    // The output directory is a file.
    { std::ofstream(tmp.str("plain_file")) << "x"; }
    CHECK_THROWS_WITH(mdsl::SnapshotWriter(tmp.str("plain_file"), "s"),
                      Catch::Contains("cannot create output directory") && Catch::Contains("plain_file"));

    // The directory disappears under a running writer: HDF5 cannot create the file.
    const std::string dir = tmp.str("gone");
    mdsl::SnapshotWriter writer(dir, "s");
    std::filesystem::remove_all(dir);
    const Particles a(5, 2, 0.0);
    CHECK_THROWS_AS(writer.write(a.view(0, 0)), std::runtime_error);
    CHECK_THROWS_WITH(writer.write(a.view(0, 0)), Catch::Contains("cannot write snapshot") && Catch::Contains("s_00000.h5"));
    CHECK(writer.count() == 0);

    // Missing arrays are a programming error, reported before touching the disk.
    std::filesystem::create_directories(dir);
    mdsl::SnapshotData bad = a.view(0, 0);
    bad.pressure = nullptr;
    CHECK_THROWS_AS(writer.write(bad), std::invalid_argument);
}
