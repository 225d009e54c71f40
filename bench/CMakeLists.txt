# Google Benchmark programs, one per source. They are not tests: they never
# fail the build on a slow machine. Run them from a Release build:
#   cmake -B build-release -DCMAKE_BUILD_TYPE=Release && cmake --build build-release
#   build-release/bench/fk_bench
find_package(benchmark REQUIRED)
# What several benchmarks share (bench/support): the data directory and
# tiled clips...
add_library(circumplex_bench_support STATIC support/bench_data.cc)
target_include_directories(circumplex_bench_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(circumplex_bench_support PRIVATE
  CIRCUMPLEX_DEFAULT_DATA_DIR="${CIRCUMPLEX_DEFAULT_DATA_DIR}")
target_link_libraries(circumplex_bench_support PUBLIC circumplex_motion)
# ...and the main() that tunes the allocator as the server and the CLIs do
# before running the benchmarks (for the benches that define no main).
add_library(circumplex_bench_main OBJECT support/bench_main.cc)
target_include_directories(circumplex_bench_main PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(circumplex_bench_main PUBLIC circumplex_common benchmark::benchmark)
set(CIRCUMPLEX_TUNED_MAIN_BENCHES analysis_bench memory_bench server_bench stylize_bench)
file(GLOB bench_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc")
foreach(src IN LISTS bench_sources)
  get_filename_component(name "${src}" NAME_WE)
  add_executable(${name} "${src}")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    CIRCUMPLEX_DEFAULT_DATA_DIR="${CIRCUMPLEX_DEFAULT_DATA_DIR}"
    CIRCUMPLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE circumplex_bench_support circumplex_motion
                        benchmark::benchmark)
  if(name IN_LIST CIRCUMPLEX_TUNED_MAIN_BENCHES)
    target_link_libraries(${name} PRIVATE circumplex_bench_main)
  endif()
  foreach(module features model synthesis)
    if(TARGET circumplex_${module})
      target_link_libraries(${name} PRIVATE circumplex_${module})
    endif()
  endforeach()
endforeach()
# server_bench drives the gRPC server in-process.
if(TARGET server_bench AND TARGET circumplex_server_lib)
  target_link_libraries(server_bench PRIVATE circumplex_server_lib)
endif()
