// config.hpp: the real type and the pragma table (the loops must give the serial results with
// or without OpenMP), and the thread-count wrappers.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "mdsl/config.hpp"
#include "test_support.hpp"

TEST_CASE("real defaults to double", "[config]") {
    STATIC_REQUIRE(std::is_same<mdsl::real, double>::value);
}

TEST_CASE("pragma table: reductions and parallel loops", "[config]") {
    const std::int64_t n = 100000;
    std::vector<double> a(static_cast<std::size_t>(n));
    MDSL_OMP_PARALLEL_FOR_STATIC
    for (std::int64_t i = 0; i < n; ++i) a[std::size_t(i)] = double(i % 1000);
    std::vector<double> b(static_cast<std::size_t>(n));
    MDSL_OMP_PARALLEL_FOR_DYNAMIC
    for (std::int64_t i = 0; i < n; ++i) b[std::size_t(i)] = 2 * a[std::size_t(i)];

    double sum = 0;
    MDSL_OMP_PARALLEL_FOR_REDUCE_SUM(sum)
    for (std::int64_t i = 0; i < n; ++i) sum += b[std::size_t(i)];
    CHECK(sum == 2.0 * 100 * (999.0 * 1000 / 2));  // integers: exact in any order

    double biggest = -1;
    MDSL_OMP_PARALLEL_FOR_REDUCE_MAX(biggest)
    for (std::int64_t i = 0; i < n; ++i) biggest = std::max(biggest, a[std::size_t(i)]);
    CHECK(biggest == 999.0);

    double s1 = 0, s2 = 0;
    MDSL_OMP_SIMD_REDUCE_SUM(s1, s2)
    for (std::int64_t i = 0; i < 1000; ++i) {
        s1 += a[std::size_t(i)];
        s2 += 1.0;
    }
    CHECK(s1 == 999.0 * 1000 / 2);
    CHECK(s2 == 1000.0);

    std::vector<float> c(64, 1.0f);
    MDSL_OMP_SIMD
    for (int i = 0; i < 64; ++i) c[std::size_t(i)] *= 3.0f;
    CHECK(c[63] == 3.0f);
}

TEST_CASE("thread count wrappers", "[config]") {
    mdsl_test::ThreadsGuard restore;
    CHECK(mdsl::max_threads() >= 1);
    mdsl::set_threads(3);
#if defined(_OPENMP)
    CHECK(mdsl::max_threads() == 3);
#else
    CHECK(mdsl::max_threads() == 1);
#endif
    mdsl::set_threads(0);  // keeps the current setting
#if defined(_OPENMP)
    CHECK(mdsl::max_threads() == 3);
#endif
    CHECK(mdsl::thread_num() == 0);
    CHECK(mdsl::team_size() == 1);
}
