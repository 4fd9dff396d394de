find_package(Catch2 2 REQUIRED)
include(Catch)

set(MDSL_TEST_SOURCES
  main.cpp
  test_kernels.cpp
  test_eos.cpp
  test_neighbour_grid.cpp
  test_hashed_grid.cpp
  test_geometry.cpp
  test_hdf5_snapshots.cpp
  test_csv.cpp
  test_cli.cpp
  test_run_parameters.cpp
  test_progress.cpp
  test_stats.cpp
  test_config.cpp
  test_models.cpp
  test_integrators.cpp
  test_solver_support.cpp
  test_sweep.cpp
  test_sweep_lanes.cpp
  test_periodic.cpp
  test_threads.cpp
  test_output_paths.cpp
  test_run_guards.cpp
  test_walls.cpp
  test_wall_motion.cpp
  test_checkpoint.cpp)

# Warnings are for our own code only; they are not pushed onto users of mdsl::runtime.
set(MDSL_TEST_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

add_executable(mdsl_tests ${MDSL_TEST_SOURCES})
target_link_libraries(mdsl_tests PRIVATE mdsl::runtime Catch2::Catch2)
target_compile_options(mdsl_tests PRIVATE ${MDSL_TEST_WARNINGS})
catch_discover_tests(mdsl_tests TEST_PREFIX "double.")

# The same numerical and I/O tests with mdsl::real = float: the runtime must compile, keep its
# accuracy within float's precision, and still write double on disk.
add_executable(mdsl_tests_float
  main.cpp test_kernels.cpp test_eos.cpp test_neighbour_grid.cpp test_hashed_grid.cpp test_geometry.cpp test_hdf5_snapshots.cpp
  test_sweep.cpp test_periodic.cpp test_wall_motion.cpp)
target_link_libraries(mdsl_tests_float PRIVATE mdsl::runtime Catch2::Catch2)
target_compile_definitions(mdsl_tests_float PRIVATE MDSL_REAL=float)
target_compile_options(mdsl_tests_float PRIVATE ${MDSL_TEST_WARNINGS})
catch_discover_tests(mdsl_tests_float TEST_PREFIX "float.")
