cmake_minimum_required(VERSION 3.25)
project(covgame VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Adversarial area-coverage game toolkit")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(COVGAME_BUILD_TESTS "Build the GoogleTest suite" ON)
option(COVGAME_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(COVGAME_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)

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

function(covgame_warnings target)
  if(COVGAME_TOP_LEVEL)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wshadow)
  endif()
  if(COVGAME_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# ---- library: one .cc per concept in src/, public headers in include/covgame ----
file(GLOB COVGAME_LIB_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cc)
add_library(covgame ${COVGAME_LIB_SOURCES})
add_library(covgame::covgame ALIAS covgame)
target_compile_features(covgame PUBLIC cxx_std_20)
target_include_directories(covgame PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(covgame
  PUBLIC Eigen3::Eigen Boost::headers
  PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json nanoflann::nanoflann Threads::Threads)
covgame_warnings(covgame)

# ---- executable: thin CLI, one file per subcommand in src/cli ----
file(GLOB COVGAME_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/cli/*.cc)
add_executable(covgame_cli ${COVGAME_CLI_SOURCES})
set_target_properties(covgame_cli PROPERTIES OUTPUT_NAME covgame
                      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(covgame_cli PRIVATE covgame::covgame CLI11::CLI11
                      nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
covgame_warnings(covgame_cli)

if(COVGAME_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(COVGAME_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

include(GNUInstallDirs)
install(TARGETS covgame covgame_cli)
install(DIRECTORY include/covgame DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
