# mdsl_add_solver(<target> <scene.mdsl> [OPTIONS <mdslc flags>...] [OUTPUT_DIR <dir>])
#
# Runs mdslc on the scene at build time, into the build tree, and builds the executable <target>
# from the generated C++ linked to mdsl::runtime. mdslc writes a depfile, so the solver is
# regenerated when the scene, a template, a runtime header or the compiler itself changes.
#
# Cache variables that apply to every solver (see docs/cmake.md):
#   MDSL_PRECISION   double (default) or float: the type of the particle arithmetic (mdslc
#                    --precision checks the scene's constants fit it)
#   MDSL_ARCH_FLAGS  extra compile flags such as -march=native or -march=x86-64-v3 (default: none)
#   MDSL_OPENMP      ON (default) or OFF: OpenMP threads in the solver
# HDF5 is found by CMake's FindHDF5; point it at a particular installation with HDF5_ROOT.

set(MDSL_PRECISION "double" CACHE STRING "Particle arithmetic of mdsl solvers: double or float")
set_property(CACHE MDSL_PRECISION PROPERTY STRINGS double float)
set(MDSL_ARCH_FLAGS "" CACHE STRING "Extra compile flags of mdsl solvers, e.g. -march=native")
option(MDSL_OPENMP "Build mdsl solvers with OpenMP" ON)

function(mdsl_add_solver target)
  set(usage "usage: mdsl_add_solver(<target> <scene.mdsl> [OPTIONS <mdslc flags>...] [OUTPUT_DIR <dir>])")
  if(ARGC LESS 2)
    message(FATAL_ERROR "mdsl_add_solver: a target name and a scene file are required\n${usage}")
  endif()
  set(scene "${ARGV1}")
  cmake_parse_arguments(PARSE_ARGV 2 ARG "" "OUTPUT_DIR" "OPTIONS")
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "mdsl_add_solver(${target} ...): unexpected arguments '${ARG_UNPARSED_ARGUMENTS}'\n${usage}")
  endif()
  if(ARG_KEYWORDS_MISSING_VALUES)
    message(FATAL_ERROR "mdsl_add_solver(${target} ...): ${ARG_KEYWORDS_MISSING_VALUES} needs a value\n${usage}")
  endif()
  if(TARGET "${target}")
    message(FATAL_ERROR "mdsl_add_solver: a target named '${target}' already exists")
  endif()
  if(NOT target MATCHES "^[A-Za-z_][A-Za-z0-9_.+-]*$")
    message(FATAL_ERROR "mdsl_add_solver: '${target}' is not a valid target name")
  endif()
  if(NOT MDSL_PRECISION MATCHES "^(double|float)$")
    message(FATAL_ERROR "MDSL_PRECISION must be double or float, not '${MDSL_PRECISION}'")
  endif()

  get_filename_component(scene_path "${scene}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
  if(NOT EXISTS "${scene_path}" OR IS_DIRECTORY "${scene_path}")
    message(FATAL_ERROR "mdsl_add_solver(${target} ...): scene file '${scene}' not found (looked for ${scene_path})")
  endif()

  if(ARG_OUTPUT_DIR)
    get_filename_component(out_dir "${ARG_OUTPUT_DIR}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_BINARY_DIR}")
  else()
    set(out_dir "${CMAKE_CURRENT_BINARY_DIR}/mdsl/${target}")
  endif()
  # Generated code belongs to the build tree, never to the sources (unless they are one tree).
  file(RELATIVE_PATH in_binary "${CMAKE_BINARY_DIR}" "${out_dir}")
  file(RELATIVE_PATH in_source "${CMAKE_SOURCE_DIR}" "${out_dir}")
  if(in_binary MATCHES "^\\.\\." AND NOT in_source MATCHES "^\\.\\.")
    message(FATAL_ERROR "mdsl_add_solver(${target} ...): OUTPUT_DIR '${ARG_OUTPUT_DIR}' is in the source tree; "
                        "generated solvers go into the build tree (${CMAKE_BINARY_DIR})")
  endif()

  set(cpp "${out_dir}/${target}.cpp")
  set(dep "${out_dir}/${target}.d")
  file(MAKE_DIRECTORY "${out_dir}")
  add_custom_command(
    OUTPUT "${cpp}"
    COMMAND "${MDSL_MDSLC}" "${scene_path}" -o "${cpp}" --depfile "${dep}" "--precision=${MDSL_PRECISION}"
            ${ARG_OPTIONS}
    DEPENDS "${scene_path}" "${MDSL_MDSLC}"
    DEPFILE "${dep}"
    COMMENT "mdslc ${scene} -> ${cpp}"
    VERBATIM)
  add_executable("${target}" "${cpp}")
  if(MDSL_OPENMP)
    target_link_libraries("${target}" PRIVATE mdsl::runtime)
  else()
    target_link_libraries("${target}" PRIVATE mdsl::runtime_serial)
  endif()
  if(MDSL_PRECISION STREQUAL "float")
    target_compile_definitions("${target}" PRIVATE MDSL_REAL=float)
  endif()
  if(MDSL_ARCH_FLAGS)
    separate_arguments(arch_flags NATIVE_COMMAND "${MDSL_ARCH_FLAGS}")
    target_compile_options("${target}" PRIVATE ${arch_flags})
  endif()
  set_property(TARGET "${target}" PROPERTY MDSL_SCENE "${scene_path}")

  get_property(multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
  if(NOT multi_config AND NOT CMAKE_BUILD_TYPE)
    message(WARNING "mdsl_add_solver(${target} ...): CMAKE_BUILD_TYPE is not set, so the solver is "
                    "built without optimisation and runs many times slower; configure with "
                    "-DCMAKE_BUILD_TYPE=Release")
  endif()
endfunction()
