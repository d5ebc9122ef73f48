cmake_minimum_required(VERSION 3.22)
project(rvbench VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RVBENCH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RVBENCH_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(RVBENCH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RVBENCH_FUZZ "Build the libFuzzer targets of the input parsers (needs clang)" OFF)
if(RVBENCH_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RVBENCH_FUZZ needs clang (libFuzzer): configure with the 'asan' preset or CXX=clang++")
endif()

# --- third-party packages (all from Debian; see README "Dependencies") -------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(CGAL 5.5 REQUIRED)
# Debian's VTK exports targets that reference MPI::MPI_C.
find_package(MPI COMPONENTS C REQUIRED)
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel FiltersCore FiltersGeneral FiltersVerdict
  IOXML IOGeometry IOPLY IOImage ImagingCore
  RenderingCore RenderingOpenGL2 RenderingFreeType RenderingContext2D
  RenderingContextOpenGL2 RenderingAnnotation ChartsCore ViewsContext2D InteractionStyle)
# DCMTK: DICOM RT Structure Sets (recon/contours/rtstruct_io.h).
find_package(DCMTK REQUIRED CONFIG)
# zlib (a VTK dependency): the integrity check of gzipped NIfTI files.
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MAXFLOW REQUIRED IMPORTED_TARGET maxflow)
find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)
find_library(TETGEN_LIBRARY NAMES tet REQUIRED)
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)

