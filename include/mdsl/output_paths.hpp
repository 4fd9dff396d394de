// Every file a run will write, checked before the first step.
//
// A run writes up to four things: the snapshots and their XDMF index under --out DIR, the CSV
// file (--csv), the statistics (--stats) and its checkpoints (--checkpoint). Found only when they are written, a mistake costs
// the whole run (--stats into a missing folder failed after the last step) or silently loses a
// file (--csv X --stats X, or --csv DIR/scene.xdmf, each overwrote the other with exit 0). So
// before any work the solver checks that each can be created or written, and that no two of
// them, the snapshot writer's own files, this solver or the scene it came from are the same
// file. Nothing is created or truncated by the check: a refused command line leaves every file
// as it was.
//
// "The same file" is decided twice: by canonical path (symbolic links and `..` resolved, also
// for files that do not exist yet, which catches a link to a file a later output will create)
// and, for files that exist, by device and inode (which also catches hard links). Devices such
// as /dev/null may be shared: they are not files that could be lost.
#pragma once

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "mdsl/cli.hpp"
#include "mdsl/io/error_text.hpp"
#include "mdsl/io/snapshot_names.hpp"

namespace mdsl {

namespace detail {

namespace fs = std::filesystem;

struct FileIdentity {
    dev_t dev = 0;
    ino_t ino = 0;
    mode_t mode = 0;
};

// stat(2), following links; nullopt when nothing is there.
inline std::optional<FileIdentity> identity_of(const fs::path& p) {
    struct stat st {};
    if (::stat(p.c_str(), &st) != 0) return std::nullopt;
    return FileIdentity{st.st_dev, st.st_ino, st.st_mode};
}

inline bool same_identity(const std::optional<FileIdentity>& a, const std::optional<FileIdentity>& b) {
    return a && b && a->dev == b->dev && a->ino == b->ino;
}

// The absolute path with every symbolic link resolved, also a dangling one (whose target a later
// output would create) and a path whose tail does not exist yet.
inline fs::path resolved(const fs::path& p) {
    std::error_code ec;
    fs::path cur = fs::absolute(p, ec);
    if (ec) cur = p;
    for (int hops = 0; hops < 40; ++hops) {
        const fs::file_status link = fs::symlink_status(cur, ec);
        if (ec || !fs::is_symlink(link)) break;
        const fs::path target = fs::read_symlink(cur, ec);
        if (ec) break;
        cur = target.is_absolute() ? target : cur.parent_path() / target;
    }
    fs::path canon = fs::weakly_canonical(cur, ec);
    return ec ? cur.lexically_normal() : canon;
}

// True when `inner` lies strictly inside folder `outer` (both resolved).
inline bool strictly_inside(const fs::path& inner, const fs::path& outer) {
    auto i = inner.begin();
    for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
        if (o->empty()) continue;  // a trailing separator
        if (i == inner.end() || *i != *o) return false;
    }
    for (; i != inner.end(); ++i)
        if (!i->empty()) return true;
    return false;
}

inline std::string quoted(const std::string& s) { return "'" + s + "'"; }

// One output of the run, as the user named it.
struct OutputFile {
    std::string option;  // "--csv" or "--stats"
    std::string path;    // as given
    fs::path real;       // resolved
    std::optional<FileIdentity> id;

    bool is_device() const { return id && !S_ISREG(id->mode) && !S_ISDIR(id->mode); }
    std::string named() const { return option + " " + quoted(path); }
};

// Can a file be written at `f.path`, without creating or truncating it now?
inline void check_writable(const OutputFile& f, const std::optional<fs::path>& out_dir_to_create) {
    if (f.id && S_ISDIR(f.id->mode))
        throw UsageError(f.named() + " is a folder; name a file, e.g. " + f.option + " " + (fs::path(f.path) / "run").string() +
                         (f.option == "--stats" ? ".json" : ".csv"));
    if (f.id) {
        if (::access(f.path.c_str(), W_OK) != 0)
            throw UsageError("cannot write " + f.named() + ": " + system_error_text(errno));
        return;
    }
    const fs::path parent = fs::path(f.path).parent_path().empty() ? fs::path(".") : fs::path(f.path).parent_path();
    const auto parent_id = identity_of(parent);
    if (!parent_id) {
        if (out_dir_to_create && resolved(parent) == *out_dir_to_create) return;  // --out creates it first
        throw UsageError("cannot create " + f.named() + ": the folder " + quoted(parent.string()) +
                         " does not exist; create it first or choose another path");
    }
    if (!S_ISDIR(parent_id->mode))
        throw UsageError("cannot create " + f.named() + ": " + quoted(parent.string()) + " is not a folder");
    if (::access(parent.c_str(), W_OK | X_OK) != 0)
        throw UsageError("cannot create " + f.named() + " in " + quoted(parent.string()) + ": " + system_error_text(errno));
}

}  // namespace detail

