find_package(benchmark REQUIRED)
file(GLOB COVGAME_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(bench_file ${COVGAME_BENCHES})
  get_filename_component(bench_name ${bench_file} NAME_WE)
  add_executable(${bench_name} ${bench_file})
  target_link_libraries(${bench_name} PRIVATE covgame::covgame benchmark::benchmark)
  target_compile_definitions(${bench_name} PRIVATE COVGAME_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

# Instruction counts per evaluation (bench/callgrind.sh): a plain driver, no
# Google Benchmark loop, so that callgrind sees exactly K evaluations.
add_executable(eval_driver eval_driver.cc)
target_link_libraries(eval_driver PRIVATE covgame::covgame)