# A compiler cache (Debian's ccache) when one is installed: the test command
# builds twice (release, sanitizers) and CI builds from a clean clone. Paths
# are made relative to the source folder so that caches carry across clones
# (bootstrap.sh sets CCACHE_BASEDIR and CCACHE_NOHASHDIR).
find_program(RVBENCH_CCACHE ccache)
if(RVBENCH_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${RVBENCH_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${RVBENCH_CCACHE})
endif()

find_package(Git QUIET)
set(RVBENCH_GIT_COMMIT "unknown")
if(GIT_FOUND AND EXISTS "${CMAKE_SOURCE_DIR}/.git")
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE RVBENCH_GIT_COMMIT
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()

# Warnings and sanitizers are attached to targets through this interface
# library instead of global flags.
add_library(rvbench_options INTERFACE)
target_compile_options(rvbench_options INTERFACE -Wall -Wextra -Wpedantic -Wno-deprecated-declarations)
if(RVBENCH_SANITIZE)
  target_compile_options(rvbench_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(rvbench_options INTERFACE -fsanitize=address,undefined)
endif()
# libFuzzer's coverage feedback goes into the parsers' sources only (see
# tests/fuzz): everywhere it would slow the sanitizer test run several-fold.
set(RVBENCH_FUZZED_SOURCES
  ${CMAKE_SOURCE_DIR}/recon/src/contours/contour_json.cpp ${CMAKE_SOURCE_DIR}/recon/base/src/contours.cpp
  ${CMAKE_SOURCE_DIR}/recon/src/contours/bivme_reader.cpp ${CMAKE_SOURCE_DIR}/recon/base/src/image_geometry.cpp
  ${CMAKE_SOURCE_DIR}/recon/src/reconstruct.cpp ${CMAKE_SOURCE_DIR}/studies/src/study.cpp
  ${CMAKE_SOURCE_DIR}/phantoms/src/phantom.cpp ${CMAKE_SOURCE_DIR}/phantoms/src/shapes.cpp
  ${CMAKE_SOURCE_DIR}/recon/src/contours/nifti_io.cpp ${CMAKE_SOURCE_DIR}/recon/src/contours/label_map.cpp
  ${CMAKE_SOURCE_DIR}/recon/src/contours/rtstruct_io.cpp ${CMAKE_SOURCE_DIR}/metrics/src/mesh_io.cpp)

add_subdirectory(recon/base)
add_subdirectory(metrics)
add_subdirectory(recon)
add_subdirectory(phantoms)
if(EXISTS ${CMAKE_SOURCE_DIR}/studies/CMakeLists.txt)
  add_subdirectory(studies)
endif()
if(EXISTS ${CMAKE_SOURCE_DIR}/reports/CMakeLists.txt)
  add_subdirectory(reports)
endif()
if(RVBENCH_FUZZ)
  set_source_files_properties(${RVBENCH_FUZZED_SOURCES}
    DIRECTORY ${CMAKE_SOURCE_DIR}/recon ${CMAKE_SOURCE_DIR}/recon/base ${CMAKE_SOURCE_DIR}/studies ${CMAKE_SOURCE_DIR}/phantoms
      ${CMAKE_SOURCE_DIR}/metrics
    PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
endif()

# The one command-line program, built at build/rvbench.
add_executable(rvbench studies/cli/main.cpp studies/cli/commands.cpp studies/cli/recon_command.cpp studies/cli/metric_commands.cpp
  studies/cli/study_commands.cpp studies/cli/report_command.cpp
  studies/cli/gate_command.cpp studies/cli/bench_command.cpp)
# Only build_info.cpp sees the commit, in a target of its own (the Makefile
# generator rebuilds every object of a target whose flags change): a new
# commit recompiles that one file.
add_library(rvbench_build_info STATIC studies/cli/build_info.cpp)
if(RVBENCH_SANITIZE)
  set(RVBENCH_SANITIZERS "address,undefined")
else()
  set(RVBENCH_SANITIZERS "none")
endif()
target_compile_definitions(rvbench_build_info PRIVATE
  RVBENCH_VERSION="${PROJECT_VERSION}" RVBENCH_GIT_COMMIT="${RVBENCH_GIT_COMMIT}"
  RVBENCH_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
  RVBENCH_BUILD_TYPE="${CMAKE_BUILD_TYPE}" RVBENCH_SANITIZERS="${RVBENCH_SANITIZERS}")
target_link_libraries(rvbench_build_info PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json rvbench_options)
target_link_libraries(rvbench PRIVATE rvbench_build_info rvbench_phantoms rvbench_recon rvbench_metrics
  nlohmann_json::nlohmann_json CLI11::CLI11 rvbench_options)
foreach(lib rvbench_studies rvbench_reports)
  if(TARGET ${lib})
    target_link_libraries(rvbench PRIVATE ${lib})
  endif()
endforeach()
set_target_properties(rvbench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(RVBENCH_BUILD_TESTS OR RVBENCH_BUILD_BENCHMARKS)
  enable_testing()
  add_subdirectory(tests)
endif()

# The libraries' layering, checked when CMake configures: the base links
# nothing of the project, the truth (phantoms) and the measurements (metrics)
# never link the method under test (rvbench_recon).
function(rvbench_link_closure target out)
  set(seen "")
  set(todo ${target})
  while(todo)
    list(POP_FRONT todo t)
    if(NOT TARGET ${t} OR t IN_LIST seen)
      continue()
    endif()
    list(APPEND seen ${t})
    foreach(prop LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
      get_target_property(libs ${t} ${prop})
      if(libs)
        list(APPEND todo ${libs})
      endif()
    endforeach()
  endwhile()
  set(${out} ${seen} PARENT_SCOPE)
endfunction()
foreach(rule "rvbench_base:rvbench_metrics,rvbench_recon,rvbench_phantoms"
             "rvbench_metrics:rvbench_recon,rvbench_phantoms" "rvbench_phantoms:rvbench_recon")
  string(REPLACE ":" ";" parts "${rule}")
  list(GET parts 0 lib)
  list(GET parts 1 forbidden)
  string(REPLACE "," ";" forbidden "${forbidden}")
  rvbench_link_closure(${lib} closure)
  foreach(f ${forbidden})
    if(f IN_LIST closure)
      message(FATAL_ERROR "${lib} links ${f}: the layering is base <- metrics, phantoms <- recon "
                          "<- studies <- reports (see README, How the folders fit together)")
    endif()
  endforeach()
endforeach()
