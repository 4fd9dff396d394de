// Helpers shared by the runtime tests.
#pragma once

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <type_traits>

#include <unistd.h>

#include "mdsl/config.hpp"

namespace mdsl_test {

// True in the test build with -DMDSL_REAL=float; tolerances that depend on it say so.
constexpr bool real_is_float = std::is_same_v<mdsl::real, float>;

// A fresh directory under the system temp dir, removed with everything in it at scope exit.
// The pid keeps the double and float test executables apart when ctest runs them in parallel.
class TempDir {
public:
    explicit TempDir(const std::string& name) {
        static std::atomic<int> counter{0};
        path_ = std::filesystem::temp_directory_path() /
                ("mdsl_test_" + name + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
        std::filesystem::remove_all(path_);
        std::filesystem::create_directories(path_);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    const std::filesystem::path& path() const { return path_; }
    std::string str(const std::string& leaf = "") const { return (leaf.empty() ? path_ : path_ / leaf).string(); }

private:
    std::filesystem::path path_;
};

inline std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// Restores the OpenMP thread count a test changed.
class ThreadsGuard {
public:
    ThreadsGuard() : saved_(mdsl::max_threads()) {}
    ~ThreadsGuard() { mdsl::set_threads(saved_); }

private:
    int saved_;
};

}  // namespace mdsl_test
