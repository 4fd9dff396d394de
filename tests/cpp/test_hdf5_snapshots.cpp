// SnapshotWriter: files read back with the plain HDF5 C API (no code shared with the writer), the
// XDMF index resolved the way an XInclude processor does, the cost of the index per snapshot, the
// leftovers of a killed run, and write errors that give the operating system's reason.
#include <catch2/catch.hpp>

#include <hdf5.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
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

// The particles of one kind, in id order: what /fluid or /walls must hold.
std::vector<std::size_t> rows_of(const Particles& P, bool walls) {
    std::vector<std::size_t> rows;
    for (std::size_t i = 0; i < P.n; ++i)
        if ((P.kind[i] != 0) == walls) rows.push_back(i);
    std::sort(rows.begin(), rows.end(), [&](std::size_t a, std::size_t b) { return P.id[a] < P.id[b]; });
    return rows;
}

void check_file(const std::string& path, const Particles& P, double time, std::uint64_t step) {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    REQUIRE(file >= 0);
    for (const bool walls : {false, true}) {
        const std::string g = walls ? "/walls/" : "/fluid/";
        const std::vector<std::size_t> rows = rows_of(P, walls);
        const hsize_t n = rows.size();
        const auto pos = read_dataset<double>(file, (g + "position").c_str(), H5T_NATIVE_DOUBLE, {n, 3});
        const auto vel = read_dataset<double>(file, (g + "velocity").c_str(), H5T_NATIVE_DOUBLE, {n, 3});
        const auto rho = read_dataset<double>(file, (g + "density").c_str(), H5T_NATIVE_DOUBLE, {n});
        const auto p = read_dataset<double>(file, (g + "pressure").c_str(), H5T_NATIVE_DOUBLE, {n});
        const auto id = read_dataset<std::uint32_t>(file, (g + "id").c_str(), H5T_NATIVE_UINT32, {n});
        const auto kind = read_dataset<std::uint8_t>(file, (g + "kind").c_str(), H5T_NATIVE_UINT8, {n});
        const auto cells = read_dataset<std::uint32_t>(file, (g + "connectivity").c_str(), H5T_NATIVE_UINT32, {n});
        for (std::size_t j = 0; j < rows.size(); ++j) {
            const std::size_t i = rows[j];  // row j of the group is particle i of the solver
            for (int d = 0; d < 3; ++d) {
                // Exact: real -> double is lossless; the components past dim are 0.
                CHECK(pos[3 * j + std::size_t(d)] == (d < P.dim ? double(P.x[d][i]) : 0.0));
                CHECK(vel[3 * j + std::size_t(d)] == (d < P.dim ? double(P.v[d][i]) : 0.0));
            }
            CHECK(rho[j] == double(P.rho[i]));
            CHECK(p[j] == double(P.p[i]));
            CHECK(id[j] == P.id[i]);
            CHECK(kind[j] == P.kind[i]);
            CHECK(cells[j] == j);  // one vertex cell per particle
        }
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

// The files the `kind` series of an XDMF file XIncludes, in order.
std::vector<std::string> includes_of(const std::string& text, const std::string& kind = "fluid") {
    std::vector<std::string> out;
    const std::regex include("<xi:include href=\"([^\"]+)\" xpointer=\"xpointer\\(/Xdmf/Domain/Grid\\[@Name='" +
                             kind + "'\\]/\\*\\)\"/>");
    for (std::sregex_iterator it(text.begin(), text.end(), include), end; it != end; ++it) out.push_back((*it)[1]);
    return out;
}

// The two series of an XDMF file: `fluid` then `walls`, each a temporal collection, nothing else.
void check_two_series(const std::string& text) {
    static const std::regex series(R"re(<Grid Name="(\w+)" GridType="Collection" CollectionType="Temporal">)re");
    std::vector<std::string> names;
    for (std::sregex_iterator it(text.begin(), text.end(), series), end; it != end; ++it) names.push_back((*it)[1]);
    CHECK(names == std::vector<std::string>{"fluid", "walls"});
}

// The time steps an XDMF series file stands for, as an XInclude processor resolves it: the
// snapshot files (BASE_NNNNN.xmf) reached through every level of includes, in order; the fluid
// and the walls series must reach the same ones. Fails the test on a reference to a missing
// file, and on a file that is neither a list of includes nor one snapshot (one grid, or one
// empty collection, with one time, per kind).
struct Resolver {
    explicit Resolver(std::filesystem::path d, bool r = false) : dir(std::move(d)), remember(r) {}
    std::filesystem::path dir;
    // Optional memory of every file below the top one, read once: a later check against the
    // disk shows that none was rewritten (and it keeps a resolve after each snapshot cheap).
    bool remember = false;
    std::map<std::string, std::string> text_of;
    std::map<std::string, std::vector<std::string>> steps_of;

    std::vector<std::string> operator()(const std::string& file, bool top = true) {
        if (remember && !top && steps_of.count(file)) return steps_of.at(file);
        const std::filesystem::path path = dir / file;
        REQUIRE(std::filesystem::exists(path));
        const std::string text = mdsl_test::read_text(path.string());
        check_two_series(text);
        const std::vector<std::string> inc = includes_of(text, "fluid");
        CHECK(includes_of(text, "walls") == inc);
        std::vector<std::string> out;
        if (inc.empty()) {
            CHECK(count_of(text, "<Time ") == 2);
            CHECK(count_of(text, "<Grid ") == 4);
            out.push_back(file);
        } else {
            CHECK(count_of(text, "<Grid ") == 2);  // only the two series around the includes
            for (const std::string& f : inc) {
                const auto sub = (*this)(f, false);
                out.insert(out.end(), sub.begin(), sub.end());
            }
        }
        if (remember && !top) text_of[file] = text, steps_of[file] = out;
        return out;
    }
};

std::vector<std::string> resolve(const std::filesystem::path& dir, const std::string& file) {
    Resolver r(dir);
    return r(file);
}

std::string piece(const std::string& base, std::size_t k) {
    char name[64];
    std::snprintf(name, sizeof name, "%s_%05zu.xmf", base.c_str(), k);
    return name;
}

}  // namespace

TEST_CASE("SnapshotWriter writes HDF5 that reads back, fluid and walls apart, sorted by id", "[io][hdf5]") {
    mdsl_test::TempDir tmp("h5");
    const std::string dir = tmp.str("out/nested");  // created by the writer
    mdsl::SnapshotWriter writer(dir, "dam");
    CHECK(writer.count() == 0);
    CHECK(writer.xdmf_path() == (std::filesystem::path(dir) / "dam.xdmf").string());

    const Particles a(37, 2, 0.0), b(41, 2, 5.0);
    const std::string first = writer.write(a.view(0.0, 0));
    CHECK(first == (std::filesystem::path(dir) / "dam_00000.h5").string());
    check_file(first, a, 0.0, 0);
    CHECK(resolve(dir, "dam.xdmf") == std::vector<std::string>{"dam_00000.xmf"});

    const std::string second = writer.write(b.view(0.125, 1234));
    CHECK(second == (std::filesystem::path(dir) / "dam_00001.h5").string());
    check_file(second, b, 0.125, 1234);
    CHECK(writer.count() == 2);
    CHECK(resolve(dir, "dam.xdmf") == std::vector<std::string>{"dam_00000.xmf", "dam_00001.xmf"});

    // Nothing half-written is left behind.
    for (const auto& entry : std::filesystem::directory_iterator(dir))
        CHECK(entry.path().extension() != ".tmp");
}

TEST_CASE("SnapshotWriter: each snapshot is a fluid and a walls grid of vertex cells", "[io][hdf5]") {
    mdsl_test::TempDir tmp("h5_xdmf");
    mdsl::SnapshotWriter writer(tmp.str(), "dam");
    const Particles b(41, 2, 5.0);  // 27 fluid, 14 walls (every third particle)
    writer.write(b.view(0.7, 12));
    const std::string x = mdsl_test::read_text(tmp.str("dam_00000.xmf"));
    CHECK(x.rfind("<?xml", 0) == 0);
    CHECK(x.find("<Xdmf Version=\"3.0\"") != std::string::npos);
    check_two_series(x);
    CHECK(count_of(x, "<Time Value=\"0.7\"/>") == 2);
    // Each kind: its own grid in its own series, NumberOfElements = its particles, and an
    // explicit connectivity (without it the Xdmf3 readers make no cells).
    const std::regex grid(
        R"re(<Grid Name="(fluid|walls)" GridType="Collection" CollectionType="Temporal">\s*<Grid Name="(\w+)" GridType="Uniform">\s*<Time Value="0.7"/>\s*<Topology TopologyType="Polyvertex" NumberOfElements="(\d+)" NodesPerElement="1">\s*<DataItem Dimensions="(\d+)" NumberType="UInt" Precision="4" Format="HDF">dam_00000.h5:/(\w+)/connectivity</DataItem>)re");
    std::map<std::string, std::string> blocks;
    for (std::sregex_iterator it(x.begin(), x.end(), grid), end; it != end; ++it) {
        const auto& m = *it;
        CHECK(m[1] == m[2]);
        CHECK(m[1] == m[5]);
        CHECK(m[3] == m[4]);
        blocks[m[1]] = m[3];
    }
    CHECK(blocks == std::map<std::string, std::string>{{"fluid", "27"}, {"walls", "14"}});
    CHECK(count_of(x, "GridType=\"Uniform\"") == 2);
    // Relative references, so the output folder can be moved.
    CHECK(count_of(x, ">dam_00000.h5:/fluid/") == 7);
    CHECK(count_of(x, ">dam_00000.h5:/walls/") == 7);
    for (const char* attr : {"velocity", "density", "pressure", "id", "kind"})
        CHECK(count_of(x, std::string("Attribute Name=\"") + attr + "\"") == 2);
    CHECK(x.find("Dimensions=\"27 3\"") != std::string::npos);
    CHECK(x.find("Dimensions=\"14 3\"") != std::string::npos);
    CHECK(count_of(x, "GeometryType=\"XYZ\"") == 2);
    // The index: both series include the snapshot.
    const std::string index = mdsl_test::read_text(writer.xdmf_path());
    check_two_series(index);
    CHECK(includes_of(index, "fluid") == std::vector<std::string>{"dam_00000.xmf"});
    CHECK(includes_of(index, "walls") == std::vector<std::string>{"dam_00000.xmf"});
}

TEST_CASE("SnapshotWriter in 3D, with no walls and with no particles", "[io][hdf5]") {
    mdsl_test::TempDir tmp("h5_3d");
    mdsl::SnapshotWriter writer(tmp.str(), "cube");
    const Particles c(10, 3, 1.0);
    check_file(writer.write(c.view(2.5, 99)), c, 2.5, 99);

    // No walls: the /walls group is there, empty; in the XDMF the walls series has an empty
    // collection at that time (the legacy XDMFReader rejects a grid of no elements).
    Particles fluid_only(6, 3, 1.0);
    std::fill(fluid_only.kind.begin(), fluid_only.kind.end(), std::uint8_t(0));
    check_file(writer.write(fluid_only.view(2.75, 100)), fluid_only, 2.75, 100);
    const std::string x = mdsl_test::read_text(tmp.str("cube_00001.xmf"));
    CHECK(x.find("<Grid Name=\"fluid\" GridType=\"Uniform\">") != std::string::npos);
    CHECK(x.find("<Grid Name=\"walls\" GridType=\"Uniform\">") == std::string::npos);
    CHECK(x.find("<Grid Name=\"walls\" GridType=\"Collection\" CollectionType=\"Spatial\">") != std::string::npos);

    const Particles empty(0, 3, 0.0);
    check_file(writer.write(empty.view(3.0, 101)), empty, 3.0, 101);
    const std::string e = mdsl_test::read_text(tmp.str("cube_00002.xmf"));
    CHECK(count_of(e, "GridType=\"Uniform\"") == 0);
    CHECK(count_of(e, "<Time Value=\"3\"/>") == 2);
    CHECK(resolve(tmp.str(), "cube.xdmf").size() == 3);
}

TEST_CASE("SnapshotWriter writes datasets larger than its conversion slab, whole and in order", "[io][hdf5]") {
    // 50 000 particles, a third of them walls: the fluid block spans three slabs of 16 384 rows,
    // the walls two, neither a multiple of the slab; every value reads back in its row.
    mdsl_test::TempDir tmp("h5_slabs");
    mdsl::SnapshotWriter writer(tmp.str(), "big");
    const Particles big(50000, 3, 2.0), big2(40000, 2, -1.0);
    check_file(writer.write(big.view(0.5, 7)), big, 0.5, 7);
    check_file(writer.write(big2.view(0.75, 8)), big2, 0.75, 8);
}

TEST_CASE("SnapshotWriter: the index stays whole and its cost per snapshot does not grow", "[io][hdf5]") {
    // 299 snapshots reach groups of 10 and of 100, and the longest index below 1000. After every one the index must resolve to all
    // snapshots so far, in order, through files that exist; and the XDMF bytes written for a
    // snapshot must not grow with the snapshots before it. (One index listing every snapshot,
    // rewritten each time, writes k entries for snapshot k: 299 times the first by the end.)
    mdsl_test::TempDir tmp("h5_many");
    mdsl::SnapshotWriter writer(tmp.str(), "s");
    const Particles p(3, 2, 0.0);
    std::vector<std::string> expected;
    std::vector<std::uintmax_t> cost;
    std::uintmax_t before = 0;
    std::uintmax_t largest_index = 0;
    Resolver resolver(tmp.path(), true);
    for (std::size_t k = 0; k < 299; ++k) {
        writer.write(p.view(double(k) * 0.01, k));
        cost.push_back(writer.xml_bytes_written() - before);
        before = writer.xml_bytes_written();
        expected.push_back(piece("s", k));
        REQUIRE(resolver("s.xdmf") == expected);
        largest_index = std::max<std::uintmax_t>(largest_index, std::filesystem::file_size(tmp.str("s.xdmf")));
    }
    // The index itself lists at most 9 entries per decimal digit of the count, per kind (299:
    // 2 + 9 + 9).
    const std::string index = mdsl_test::read_text(tmp.str("s.xdmf"));
    std::vector<std::string> listed{"s_00000-00099.xmf", "s_00100-00199.xmf"};
    for (int g = 200; g < 290; g += 10) listed.push_back("s_00" + std::to_string(g) + "-00" + std::to_string(g + 9) + ".xmf");
    for (std::size_t k = 290; k < 299; ++k) listed.push_back(piece("s", k));
    CHECK(includes_of(index) == listed);
    const std::size_t entry = std::string("      <xi:include href=\"s_00000-00099.xmf\" "
                                          "xpointer=\"xpointer(/Xdmf/Domain/Grid[@Name='walls']/*)\"/>\n").size();
    CHECK(largest_index <= 400 + 2 * 3 * 9 * entry);
    // Per snapshot: its own piece, the index, and now and then a group of ten entries.
    const std::uintmax_t worst = *std::max_element(cost.begin(), cost.end());
    CHECK(worst <= 4 * cost[0]);
    std::uintmax_t early = 0, late = 0;
    for (std::size_t k = 0; k < 50; ++k) early += cost[k], late += cost[249 + k];
    CHECK(late <= 2 * early);
    // Pieces and groups are written once and never rewritten: what the index referred to on the
    // way is what is on disk now.
    CHECK(resolver.text_of.size() == 299 + 29 + 2);
    for (const auto& [file, text] : resolver.text_of) CHECK(mdsl_test::read_text(tmp.str(file)) == text);
    CHECK(includes_of(mdsl_test::read_text(tmp.str("s_00000-00099.xmf"))).size() == 10);
    CHECK(includes_of(mdsl_test::read_text(tmp.str("s_00000-00099.xmf")))[9] == "s_00090-00099.xmf");
}

TEST_CASE("SnapshotWriter removes the leftovers of a killed or earlier run, and nothing else", "[io][hdf5]") {
    mdsl_test::TempDir tmp("h5_left");
    const std::filesystem::path dir = tmp.path();
    // A run killed while writing: its temporary files; an earlier, longer run: its series.
    const std::vector<std::string> ours = {
        "run_00007.h5.tmp", "run.xdmf.tmp", "run_00007.xmf.tmp", "run_00000-00009.xmf.tmp", "run_00000.h5",
        "run_00012.h5", "run_00012.xmf", "run_00010-00019.xmf", "run.xdmf", "run_123456.h5"};
    // Files that are not ours: other scenes, other names, a user's notes, and a folder.
    const std::vector<std::string> theirs = {
        "other_00007.h5.tmp", "run_x_00001.h5", "run_0001.h5", "run_00001.h5.bak", "run_00001.txt",
        "run_00001-00002.h5", "notes.tmp", "Run_00001.h5", "run.xdmf.old", "run_00001_00002.h5",
        "run_00001.xmf.tmp.keep", "xrun_00001.h5"};
    for (const auto& f : ours) std::ofstream(dir / f) << "x";
    for (const auto& f : theirs) std::ofstream(dir / f) << "x";
    std::filesystem::create_directories(dir / "run_00003.h5");  // a folder of our naming stays

    mdsl::SnapshotWriter writer(tmp.str(), "run");
    for (const auto& f : ours) CHECK_FALSE(std::filesystem::exists(dir / f));
    for (const auto& f : theirs) CHECK(std::filesystem::exists(dir / f));
    CHECK(std::filesystem::is_directory(dir / "run_00003.h5"));

    // The new run's series starts from scratch, and only it is indexed.
    const Particles p(4, 2, 0.0);
    writer.write(p.view(0, 0));
    CHECK(resolve(tmp.str(), "run.xdmf") == std::vector<std::string>{"run_00000.xmf"});
}

TEST_CASE("SnapshotWriter reports failures with a clear message", "[io][hdf5]") {
    mdsl_test::TempDir tmp("h5_err");
    // The output directory is a file.
    { std::ofstream(tmp.str("plain_file")) << "x"; }
    CHECK_THROWS_WITH(mdsl::SnapshotWriter(tmp.str("plain_file"), "s"),
                      Catch::Contains("cannot create output directory") && Catch::Contains("plain_file"));
    CHECK_THROWS_AS(mdsl::SnapshotWriter(tmp.str(), "../s"), std::invalid_argument);

    // The directory disappears under a running writer: HDF5 cannot create the file.
    const std::string dir = tmp.str("gone");
    mdsl::SnapshotWriter writer(dir, "s");
    std::filesystem::remove_all(dir);
    const Particles a(5, 2, 0.0);
    CHECK_THROWS_AS(writer.write(a.view(0, 0)), std::runtime_error);
    CHECK_THROWS_WITH(writer.write(a.view(0, 0)), Catch::Contains("cannot write snapshot") &&
                                                       Catch::Contains("s_00000.h5") &&
                                                       Catch::Contains("No such file or directory"));
    CHECK(writer.count() == 0);

    // Missing arrays are a programming error, reported before touching the disk.
    std::filesystem::create_directories(dir);
    mdsl::SnapshotData bad = a.view(0, 0);
    bad.pressure = nullptr;
    CHECK_THROWS_AS(writer.write(bad), std::invalid_argument);
}

TEST_CASE("SnapshotWriter: a full disk is reported with its reason", "[io][hdf5]") {
    // /dev/full accepts opening and fails every write with ENOSPC: the temporary file of the
    // snapshot, then of the XDMF index, is made a link to it.
    if (!std::filesystem::exists("/dev/full")) {
        WARN("no /dev/full on this system: not tested");
        return;
    }
    mdsl_test::TempDir tmp("h5_full");
    const std::filesystem::path dir = tmp.path();
    mdsl::SnapshotWriter writer(tmp.str(), "s");
    const Particles a(2000, 2, 0.0);  // more than HDF5 keeps in its buffers

    std::filesystem::create_symlink("/dev/full", dir / "s_00000.h5.tmp");
    CHECK_THROWS_WITH(writer.write(a.view(0, 0)),
                      Catch::Contains("s_00000.h5") && Catch::Contains("No space left on device"));
    CHECK(writer.count() == 0);
    CHECK_FALSE(std::filesystem::exists(dir / "s_00000.h5"));
    CHECK(std::filesystem::exists("/dev/full"));  // a link was removed, not the device

    std::filesystem::create_symlink("/dev/full", dir / "s.xdmf.tmp");
    CHECK_THROWS_WITH(writer.write(a.view(0, 0)),
                      Catch::Contains("s.xdmf") && Catch::Contains("No space left on device"));
    CHECK(std::filesystem::exists("/dev/full"));
    CHECK_FALSE(std::filesystem::exists(dir / "s.xdmf"));  // never a broken index
    CHECK(writer.count() == 0);  // not counted: the index does not list it
}
