find_package(GTest REQUIRED)
include(GoogleTest)

# The settings every module test shares; one precompiled header serves them
# all, so they must agree on every flag.
function(covgame_test_settings target)
  target_link_libraries(${target} PRIVATE covgame::covgame GTest::gtest nlohmann_json::nlohmann_json)
  # Tests may include internal helpers (src/internal) to test them directly.
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${target} PRIVATE
    COVGAME_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    COVGAME_CLI_PATH="$<TARGET_FILE:covgame_cli>")
  covgame_warnings(${target})
endfunction()

# The headers most tests include, parsed once (about 5 s of each test's
# compile; COVGAME_PRECOMPILE_HEADERS in the top-level CMakeLists.txt).
if(COVGAME_PRECOMPILE_HEADERS)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/test_pch.cc "// Owner of the tests' precompiled header.\n")
  add_library(covgame_test_pch OBJECT ${CMAKE_CURRENT_BINARY_DIR}/test_pch.cc)
  covgame_test_settings(covgame_test_pch)
  target_precompile_headers(covgame_test_pch PRIVATE
    <algorithm> <cmath> <filesystem> <fstream> <sstream> <string> <vector>
    <gtest/gtest.h> <nlohmann/json.hpp> <Eigen/Core>
    <covgame/game/game.h> <covgame/io/scenario.h> <covgame/dynamics/simulation.h>)
endif()

# One line per module test: covgame_test(name file) builds tests/<group>/name.cc.
function(covgame_test name file)
  add_executable(${name} ${file})
  covgame_test_settings(${name})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
  if(COVGAME_PRECOMPILE_HEADERS)
    target_precompile_headers(${name} REUSE_FROM covgame_test_pch)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# Every tests/<group>/*_test.cc is a module test; tests/<group> mirrors src/<group>.
file(GLOB COVGAME_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*_test.cc)
foreach(test_file ${COVGAME_TESTS})
  get_filename_component(test_name ${test_file} NAME_WE)
  covgame_test(${test_name} ${test_file})
endforeach()

# The moment accuracy suites once more on the scalar path of the batched
# special functions (internal/vector_math.h), which the build uses where the
# CPU lacks AVX2: both paths must meet the same bounds (the tests above run
# the path chosen at start-up, the vector one where the CPU has it). The two
# suites whose time goes into their long-double reference rather than into
# the engine run on the default path only.
if(COVGAME_VECTOR_MATH)
  foreach(suite gaussian_moments_test beyond_edge_mass_test moments_about_point_test
                anisotropic_gaussian_test anisotropic_game_test)
    add_test(NAME ${suite}_scalar_math
             COMMAND ${suite}
                     --gtest_filter=-PolygonMoments.CentralMomentsMatchReference:SigmaRange/PolygonMomentsAccuracy.MatchesAdaptiveReference/0.001)
    set_tests_properties(${suite}_scalar_math PROPERTIES
      ENVIRONMENT COVGAME_SCALAR_MATH=1 TIMEOUT 600)
  endforeach()
endif()

# A 2-rank MPI sweep on localhost must write the same results.csv as the
# threaded sweep (tests/experiments/sweep_mpi_test.sh).
if(COVGAME_MPI)
  add_test(NAME sweep_mpi_matches_threads
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/experiments/sweep_mpi_test.sh
                   $<TARGET_FILE:covgame_cli> ${MPIEXEC_EXECUTABLE}
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/sweep_small.toml)
  set_tests_properties(sweep_mpi_matches_threads PROPERTIES TIMEOUT 600)
endif()

