# A project of its own that builds an mdsl solver with nothing but the installed mdsl package:
#
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/where/mdsl/is/installed
#   cmake --build build
#   ./build/column --t-end 0.2 --out run
cmake_minimum_required(VERSION 3.20)   # DEPFILE of add_custom_command with Makefile generators
project(mdsl_cmake_example LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)  # solvers want optimisation
endif()

find_package(mdsl CONFIG REQUIRED)

# The scene is compiled to C++ at build time (into the build tree) and built against
# mdsl::runtime; editing column.mdsl rebuilds the solver.
mdsl_add_solver(column column.mdsl)
