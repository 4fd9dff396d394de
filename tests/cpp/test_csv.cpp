// CsvWriter: header, fluid rows only, sorted by id, %.9g, and errors that name the problem.
#include <catch2/catch.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "mdsl/io/csv.hpp"
#include "test_support.hpp"

using mdsl::real;

TEST_CASE("CsvWriter 2D: header, fluid rows sorted by id, extra fields", "[io][csv]") {
    mdsl_test::TempDir tmp("csv");
    const std::string path = tmp.str("run.csv");
    // Three fluid particles out of id order and one boundary particle.
    const std::vector<real> x{real(0.5), real(0.25), real(2), real(0.125)}, y{real(1), real(2), real(3), real(4)};
    const std::vector<real> vx{real(3), real(0), real(1), real(-1)}, vy{real(4), real(0), real(1), real(0.5)};
    const std::vector<real> rho{real(1000), real(1001.5), real(999), real(1002)};
    const std::vector<real> p{real(10), real(20), real(30), real(40)};
    const std::vector<std::uint32_t> id{7, 3, 5, 1};
    const std::vector<std::uint8_t> kind{0, 0, 1, 0};
    mdsl::SnapshotData s;
    s.time = 0.25;
    s.step = 10;
    s.n = 4;
    s.dim = 2;
    s.pos = {x.data(), y.data(), nullptr};
    s.vel = {vx.data(), vy.data(), nullptr};
    s.density = rho.data();
    s.pressure = p.data();
    s.id = id.data();
    s.kind = kind.data();
    {
        mdsl::CsvWriter csv(path, 2, {"vx", "vy", "p", "speed", "kind"});
        csv.write(s);
        s.time = 0.5;
        csv.write(s);
    }
    const std::string expected =
        "t,id,x,y,rho,vx,vy,p,speed,kind\n"
        "0.25,1,0.125,4,1002,-1,0.5,40,1.11803399,0\n"
        "0.25,3,0.25,2,1001.5,0,0,20,0,0\n"
        "0.25,7,0.5,1,1000,3,4,10,5,0\n"
        "0.5,1,0.125,4,1002,-1,0.5,40,1.11803399,0\n"
        "0.5,3,0.25,2,1001.5,0,0,20,0,0\n"
        "0.5,7,0.5,1,1000,3,4,10,5,0\n";
    CHECK(mdsl_test::read_text(path) == expected);
}

TEST_CASE("CsvWriter writes the time exactly, in its shortest form", "[io][csv]") {
    mdsl_test::TempDir tmp("csv_time");
    const std::string path = tmp.str("run.csv");
    const std::vector<real> x{real(1)}, y{real(2)}, rho{real(1000)}, p{real(0)};
    const std::vector<std::uint32_t> id{4};
    const std::vector<std::uint8_t> kind{0};
    mdsl::SnapshotData s;
    s.n = 1;
    s.dim = 2;
    s.pos = {x.data(), y.data(), nullptr};
    s.vel = {x.data(), y.data(), nullptr};
    s.density = rho.data();
    s.pressure = p.data();
    s.id = id.data();
    s.kind = kind.data();
    {
        mdsl::CsvWriter csv(path, 2, {});
        // 0.7 as scheduled; 7 x 0.1 in binary (one ulp above) must stay distinguishable, and a time
        // with more than 9 significant digits must not be cut to %.9g.
        for (const double t : {0.7, 7 * 0.1, 0.123456789012345, 1e-7}) {
            s.time = t;
            csv.write(s);
        }
    }
    CHECK(mdsl_test::read_text(path) ==
          "t,id,x,y,rho\n"
          "0.7,4,1,2,1000\n"
          "0.7000000000000001,4,1,2,1000\n"
          "0.123456789012345,4,1,2,1000\n"
          "1e-07,4,1,2,1000\n");
}

TEST_CASE("CsvWriter 3D header and field order as given", "[io][csv]") {
    mdsl_test::TempDir tmp("csv3");
    const std::string path = tmp.str("run.csv");
    {
        mdsl::CsvWriter csv(path, 3, {"p", "vz"});
    }
    CHECK(mdsl_test::read_text(path) == "t,id,x,y,z,rho,p,vz\n");
    CHECK(mdsl::CsvWriter::available_fields(3) == std::vector<std::string>{"vx", "vy", "vz", "p", "speed", "kind"});
    CHECK(mdsl::CsvWriter::available_fields(2) == std::vector<std::string>{"vx", "vy", "p", "speed", "kind"});
}

TEST_CASE("CsvWriter errors", "[io][csv]") {
    mdsl_test::TempDir tmp("csv_err");
    const std::string path = tmp.str("run.csv");
    CHECK_THROWS_AS(mdsl::CsvWriter(path, 2, {"vz"}), std::invalid_argument);
    CHECK_THROWS_WITH(mdsl::CsvWriter(path, 2, {"vz"}),
                      Catch::Contains("'vz'") && Catch::Contains("3D") && Catch::Contains("vx, vy, p, speed, kind"));
    CHECK_THROWS_WITH(mdsl::CsvWriter(path, 3, {"vx", "presure"}),
                      Catch::Contains("unknown CSV field 'presure'") && Catch::Contains("vx, vy, vz, p, speed, kind"));
    CHECK_THROWS_WITH(mdsl::CsvWriter(path, 2, {"p", "p"}), Catch::Contains("twice"));
    CHECK_THROWS_AS(mdsl::CsvWriter(tmp.str("no/such/dir/run.csv"), 2, {}), std::runtime_error);
    CHECK_THROWS_WITH(mdsl::CsvWriter(tmp.str("no/such/dir/run.csv"), 2, {}),
                      Catch::Contains("cannot open CSV file") && Catch::Contains("No such file or directory"));
}

TEST_CASE("CsvWriter on a full disk says so (/dev/full)", "[io][csv]") {
    // The header is flushed when the file is opened, so a full disk shows at once, with the reason.
    CHECK_THROWS_WITH(mdsl::CsvWriter("/dev/full", 2, {}),
                      Catch::Contains("cannot write CSV file '/dev/full'") && Catch::Contains("No space left on device"));
}