# The page written by `covgame view`, in a real headless Chromium driven by
# playwright-core (tests/browser; scripts/setup.sh installs both). Never
# skipped: without node the test fails and says what to install.
find_program(COVGAME_NODE node NO_CACHE)
if(COVGAME_NODE)
  add_test(NAME viewer_browser_test
           COMMAND ${COVGAME_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/viewer_test.mjs
                   --covgame $<TARGET_FILE:covgame_cli> --source-dir ${PROJECT_SOURCE_DIR})
else()
  add_test(NAME viewer_browser_test
           COMMAND sh -c "echo 'viewer_browser_test: FAIL: node not found; run scripts/setup.sh or apt-get install nodejs npm' >&2; exit 1")
endif()
set_tests_properties(viewer_browser_test PROPERTIES TIMEOUT 300)

# The browser playground (docs/playground): its WebAssembly engine against the
# CLI under node, and the page in headless Chromium (tests/browser). The
# fixture builds the engine (scripts/build-wasm.sh, incremental: a no-op when
# scripts/setup.sh has built it). Skipped, with a message, only where
# emscripten is not installed; the native build never needs it.
find_program(COVGAME_EMXX em++ NO_CACHE)
if(COVGAME_NODE AND COVGAME_EMXX)
  add_test(NAME playground_wasm_build
           COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/build-wasm.sh)
  set_tests_properties(playground_wasm_build PROPERTIES TIMEOUT 900
                       FIXTURES_SETUP playground_wasm RUN_SERIAL ON)
  add_test(NAME playground_engine_test
           COMMAND ${COVGAME_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/playground_engine_test.mjs
                   --covgame $<TARGET_FILE:covgame_cli> --source-dir ${PROJECT_SOURCE_DIR})
  add_test(NAME playground_browser_test
           COMMAND ${COVGAME_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/playground_test.mjs
                   --covgame $<TARGET_FILE:covgame_cli> --source-dir ${PROJECT_SOURCE_DIR})
  set_tests_properties(playground_engine_test playground_browser_test PROPERTIES
                       TIMEOUT 300 FIXTURES_REQUIRED playground_wasm)
else()
  foreach(name playground_engine_test playground_browser_test)
    add_test(NAME ${name}
             COMMAND sh -c "echo '${name}: SKIPPED: emscripten (em++) or node not found; run scripts/setup.sh or apt-get install emscripten nodejs'; exit 77")
    set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
  endforeach()
endif()

# Every C++ file follows .clang-format (Google style, see the file).
find_program(COVGAME_CLANG_FORMAT clang-format NO_CACHE)
if(COVGAME_CLANG_FORMAT)
  add_test(NAME clang_format_check
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_format.sh ${COVGAME_CLANG_FORMAT}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
else()
  add_test(NAME clang_format_check
           COMMAND sh -c "echo 'clang_format_check: FAIL: clang-format not found; run scripts/setup.sh or apt-get install clang-format' >&2; exit 1")
endif()

# covgame from another CMake project: find_package against a staged install,
# and add_subdirectory (tests/package/package_test.sh).
add_test(NAME cmake_package_consumer
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/package_test.sh
                 ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(cmake_package_consumer PROPERTIES TIMEOUT 600)

# The Python package (python/tests, pytest) against the CLI in the same build.
if(COVGAME_PYTHON)
  add_test(NAME python_package_tests
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${PROJECT_SOURCE_DIR}/python/tests)
  set_tests_properties(python_package_tests PROPERTIES TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;COVGAME_CLI=$<TARGET_FILE:covgame_cli>")
endif()

# The tour notebook, executed headless (Debian jupyter-nbconvert and
# python3-ipykernel); any cell error fails the test. The executed copy is
# written into the build tree, so the committed notebook carries no outputs.
find_program(COVGAME_NBCONVERT jupyter-nbconvert NO_CACHE)
if(COVGAME_PYTHON AND COVGAME_NBCONVERT)
  add_test(NAME python_tour_notebook
           COMMAND ${COVGAME_NBCONVERT} --to notebook --execute
                   --ExecutePreprocessor.timeout=600
                   --output-dir ${PROJECT_BINARY_DIR}/notebooks
                   ${PROJECT_SOURCE_DIR}/examples/python/tour.ipynb
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # /usr/bin first: the kernel spec runs `python3`, which must be the
  # interpreter the module was built for.
  set_tests_properties(python_tour_notebook PROPERTIES TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;MPLBACKEND=Agg;PATH=/usr/bin:/bin")
endif()
