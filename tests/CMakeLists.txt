find_package(GTest REQUIRED)
include(GoogleTest)

# One line per module test: covgame_test(name) builds tests/name.cc.
function(covgame_test name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE covgame::covgame GTest::gtest GTest::gtest_main
                        nlohmann_json::nlohmann_json)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    COVGAME_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    COVGAME_CLI_PATH="$<TARGET_FILE:covgame_cli>")
  covgame_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# Every tests/*_test.cc is a module test.
file(GLOB COVGAME_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(test_file ${COVGAME_TESTS})
  get_filename_component(test_name ${test_file} NAME_WE)
  covgame_test(${test_name})
endforeach()
