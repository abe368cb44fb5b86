# The WebAssembly build of the playground module (docs/playground/covgame.js):
# the library sources the page needs, compiled with emscripten's em++, plus the
# embind bindings of wasm/covgame_wasm.cc. Configure with emcmake, through
# scripts/build-wasm.sh; the native build (the top-level CMakeLists.txt) never
# includes this directory.
cmake_minimum_required(VERSION 3.20)
project(covgame_wasm LANGUAGES CXX)

if(NOT EMSCRIPTEN)
  message(FATAL_ERROR "wasm/ is built with emscripten: run scripts/build-wasm.sh "
                      "(emcmake cmake -S wasm -B build-wasm)")
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(COVGAME_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/..)
# Header-only dependencies from the Debian packages. /usr/include itself
# cannot be on the include path (its C library headers would shadow
# emscripten's), so the build directory gets a folder of links to the
# dependency trees only.
set(COVGAME_WASM_DEPS ${CMAKE_BINARY_DIR}/deps)
file(MAKE_DIRECTORY ${COVGAME_WASM_DEPS})
foreach(dependency boost toml++ nanoflann.hpp)
  if(NOT EXISTS /usr/include/${dependency})
    message(FATAL_ERROR "/usr/include/${dependency} not found: run scripts/setup.sh "
                        "(libboost-dev, libtomlplusplus-dev, libnanoflann-dev)")
  endif()
  file(CREATE_LINK /usr/include/${dependency} ${COVGAME_WASM_DEPS}/${dependency} SYMBOLIC)
endforeach()
if(NOT EXISTS /usr/include/eigen3/Eigen)
  message(FATAL_ERROR "/usr/include/eigen3 not found: run scripts/setup.sh (libeigen3-dev)")
endif()

# What the bindings reach: the game, the dynamics, the equilibrium and
# stability analysis, the scenario reader and writer (not render/,
# experiments/, the output directories or the periodic-orbit solvers).
set(COVGAME_WASM_LIBRARY_SOURCES
  common/threads.cc
  geometry/convex_polygon.cc geometry/clipped_voronoi.cc
  integrals/gaussian_moments.cc integrals/interval_moments.cc integrals/anisotropic_gaussian.cc
  integrals/moments_about_point.cc
  game/game.cc game/derivatives.cc game/reduced_game.cc game/importance.cc
  dynamics/autonomous_system.cc dynamics/cycle_detection.cc
  dynamics/ode_integrator.cc dynamics/dde_integrator.cc dynamics/simulation.cc
  analysis/equilibrium.cc analysis/stability.cc analysis/pipeline.cc
  io/scenario.cc io/scenario_writer.cc io/random_team.cc
  internal/csv.cc internal/kd_tree.cc
  internal/parallel_for.cc internal/progress_line.cc internal/vector_math.cc)
list(TRANSFORM COVGAME_WASM_LIBRARY_SOURCES PREPEND ${COVGAME_ROOT}/src/)

# number_format_wasm.cc replaces src/internal/number_format.cc, which needs
# the floating-point std::to_chars that emscripten's libc++ lacks.
add_executable(covgame_wasm ${COVGAME_WASM_LIBRARY_SOURCES} number_format_wasm.cc covgame_wasm.cc)
set_target_properties(covgame_wasm PROPERTIES OUTPUT_NAME covgame SUFFIX .js
                      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_compile_features(covgame_wasm PRIVATE cxx_std_20)
target_include_directories(covgame_wasm PRIVATE ${COVGAME_ROOT}/include ${COVGAME_ROOT}/src)
target_include_directories(covgame_wasm SYSTEM PRIVATE /usr/include/eigen3 ${COVGAME_WASM_DEPS})
# As the native library (CMakeLists.txt): Boost.Math in double, not long
# double, so that both builds run the same arithmetic (wasm's long double
# is a software binary128).
target_compile_definitions(covgame_wasm PRIVATE BOOST_MATH_PROMOTE_DOUBLE_POLICY=false)
# -fexceptions: the library reports bad input by exceptions, which the
# bindings turn into JavaScript errors.
target_compile_options(covgame_wasm PRIVATE -fexceptions -Wall -Wextra -Wshadow)
target_link_options(covgame_wasm PRIVATE
  -fexceptions -lembind
  -sMODULARIZE=1 -sEXPORT_NAME=createCovgame
  # One file: the .wasm is embedded (base64), so the page works from file://
  # and node needs no fetch of a separate file.
  -sSINGLE_FILE=1
  -sENVIRONMENT=web,worker,node
  -sALLOW_MEMORY_GROWTH=1
  -sINITIAL_MEMORY=33554432)
