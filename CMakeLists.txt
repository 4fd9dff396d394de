cmake_minimum_required(VERSION 3.16)

# One version for the Python compiler and the C++ runtime: the VERSION file.
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/VERSION" MDSL_VERSION_TEXT)
string(STRIP "${MDSL_VERSION_TEXT}" MDSL_VERSION_TEXT)
# C only because FindHDF5 test-compiles a C program; the runtime itself is C++17.
project(mdsl VERSION ${MDSL_VERSION_TEXT} LANGUAGES C CXX)

# Tests default on for a top-level build only, so that a generated solver that pulls mdsl in
# with add_subdirectory() does not need Catch2.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(MDSL_TOP_LEVEL ON)
else()
  set(MDSL_TOP_LEVEL OFF)
endif()
option(MDSL_BUILD_TESTS "Build the C++ runtime tests (needs Catch2 v2)" ${MDSL_TOP_LEVEL})

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# The runtime: header-only; everything a solver needs travels as usage requirements of this
# target (nothing is set globally), as nanoflann's nanoflann::nanoflann does.
add_library(mdsl_runtime INTERFACE)
add_library(mdsl::runtime ALIAS mdsl_runtime)
target_include_directories(mdsl_runtime INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(mdsl_runtime INTERFACE cxx_std_17)
target_link_libraries(mdsl_runtime INTERFACE OpenMP::OpenMP_CXX Eigen3::Eigen)
if(TARGET hdf5::hdf5)
  target_link_libraries(mdsl_runtime INTERFACE hdf5::hdf5)
else()
  # FindHDF5 before CMake 3.19 has no imported target.
  target_include_directories(mdsl_runtime SYSTEM INTERFACE ${HDF5_INCLUDE_DIRS})
  target_compile_definitions(mdsl_runtime INTERFACE ${HDF5_DEFINITIONS})
  target_link_libraries(mdsl_runtime INTERFACE ${HDF5_LIBRARIES})
endif()

# An install/export step (mdslConfig.cmake exporting mdsl::runtime) belongs here later.

if(MDSL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()
