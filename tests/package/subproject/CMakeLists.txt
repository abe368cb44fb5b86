# A project that adds covgame with add_subdirectory (COVGAME_SOURCE_DIR).
# tests/package/package_test.sh configures it with the defaults and checks
# that covgame's tests and benchmarks stay out; scripts/sanitize.sh builds
# the sanitizer job through it (-DCOVGAME_BUILD_TESTS=ON), so that this
# consumer is built and run there, beside covgame's own tests.
cmake_minimum_required(VERSION 3.25)
project(covgame_subproject LANGUAGES CXX)
enable_testing()
add_subdirectory(${COVGAME_SOURCE_DIR} covgame)
add_executable(consumer ${CMAKE_CURRENT_LIST_DIR}/../consumer/main.cc)
target_link_libraries(consumer PRIVATE covgame::covgame)
add_test(NAME add_subdirectory_consumer COMMAND consumer)
