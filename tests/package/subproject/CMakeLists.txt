# A project that adds covgame with add_subdirectory (COVGAME_SOURCE_DIR).
cmake_minimum_required(VERSION 3.25)
project(covgame_subproject LANGUAGES CXX)
add_subdirectory(${COVGAME_SOURCE_DIR} covgame)
add_executable(consumer ${CMAKE_CURRENT_LIST_DIR}/../consumer/main.cc)
target_link_libraries(consumer PRIVATE covgame::covgame)
