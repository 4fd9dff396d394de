// The names of the files the snapshot writer (hdf5_snapshots.hpp) makes in its output folder, in
// one place: the writer clears exactly these at the start of a run, and the solver's check of its
// output paths (output_paths.hpp) refuses a --csv or --stats onto any of them.
#pragma once

#include <array>
#include <string>

namespace mdsl {

// The kinds of particle, each a series of its own in the XDMF files (the order of the blocks).
inline constexpr std::array<const char*, 2> snapshot_kinds{"fluid", "walls"};

// Is `name` (a file name in the output folder) one the snapshot writer makes for `basename`, or
// its temporary ".tmp" name? BASE.xdmf, BASE_fluid.xdmf, BASE_walls.xdmf, BASE_NNNNN.h5,
// BASE_NNNNN.xmf and BASE_NNNNN-MMMMM.xmf (NNNNN: five or more digits).
inline bool is_snapshot_file(const std::string& basename, std::string name) {
    const std::string tmp = ".tmp";
    if (name.size() > tmp.size() && name.compare(name.size() - tmp.size(), tmp.size(), tmp) == 0)
        name.resize(name.size() - tmp.size());
    if (name == basename + ".xdmf") return true;
    for (const char* kind : snapshot_kinds)
        if (name == basename + "_" + kind + ".xdmf") return true;
    if (name.rfind(basename + "_", 0) != 0) return false;
    std::string rest = name.substr(basename.size() + 1);
    std::string ext;
    if (rest.size() > 3 && rest.compare(rest.size() - 3, 3, ".h5") == 0) ext = ".h5";
    if (rest.size() > 4 && rest.compare(rest.size() - 4, 4, ".xmf") == 0) ext = ".xmf";
    if (ext.empty()) return false;
    rest.resize(rest.size() - ext.size());
    const auto number = [](const std::string& t) {
        if (t.size() < 5) return false;
        for (const char c : t)
            if (c < '0' || c > '9') return false;
        return true;
    };
    const std::size_t dash = rest.find('-');
    if (dash == std::string::npos) return number(rest);
    return ext == ".xmf" && number(rest.substr(0, dash)) && number(rest.substr(dash + 1));
}

}  // namespace mdsl
