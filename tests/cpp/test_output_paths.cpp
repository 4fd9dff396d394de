// check_output_paths: every output of a run is checked before the first step; two outputs that
// are the same file, or an output that is one of the snapshot writer's files, the scene or the
// solver, are refused; and the check itself creates and truncates nothing.
#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "mdsl/output_paths.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {

// Runs the check from inside `dir` (relative paths are the point of several cases).
class InDir {
public:
    explicit InDir(const fs::path& dir) : saved_(fs::current_path()) { fs::current_path(dir); }
    ~InDir() { fs::current_path(saved_); }

private:
    fs::path saved_;
};

mdsl::RunOptions options(const std::string& out, const std::string& csv, const std::string& stats) {
    mdsl::RunOptions o{1.0, 0.1, out, csv, {}, 0, stats, true};
    return o;
}

std::string refusal(const mdsl::RunOptions& o, const std::string& scene_file = "", const std::string& self = "/proc/self/exe") {
    try {
        mdsl::check_output_paths(o, "dam_break", scene_file, self);
    } catch (const mdsl::UsageError& e) {
        return e.what();
    }
    return "";
}

std::set<std::string> listing(const fs::path& dir) {
    std::set<std::string> names;
    for (const auto& e : fs::recursive_directory_iterator(dir)) names.insert(e.path().string() + ":" + std::to_string(e.is_regular_file() ? fs::file_size(e.path()) : 0));
    return names;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

}  // namespace

TEST_CASE("check_output_paths accepts distinct outputs and touches nothing", "[output_paths]") {
    mdsl_test::TempDir tmp("paths_ok");
    InDir here(tmp.path());
    fs::create_directories("res");
    write("old.csv", "keep me");
    const auto before = listing(tmp.path());
    CHECK(refusal(options("out", "run.csv", "stats.json")) == "");
    CHECK(refusal(options("out", "out/run.csv", "out/stats.json")) == "");  // --out creates the folder first
    CHECK(refusal(options("res", "res/dam_break.csv", "old.csv")) == "");  // not a snapshot's name
    CHECK(refusal(options("res", "res/dam_break_1.h5", "res/dam_break_gas.xdmf")) == "");
    CHECK(refusal(options("", "dam_break.xdmf", "dam_break_00000.h5")) == "");  // no snapshots: free names
    // Devices may be shared (e.g. both to /dev/null). Some sandboxes replace /dev/null with a
    // plain file, so take the first real character device.
    for (const std::string device : {"/dev/null", "/dev/zero", "/dev/full"}) {
        struct stat st {};
        if (::stat(device.c_str(), &st) != 0 || !S_ISCHR(st.st_mode)) continue;
        CHECK(refusal(options("out", device, device)) == "");
        break;
    }
    CHECK(listing(tmp.path()) == before);  // nothing created, nothing truncated
    CHECK(mdsl_test::read_text("old.csv") == "keep me");
}

TEST_CASE("check_output_paths refuses two outputs that are one file, however they are spelled", "[output_paths]") {
    mdsl_test::TempDir tmp("paths_same");
    InDir here(tmp.path());
    fs::create_directories("sub");
    write("x", "precious");
    fs::create_symlink("x", "link_to_x");
    fs::create_symlink("later.json", "dangling");  // a link to a file a later output would create
    fs::create_hard_link("x", "hard_x");
    const std::string abs_x = (tmp.path() / "x").string();
    const auto before = listing(tmp.path());
    for (const auto& [csv, stats] : std::vector<std::pair<std::string, std::string>>{
             {"x", "x"}, {"x", "./x"}, {"sub/../x", "x"}, {abs_x, "x"}, {"link_to_x", "x"}, {"x", "hard_x"},
             {"dangling", "later.json"}, {"new.csv", "./sub/../new.csv"}}) {
        INFO("--csv " << csv << " --stats " << stats);
        const std::string why = refusal(options("", csv, stats));
        CHECK_THAT(why, Catch::Contains("--csv '" + csv + "'") && Catch::Contains("--stats '" + stats + "'") &&
                            Catch::Contains("same file"));
    }
    CHECK(listing(tmp.path()) == before);
    CHECK(mdsl_test::read_text("x") == "precious");
}

