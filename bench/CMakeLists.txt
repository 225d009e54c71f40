# Google Benchmark programs, one per source. They are not tests: they never
# fail the build on a slow machine. Run them from a Release build:
#   cmake -B build-release -DCMAKE_BUILD_TYPE=Release && cmake --build build-release
#   build-release/bench/fk_bench
find_package(benchmark REQUIRED)
file(GLOB bench_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc")
foreach(src IN LISTS bench_sources)
  get_filename_component(name "${src}" NAME_WE)
  add_executable(${name} "${src}")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    CIRCUMPLEX_DEFAULT_DATA_DIR="${CIRCUMPLEX_DEFAULT_DATA_DIR}"
    CIRCUMPLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE circumplex_motion benchmark::benchmark)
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
