// Checkpoint files (checkpoint.hpp): every kind of item reads back as written, bit for bit; a
// writer that fails leaves the previous checkpoint whole; a build refuses another build's
// checkpoint with the reason; and the writers of a continued run (SnapshotWriter::Continue,
// CsvWriter::Continue) drop exactly what the stopped run wrote after its checkpoint.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "mdsl/checkpoint.hpp"
#include "mdsl/io/csv.hpp"
#include "mdsl/io/hdf5_snapshots.hpp"
#include "mdsl/particles.hpp"
#include "mdsl/solver_support.hpp"
#include "test_support.hpp"

using mdsl::real;

namespace {

std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

mdsl::Particles<2> some_particles(std::size_t n) {
    mdsl::Particles<2> ps;
    for (std::size_t i = 0; i < n; ++i)
        ps.add({real(0.1) * real(i) + real(1) / real(3), real(2) - real(i) / real(7)},
               i % 3 ? mdsl::Kind::fluid : mdsl::Kind::boundary, real(1000) + real(i) / real(9));
    ps.resize_fields(2);
    ps.carry(3);
    ps.save_start(true);
    for (std::size_t i = 0; i < n; ++i) {
        ps.vel[0][i] = std::nextafter(real(-1), real(0)) * real(i);
        ps.acc[1][i] = real(9.81) / real(i + 1);
        ps.carried[2][i] = real(i) * real(1e-17);
        ps.fields[1][i] = std::numeric_limits<real>::denorm_min() * real(i);
    }
    return ps;
}

// Two particles of a 2D snapshot, with the ids and kinds given.
struct TwoParticles {
    std::vector<real> x = {1, 2}, y = {3, 4}, rho = {1000, 1001}, p = {0, 1}, vx = {0, 0}, vy = {0, 0};
    std::vector<std::uint32_t> id;
    std::vector<std::uint8_t> kind;
    mdsl::SnapshotData data;

    TwoParticles(std::vector<std::uint32_t> ids, std::vector<std::uint8_t> kinds)
        : id(std::move(ids)), kind(std::move(kinds)) {
        data.dim = 2;
        data.n = 2;
        data.pos = {x.data(), y.data(), nullptr};
        data.vel = {vx.data(), vy.data(), nullptr};
        data.density = rho.data();
        data.pressure = p.data();
        data.id = id.data();
        data.kind = kind.data();
    }
    TwoParticles(const TwoParticles&) = delete;
};

}  // namespace

TEST_CASE("a checkpoint reads back every item bit for bit", "[checkpoint]") {
    mdsl_test::TempDir dir("checkpoint_roundtrip");
    const std::string path = dir.str("run_checkpoint.h5");
    mdsl::Particles<2> written = some_particles(50);
    double t = 0.1 + 0.2;  // not a short decimal
    std::uint64_t step = 123456789012345ull;
    bool flag = true;
    std::string text = "dam_break";
    {
        mdsl::CheckpointWriter w(path);
        w.value("run.t", t);
        w.value("run.step", step);
        w.value("run.flag", flag);
        w.text("scene", text);
        std::string empty;
        w.text("fingerprint", empty);
        written.checkpoint(w);
        w.commit();
        CHECK(w.array_bytes() > 50 * sizeof(real) * 10);
    }
    REQUIRE(std::filesystem::exists(path));
    CHECK_FALSE(std::filesystem::exists(path + ".tmp"));

    mdsl::CheckpointReader r(path);
    double t2 = 0;
    std::uint64_t step2 = 0;
    bool flag2 = false;
    std::string text2, empty2 = "x";
    r.value("run.t", t2);
    r.value("run.step", step2);
    r.value("run.flag", flag2);
    r.text("scene", text2);
    r.text("fingerprint", empty2);
    CHECK(t2 == t);
    CHECK(step2 == step);
    CHECK(flag2);
    CHECK(text2 == text);
    CHECK(empty2.empty());
    mdsl::Particles<2> read;
    read.checkpoint(r);
    CHECK(read.pos[0] == written.pos[0]);
    CHECK(read.vel[0] == written.vel[0]);
    CHECK(read.rho == written.rho);
    CHECK(read.id == written.id);
    CHECK(read.kind == written.kind);
    CHECK(read.acc[1] == written.acc[1]);
    CHECK(read.vel_start[1] == written.vel_start[1]);
    CHECK(read.rho_start == written.rho_start);
    REQUIRE(read.carried.size() == 3);
    CHECK(read.carried[2] == written.carried[2]);
    REQUIRE(read.fields.size() == 2);
    CHECK(read.fields[1] == written.fields[1]);
    CHECK(read.field_pointers()[1] == read.fields[1].data());
    CHECK(read.wall_image[0].empty());

    std::uint32_t none = 0;
    CHECK_THROWS_WITH(r.value("record.nothing", none), Catch::Contains("holds no 'record.nothing'"));
}