TEST_CASE("is_snapshot_file knows the writer's file names", "[output_paths]") {
    const auto snapshot_writer_owns = mdsl::is_snapshot_file;
    for (const char* name : {"s.xdmf", "s_fluid.xdmf", "s_walls.xdmf", "s_fluid.xdmf.tmp", "s_00000.h5", "s_99999.h5", "s_100000.h5", "s_00001.xmf", "s_00000-00009.xmf",
                             "s.xdmf.tmp", "s_00002.h5.tmp", "s_00010-00019.xmf.tmp"})
        CHECK(snapshot_writer_owns("s", name));
    for (const char* name : {"s.csv", "s.json", "s_1.h5", "s_0000a.h5", "s_00000-00009.h5", "t_00000.h5", "s_00000.h5x",
                             "s.xdmfx", "s", ".tmp", "s_.h5", "xs.xdmf", "s_gas.xdmf", "s_fluid.xmf"})
        CHECK_FALSE(snapshot_writer_owns("s", name));
}

TEST_CASE("check_output_paths refuses files that are the snapshot writer's", "[output_paths]") {
    mdsl_test::TempDir tmp("paths_snap");
    InDir here(tmp.path());
    fs::create_directories("existing");
    write("existing/dam_break_00000.h5", "snapshot");
    fs::create_hard_link("existing/dam_break_00000.h5", "elsewhere.csv");
    for (const std::string out : {"out", "existing", "./existing/"}) {
        for (const std::string leaf : {"dam_break.xdmf", "dam_break_00000.h5", "dam_break_00012.h5.tmp",
                                       "dam_break.xdmf.tmp", "dam_break_00003.xmf", "dam_break_00000-00009.xmf",
                                       "dam_break_123456.h5"}) {
            for (const std::string option : {"--csv", "--stats"}) {
                const std::string path = (fs::path(out) / leaf).string();
                INFO(option << " " << path << " with --out " << out);
                const auto o = option == "--csv" ? options(out, path, "") : options(out, "", path);
                CHECK_THAT(refusal(o), Catch::Contains(option + " '" + path + "'") && Catch::Contains("snapshot files") &&
                                           Catch::Contains("dam_break.xdmf"));
            }
        }
        // The folder itself, and a file where --out needs a folder.
        CHECK_THAT(refusal(options(out, out, "")), Catch::Contains("snapshot folder"));
        CHECK_THAT(refusal(options(out, "", out)), Catch::Contains("snapshot folder"));
    }
    CHECK_THAT(refusal(options("existing", "elsewhere.csv", "")), Catch::Contains("snapshot files"));  // a hard link
    CHECK_THAT(refusal(options("a/b", "a", "")), Catch::Contains("needs a folder"));
    CHECK(mdsl_test::read_text("existing/dam_break_00000.h5") == "snapshot");
    CHECK_FALSE(fs::exists("out"));
}

TEST_CASE("check_output_paths refuses the scene, the solver, and paths that cannot be written", "[output_paths]") {
    mdsl_test::TempDir tmp("paths_bad");
    InDir here(tmp.path());
    write("scene.mdsl", "\\system{dam_break}");
    write("solver", "binary");
    write("a_file", "");
    CHECK_THAT(refusal(options("", "scene.mdsl", ""), "scene.mdsl"), Catch::Contains("scene file"));
    CHECK_THAT(refusal(options("", "", "./scene.mdsl"), (tmp.path() / "scene.mdsl").string()), Catch::Contains("scene file"));
    CHECK_THAT(refusal(options("", "solver", ""), "", "solver"), Catch::Contains("own executable"));
    CHECK_THAT(refusal(options("", "", "no/such/dir/stats.json")),
               Catch::Contains("--stats 'no/such/dir/stats.json'") && Catch::Contains("does not exist"));
    CHECK_THAT(refusal(options("", "a_file/run.csv", "")), Catch::Contains("not a folder"));
    fs::create_directories("folder");
    CHECK_THAT(refusal(options("", "folder", "")), Catch::Contains("is a folder"));
    CHECK_THAT(refusal(options("a_file", "", "")), Catch::Contains("--out 'a_file' is a file"));
    CHECK_THAT(refusal(options("a_file/out", "", "")), Catch::Contains("is a file"));
    if (::geteuid() != 0) {  // root may write anywhere
        fs::create_directories("locked");
        fs::permissions("locked", fs::perms::owner_read | fs::perms::owner_exec);
        CHECK_THAT(refusal(options("", "locked/run.csv", "")), Catch::Contains("Permission denied"));
        CHECK_THAT(refusal(options("locked/out", "", "")), Catch::Contains("Permission denied"));
        fs::permissions("locked", fs::perms::owner_all);
    }
}
