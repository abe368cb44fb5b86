# libFuzzer targets (docs/architecture.md, "Testing"): each fuzz_<name>.cc
# defines LLVMFuzzerTestOneInput, checks the invariants of what it calls and
# aborts on a violation. Built with clang only, with ASan + UBSan; the seed
# corpus of each target is corpus/<name>/. Run with scripts/fuzz.sh.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "COVGAME_BUILD_FUZZERS needs clang's libFuzzer; configure with "
                      "-DCMAKE_CXX_COMPILER=clang++-14 (scripts/fuzz.sh does)")
endif()

add_custom_target(fuzzers)
file(GLOB COVGAME_FUZZERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cc)
foreach(fuzzer_file ${COVGAME_FUZZERS})
  get_filename_component(name ${fuzzer_file} NAME_WE)
  add_executable(${name} ${fuzzer_file})
  target_link_libraries(${name} PRIVATE covgame::covgame tomlplusplus::tomlplusplus)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  covgame_warnings(${name})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  # In the top-level build tree, so that scripts/fuzz.sh finds them also when
  # covgame is a subproject (the sanitizer job builds it that way).
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(fuzzers ${name})
endforeach()
