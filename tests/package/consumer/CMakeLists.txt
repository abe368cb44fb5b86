# A project that uses covgame as an installed CMake package.
cmake_minimum_required(VERSION 3.25)
project(covgame_consumer LANGUAGES CXX)
find_package(covgame 0.1 REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE covgame::covgame)