TEST_CASE("a checkpoint that fails on the way leaves the previous one whole", "[checkpoint]") {
    mdsl_test::TempDir dir("checkpoint_fail");
    const std::string path = dir.str("c.h5");
    const std::string fingerprint = "0123";
    {
        mdsl::CheckpointWriter w(path);
        double t = 1;
        w.text("fingerprint", fingerprint);
        w.value("run.t", t);
        w.commit();
    }
    try {
        mdsl::CheckpointWriter w(path);
        double t = 2;
        w.value("run.t", t);
        w.value("run.t", t);  // a second item of one name: HDF5 refuses it
        FAIL("no error");
    } catch (const mdsl::CheckpointError& e) {
        CHECK_THAT(e.what(), Catch::Contains("cannot write checkpoint") && Catch::Contains("run.t"));
    }
    CHECK_FALSE(std::filesystem::exists(path + ".tmp"));
    mdsl::CheckpointReader r(path);
    double t = 0;
    r.value("run.t", t);
    CHECK(t == 1);
    CHECK_THROWS_WITH(mdsl::CheckpointWriter(dir.str("no/such/dir/c.h5")), Catch::Contains("cannot create the file"));
    CHECK_THROWS_WITH(mdsl::CheckpointReader(dir.str("missing.h5")), Catch::Contains("no such file"));
    std::ofstream(dir.str("text.h5")) << "not hdf5";
    CHECK_THROWS_WITH(mdsl::CheckpointReader(dir.str("text.h5")), Catch::Contains("not an HDF5 file"));
}

TEST_CASE("a build continues only checkpoints of its own build", "[checkpoint]") {
    const mdsl::CheckpointIdentity ours{"dam_break", "abc123abc123ff", "double", "0.1.0"};
    CHECK(mdsl::CheckpointIdentity::refusal(ours, ours).empty());
    auto other = ours;
    other.scene = "tank";
    CHECK_THAT(mdsl::CheckpointIdentity::refusal(ours, other), Catch::Contains("another scene, 'tank'"));
    other = ours;
    other.precision = "float";
    CHECK_THAT(mdsl::CheckpointIdentity::refusal(ours, other), Catch::Contains("float build"));
    other = ours;
    other.version = "0.0.9";
    CHECK_THAT(mdsl::CheckpointIdentity::refusal(ours, other), Catch::Contains("mdsl 0.0.9"));
    other = ours;
    other.fingerprint = "ffff";
    CHECK_THAT(mdsl::CheckpointIdentity::refusal(ours, other), Catch::Contains("scene or the compiler's options changed"));
}

TEST_CASE("a continued CSV file is cut back to the checkpoint and goes on", "[checkpoint]") {
    mdsl_test::TempDir dir("checkpoint_csv");
    const std::string path = dir.str("run.csv");
    TwoParticles two({1, 0}, {0, 0});
    mdsl::SnapshotData& s = two.data;
    std::uint64_t at = 0;
    std::string whole;
    {
        mdsl::CsvWriter w(path, 2, {"p"});
        s.time = 0;
        w.write(s);
        at = w.bytes();
        s.time = 0.5;
        w.write(s);
        s.time = 1;
        w.write(s);
    }
    whole = slurp(path);
    REQUIRE(at == whole.find("0.5,"));
    {
        std::ofstream(path, std::ios::app) << "0.75,0,1,3";  // a block cut short by a kill
    }
    {
        mdsl::CsvWriter w(path, 2, {"p"}, mdsl::CsvWriter::Continue{at});
        CHECK(w.bytes() == at);
        s.time = 0.5;
        w.write(s);
        s.time = 1;
        w.write(s);
    }
    CHECK(slurp(path) == whole);
    CHECK_THROWS_WITH(mdsl::CsvWriter(path, 2, {"p"}, mdsl::CsvWriter::Continue{whole.size() + 1}),
                      Catch::Contains("shorter"));
}

TEST_CASE("continued snapshots replace those after the checkpoint and keep the index whole", "[checkpoint]") {
    mdsl_test::TempDir dir("checkpoint_snapshots");
    TwoParticles two({0, 1}, {0, 1});
    mdsl::SnapshotData& s = two.data;
    const std::string base = "run";
    auto file = [&](const std::string& leaf) { return dir.str(leaf); };
    std::string index_at_11;
    {
        mdsl::SnapshotWriter w(dir.str(), base);
        for (int k = 0; k < 13; ++k) {
            s.time = 0.1 * k;
            s.step = std::uint64_t(k);
            w.write(s);
            if (k == 10) index_at_11 = slurp(file("run.xdmf"));
        }
    }
    std::ofstream(file("run_00013.h5.tmp")) << "cut short";
    REQUIRE(std::filesystem::exists(file("run_00012.h5")));
    // The checkpoint was written after snapshot 10: 11 snapshots belong to the continued run.
    mdsl::SnapshotWriter w(dir.str(), base, mdsl::SnapshotWriter::Continue{11});
    CHECK(w.count() == 11);
    CHECK(std::filesystem::exists(file("run_00010.h5")));
    CHECK(std::filesystem::exists(file("run_00000-00009.xmf")));
    CHECK_FALSE(std::filesystem::exists(file("run_00011.h5")));
    CHECK_FALSE(std::filesystem::exists(file("run_00012.xmf")));
    CHECK_FALSE(std::filesystem::exists(file("run_00013.h5.tmp")));
    CHECK(slurp(file("run.xdmf")) == index_at_11);
    s.time = 1.1;
    s.step = 11;
    w.write(s);
    CHECK(std::filesystem::exists(file("run_00011.h5")));
    CHECK_THROWS_WITH(mdsl::SnapshotWriter(dir.str("gone"), base, mdsl::SnapshotWriter::Continue{3}),
                      Catch::Contains("the folder is gone"));
    std::filesystem::remove(file("run_00011.h5"));
    CHECK_THROWS_WITH(mdsl::SnapshotWriter(dir.str(), base, mdsl::SnapshotWriter::Continue{12}),
                      Catch::Contains("run_00011.h5, written before the checkpoint, is missing"));
}
