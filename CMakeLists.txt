cmake_minimum_required(VERSION 3.25)
project(covgame VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Adversarial area-coverage game toolkit")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Tests and benchmarks only when covgame is the top-level project: a project
# that adds covgame with add_subdirectory gets the library and the CLI only.
option(COVGAME_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(COVGAME_BUILD_BENCHMARKS "Build the Google Benchmark suite" ${PROJECT_IS_TOP_LEVEL})
option(COVGAME_SANITIZE "Build with address and undefined-behaviour sanitizers (UB is fatal)" OFF)
option(COVGAME_BUILD_FUZZERS "Build the libFuzzer targets of tests/fuzz (clang; implies the sanitizers)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)  # header-only parts: Math, Odeint
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nanoflann REQUIRED)
find_package(Threads REQUIRED)

set(COVGAME_TOP_LEVEL OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(COVGAME_TOP_LEVEL ON)
endif()

# Precompiled headers for the library, the CLI and the tests: the heavy
# headers (Eigen, CLI11, nlohmann/json, toml++, GoogleTest) are parsed once
# per target instead of once per file, which shortens a clean build.
option(COVGAME_PRECOMPILE_HEADERS "Precompile the common headers of the library, CLI and tests" ON)

function(covgame_warnings target)
  if(COVGAME_TOP_LEVEL)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wshadow)
  endif()
  if(COVGAME_PRECOMPILE_HEADERS AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # g++ 12 reports libstdc++'s own std::string operator+ as overflowing or
    # overlapping (a known false positive of its -O2 flow analysis) once
    # <string> comes from a precompiled header, where it no longer counts as
    # a system header.
    # -Winvalid-pch: say so when a precompiled header cannot be used, instead
    # of silently parsing the headers again.
    target_compile_options(${target} PRIVATE -Winvalid-pch -Wno-stringop-overflow -Wno-array-bounds
                           -Wno-restrict)
  endif()
  if(COVGAME_SANITIZE OR COVGAME_BUILD_FUZZERS)
    # -fno-sanitize-recover: undefined behaviour aborts, so a test or a fuzz
    # run that meets it fails instead of printing a warning and passing.
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined
                           -fno-sanitize-recover=all -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
  if(COVGAME_BUILD_FUZZERS)
    # Coverage feedback for libFuzzer in the library and its tests; the fuzz
    # executables link the fuzzer runtime (tests/fuzz/CMakeLists.txt).
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()

# ---- library: src/<group>/*.cc, public headers in include/covgame/<group> ----
# The groups, upstream to downstream (docs/architecture.md); src/internal
# holds helpers that are not installed, src/cli the executable.
set(COVGAME_GROUPS common geometry integrals game dynamics analysis io render experiments)
set(COVGAME_LIB_SOURCES)
foreach(group ${COVGAME_GROUPS} internal)
  file(GLOB group_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${group}/*.cc)
  list(APPEND COVGAME_LIB_SOURCES ${group_sources})
endforeach()
add_library(covgame ${COVGAME_LIB_SOURCES})
add_library(covgame::covgame ALIAS covgame)
if(COVGAME_PRECOMPILE_HEADERS)
  target_precompile_headers(covgame PRIVATE <algorithm> <cmath> <filesystem> <functional>
                            <optional> <string> <vector> <Eigen/Core>)
endif()
# Position-independent, so that shared objects (the Python module, a
# consumer's plugin) can link the static library.
set_target_properties(covgame PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_features(covgame PUBLIC cxx_std_20)
# Boost.Math evaluates double special functions in long double by default;
# Owen's T calls erf without forwarding the caller's policy, so a per-call
# policy cannot turn that off (measured: 40% of a 1000 x 100 evaluation was
# long-double erf/exp). The library targets double precision, checked by
# tests/integrals/gaussian_moments_test.cc at 1e-12, so promotion is off library-wide.
# PRIVATE: no public header includes Boost.Math.
target_compile_definitions(covgame PRIVATE BOOST_MATH_PROMOTE_DOUBLE_POLICY=false)
target_include_directories(covgame PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
# src/internal/*.h: helpers shared inside the library, not installed.
target_include_directories(covgame PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(covgame
  PUBLIC Eigen3::Eigen Boost::headers
  PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json nanoflann::nanoflann Threads::Threads)
covgame_warnings(covgame)

# ---- vector special functions (src/internal/vector_math.h) ----
# glibc's libmvec AVX2 exp/erf/erfc, chosen at run time on CPUs with AVX2
# and FMA; the scalar path (std::exp, ...) is always built and is the only
# one where libmvec is missing (another libc, WebAssembly) or the option is
# off. Only src/internal/vector_math_avx2.cc is compiled for AVX2.
include(CheckCXXSourceCompiles)
set(COVGAME_LIBMVEC_DEFAULT OFF)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$" AND NOT EMSCRIPTEN)
  set(CMAKE_REQUIRED_LIBRARIES mvec)
  set(CMAKE_REQUIRED_FLAGS "-mavx2 -mfma")
  check_cxx_source_compiles([=[
    #include <immintrin.h>
    extern "C" __m256d _ZGVdN4v_exp(__m256d);
    int main() { double y[4]; _mm256_storeu_pd(y, _ZGVdN4v_exp(_mm256_set1_pd(1.0))); return y[0] > 2.0 ? 0 : 1; }
  ]=] COVGAME_HAVE_LIBMVEC_AVX2)
  unset(CMAKE_REQUIRED_LIBRARIES)
  unset(CMAKE_REQUIRED_FLAGS)
  set(COVGAME_LIBMVEC_DEFAULT ${COVGAME_HAVE_LIBMVEC_AVX2})
endif()
option(COVGAME_VECTOR_MATH "Batched exp/erf/erfc from glibc's libmvec (AVX2, chosen at run time)"
       ${COVGAME_LIBMVEC_DEFAULT})
if(COVGAME_VECTOR_MATH)
  if(NOT COVGAME_HAVE_LIBMVEC_AVX2)
    message(FATAL_ERROR "COVGAME_VECTOR_MATH is ON but glibc's libmvec (AVX2) was not found; pass -DCOVGAME_VECTOR_MATH=OFF")
  endif()
  target_compile_definitions(covgame PRIVATE COVGAME_HAVE_LIBMVEC)
  set_source_files_properties(${PROJECT_SOURCE_DIR}/src/internal/vector_math_avx2.cc
                              PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma" SKIP_PRECOMPILE_HEADERS ON)
  target_link_libraries(covgame PRIVATE mvec)
endif()

if(COVGAME_SANITIZE OR COVGAME_BUILD_FUZZERS)
  # An instrumented static library needs the sanitizer runtimes wherever it
  # is linked, so every target that links it (a consumer, too) links them.
  target_link_options(covgame INTERFACE $<BUILD_INTERFACE:-fsanitize=address,undefined>)
endif()

# ---- optional MPI: `mpirun -np K covgame sweep ...` (src/experiments/sweep_mpi.cc) ----
find_package(MPI COMPONENTS CXX QUIET)
option(COVGAME_MPI "Distributed sweeps over MPI (default: on when MPI is found)" ${MPI_CXX_FOUND})
if(COVGAME_MPI)
  if(NOT MPI_CXX_FOUND)
    message(FATAL_ERROR "COVGAME_MPI is ON but no MPI was found; install libopenmpi-dev or pass -DCOVGAME_MPI=OFF")
  endif()
  target_link_libraries(covgame PRIVATE MPI::MPI_CXX)
  target_compile_definitions(covgame PRIVATE COVGAME_HAVE_MPI)
endif()

# ---- executable: thin CLI, one file per subcommand in src/cli ----
file(GLOB COVGAME_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/cli/*.cc)
add_executable(covgame_cli ${COVGAME_CLI_SOURCES})
set_target_properties(covgame_cli PROPERTIES OUTPUT_NAME covgame
                      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(covgame_cli PRIVATE covgame::covgame CLI11::CLI11
                      nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
covgame_warnings(covgame_cli)
if(COVGAME_PRECOMPILE_HEADERS)
  target_precompile_headers(covgame_cli PRIVATE <filesystem> <string> <vector> <CLI/CLI.hpp>
                            <nlohmann/json.hpp> <covgame/io/scenario.h>)
endif()
target_compile_definitions(covgame_cli PRIVATE COVGAME_VERSION="${PROJECT_VERSION}")

# ---- Python module covgame._covgame (python/; pybind11 + numpy) ----
# On by default at top level when pybind11 is found (scripts/setup.sh installs
# it); setup.py builds it the same way for `pip install .`.
# The interpreter: Python_EXECUTABLE if given (setup.py passes its own),
# else Debian's /usr/bin/python3, whose numpy and pytest the packages provide.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG QUIET)
set(COVGAME_PYTHON_DEFAULT OFF)
if(pybind11_FOUND AND PROJECT_IS_TOP_LEVEL)
  set(COVGAME_PYTHON_DEFAULT ON)
endif()
option(COVGAME_PYTHON "Build the Python module" ${COVGAME_PYTHON_DEFAULT})
if(COVGAME_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "COVGAME_PYTHON is ON but pybind11 was not found; install pybind11-dev")
  endif()
  pybind11_add_module(_covgame python/src/covgame_module.cc)
  target_link_libraries(_covgame PRIVATE covgame::covgame)
  # The package in the build tree: build/python/covgame/{*.py, _covgame*.so}.
  set(COVGAME_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
  set_target_properties(_covgame PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${COVGAME_PYTHON_DIR}/covgame)
  add_custom_command(TARGET _covgame POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/python/covgame
            ${COVGAME_PYTHON_DIR}/covgame)
  covgame_warnings(_covgame)
endif()

if(COVGAME_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(COVGAME_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(COVGAME_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

# ---- install: the CLI, the headers, the library as a CMake package ----
# find_package(covgame 0.1 REQUIRED) + target_link_libraries(app covgame::covgame)
# against the install prefix (tests/package checks it).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(COVGAME_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/covgame)
install(TARGETS covgame EXPORT covgameTargets
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS covgame_cli)
install(DIRECTORY include/covgame DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT covgameTargets NAMESPACE covgame:: DESTINATION ${COVGAME_CMAKE_DIR})
configure_package_config_file(cmake/covgameConfig.cmake.in
  ${PROJECT_BINARY_DIR}/covgameConfig.cmake INSTALL_DESTINATION ${COVGAME_CMAKE_DIR})
# 0.x: a minor version may change the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/covgameConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/covgameConfig.cmake
              ${PROJECT_BINARY_DIR}/covgameConfigVersion.cmake
        DESTINATION ${COVGAME_CMAKE_DIR})
