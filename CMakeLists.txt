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

# The runtime: header-only; everything a solver needs travels as usage requirements of the target
# (nothing is set globally), as nanoflann's nanoflann::nanoflann does. mdsl::runtime_serial is the
# same without OpenMP (MDSL_OPENMP=OFF in mdsl_add_solver).
include(GNUInstallDirs)
function(mdsl_define_runtime name)
  add_library(${name} INTERFACE)
  target_include_directories(${name} INTERFACE
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${name} INTERFACE cxx_std_17)
  target_link_libraries(${name} INTERFACE Eigen3::Eigen)
  if(TARGET hdf5::hdf5)
    target_link_libraries(${name} INTERFACE hdf5::hdf5)
  else()
    # FindHDF5 before CMake 3.19 has no imported target.
    target_include_directories(${name} SYSTEM INTERFACE ${HDF5_INCLUDE_DIRS})
    target_compile_definitions(${name} INTERFACE ${HDF5_DEFINITIONS})
    target_link_libraries(${name} INTERFACE ${HDF5_LIBRARIES})
  endif()
endfunction()

mdsl_define_runtime(mdsl_runtime)
target_link_libraries(mdsl_runtime INTERFACE OpenMP::OpenMP_CXX)
set_target_properties(mdsl_runtime PROPERTIES EXPORT_NAME runtime)
add_library(mdsl::runtime ALIAS mdsl_runtime)

mdsl_define_runtime(mdsl_runtime_serial)
set_target_properties(mdsl_runtime_serial PROPERTIES EXPORT_NAME runtime_serial)
add_library(mdsl::runtime_serial ALIAS mdsl_runtime_serial)

# --- Installation: headers, templates, the compiler, and the CMake package -----------------------
#   PREFIX/include/mdsl/...                 runtime headers
#   PREFIX/share/mdsl/templates/...         solver templates
#   PREFIX/lib/mdsl/python/mdsl/...         the compiler (Python; needs Jinja2)
#   PREFIX/bin/mdslc                        the compiler's command
#   PREFIX/lib/cmake/mdsl/                  mdslConfig.cmake: mdsl::runtime, mdsl_add_solver()
option(MDSL_INSTALL "Install the runtime, the compiler and the CMake package" ${MDSL_TOP_LEVEL})
if(MDSL_INSTALL)
  find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter)
  execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import jinja2"
                  RESULT_VARIABLE mdsl_jinja2_missing OUTPUT_QUIET ERROR_QUIET)
  if(mdsl_jinja2_missing)
    message(FATAL_ERROR
      "mdslc needs the Python package Jinja2, which ${Python3_EXECUTABLE} cannot import.\n"
      "Install it (Debian: apt-get install python3-jinja2; or pip install jinja2), or point "
      "-DPython3_EXECUTABLE at a Python that has it.")
  endif()

  set(MDSL_INSTALL_PYTHONDIR "${CMAKE_INSTALL_LIBDIR}/mdsl/python")
  set(MDSL_INSTALL_TEMPLATEDIR "${CMAKE_INSTALL_DATADIR}/mdsl/templates")
  set(MDSL_INSTALL_BINDIR "${CMAKE_INSTALL_BINDIR}")
  set(MDSL_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/mdsl")

  install(DIRECTORY include/mdsl DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}" FILES_MATCHING PATTERN "*.hpp")
  install(DIRECTORY templates/ DESTINATION "${MDSL_INSTALL_TEMPLATEDIR}" FILES_MATCHING PATTERN "*.j2")
  install(DIRECTORY compiler/ DESTINATION "${MDSL_INSTALL_PYTHONDIR}/mdsl" FILES_MATCHING PATTERN "*.py")
  install(FILES VERSION DESTINATION "${MDSL_INSTALL_PYTHONDIR}/mdsl")
  configure_file(runtime/mdslc.in "${CMAKE_CURRENT_BINARY_DIR}/mdslc" @ONLY)
  install(PROGRAMS "${CMAKE_CURRENT_BINARY_DIR}/mdslc" DESTINATION "${MDSL_INSTALL_BINDIR}")

  install(TARGETS mdsl_runtime mdsl_runtime_serial EXPORT mdslTargets)
  install(EXPORT mdslTargets NAMESPACE mdsl:: DESTINATION "${MDSL_INSTALL_CMAKEDIR}")
  include(CMakePackageConfigHelpers)
  configure_package_config_file(runtime/cmake/mdslConfig.cmake.in
    "${CMAKE_CURRENT_BINARY_DIR}/mdslConfig.cmake"
    INSTALL_DESTINATION "${MDSL_INSTALL_CMAKEDIR}"
    PATH_VARS MDSL_INSTALL_BINDIR)
  # 0.x: a minor version may change the language, so only the same minor version is compatible.
  write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/mdslConfigVersion.cmake"
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/mdslConfig.cmake"
                "${CMAKE_CURRENT_BINARY_DIR}/mdslConfigVersion.cmake"
                runtime/cmake/mdslAddSolver.cmake
          DESTINATION "${MDSL_INSTALL_CMAKEDIR}")
endif()

if(MDSL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()