// Throws UsageError (exit 1, before any work) when an output cannot be written or two outputs
// are the same file. `scene_file` is the scene the solver was generated from (as mdslc was given
// it; checked only where it exists from here) and `self` this executable.
inline void check_output_paths(const RunOptions& o, const std::string& scene_name, const std::string& scene_file,
                               const std::string& self = "/proc/self/exe") {
    namespace fs = std::filesystem;
    using detail::quoted;

    // The snapshot folder: created by the run if missing, so only its nearest existing ancestor
    // must be a writable folder.
    std::optional<fs::path> out_dir;
    std::optional<detail::FileIdentity> out_id;
    if (!o.out_dir.empty()) {
        out_dir = detail::resolved(o.out_dir);
        out_id = detail::identity_of(o.out_dir);
        if (out_id && !S_ISDIR(out_id->mode))
            throw UsageError("--out " + quoted(o.out_dir) + " is a file, not a folder; choose another folder for the "
                             "snapshots (or --out '' for none)");
        fs::path existing = fs::path(o.out_dir);
        std::optional<detail::FileIdentity> ancestor;
        for (;;) {
            if (existing.empty()) existing = ".";
            ancestor = detail::identity_of(existing);
            if (ancestor || existing == "." || existing == existing.root_path()) break;
            existing = existing.parent_path();
        }
        if (!ancestor)
            throw UsageError("cannot create --out " + quoted(o.out_dir) + ": " + quoted(existing.string()) + ": " +
                             system_error_text(errno));
        if (!S_ISDIR(ancestor->mode))
            throw UsageError("cannot create --out " + quoted(o.out_dir) + ": " + quoted(existing.string()) + " is a file");
        if (::access(existing.c_str(), W_OK | X_OK) != 0)
            throw UsageError("cannot write snapshots into --out " + quoted(o.out_dir) + " (" + quoted(existing.string()) +
                             "): " + system_error_text(errno));
    }

    std::vector<detail::OutputFile> files;
    // The checkpoint file too, when the run is asked to write checkpoints (a SIGTERM alone writes
    // one where --checkpoint says; a mistake there is reported when it happens, exit 1).
    const bool checkpoints = o.checkpoint_every > 0 || o.checkpoint_wall > 0;
    for (const auto& [option, path] : {std::pair<const char*, std::string>{"--csv", o.csv_path},
                                       std::pair<const char*, std::string>{"--stats", o.stats_path},
                                       std::pair<const char*, std::string>{
                                           "--checkpoint", checkpoints ? o.checkpoint_path : std::string()}}) {
        if (path.empty()) continue;
        files.push_back({option, path, detail::resolved(path), detail::identity_of(path)});
    }

    // The snapshot writer's files in DIR (is_snapshot_file), by name and, for those that
    // exist already, by inode.
    const auto owned_by_snapshots = [&](const fs::path& file) {
        if (!out_dir || !is_snapshot_file(scene_name, file.filename().string())) return false;
        return detail::resolved(file.parent_path().empty() ? "." : file.parent_path()) == *out_dir;
    };
    std::vector<std::pair<fs::path, detail::FileIdentity>> snapshot_files;
    if (out_id) {
        std::error_code ec;
        for (fs::directory_iterator it(o.out_dir, ec), end; !ec && it != end; it.increment(ec)) {
            if (!is_snapshot_file(scene_name, it->path().filename().string())) continue;
            if (const auto id = detail::identity_of(it->path())) snapshot_files.emplace_back(it->path(), *id);
        }
    }
    const std::string snapshot_names =
        out_dir ? (fs::path(o.out_dir) / (scene_name + "_NNNNN.h5")).string() + " and " +
                      (fs::path(o.out_dir) / (scene_name + ".xdmf")).string() + " (with _fluid.xdmf and _walls.xdmf)"
                : std::string();

    for (const detail::OutputFile& f : files) {
        if (f.is_device()) {  // /dev/null, /dev/stdout, a FIFO: nothing there can be lost
            detail::check_writable(f, out_dir);
            continue;
        }
        if (out_dir) {
            if (f.real == *out_dir || detail::same_identity(f.id, out_id))
                throw UsageError(f.named() + " is the snapshot folder of --out " + quoted(o.out_dir) +
                                 "; give the file another name");
            if (detail::strictly_inside(*out_dir, f.real))
                throw UsageError(f.named() + " would be a file where --out " + quoted(o.out_dir) +
                                 " needs a folder; choose another name");
            bool collides = owned_by_snapshots(fs::path(f.path));
            for (const auto& [path, id] : snapshot_files) collides = collides || detail::same_identity(f.id, id);
            if (collides)
                throw UsageError(f.named() + " is one of the snapshot files: --out " + quoted(o.out_dir) + " writes " +
                                 snapshot_names + " (and their .tmp files) and removes those an earlier run "
                                 "left; choose another name or folder");
        }
        if (!scene_file.empty() && detail::same_identity(f.id, detail::identity_of(scene_file)))
            throw UsageError(f.named() + " is the scene file this solver was generated from (" + scene_file +
                             "); choose another name");
        if (detail::same_identity(f.id, detail::identity_of(self)))
            throw UsageError(f.named() + " is this solver's own executable; choose another name");
        detail::check_writable(f, out_dir);
    }
    for (std::size_t a = 0; a < files.size(); ++a)
        for (std::size_t b = a + 1; b < files.size(); ++b) {
            const auto& f = files[a];
            const auto& g = files[b];
            if (f.is_device() || g.is_device()) continue;
            if (f.real == g.real || detail::same_identity(f.id, g.id))
                throw UsageError(f.named() + " and " + g.named() + " are the same file, so one would overwrite "
                                 "the other; give them different names");
        }
}

}  // namespace mdsl
