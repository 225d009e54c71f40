find_package(GTest REQUIRED)
include(GoogleTest)

add_library(circumplex_test_support
  support/run_command.cc
  support/test_data.cc
)
target_include_directories(circumplex_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(circumplex_test_support PRIVATE
  CIRCUMPLEX_DEFAULT_DATA_DIR="${CIRCUMPLEX_DEFAULT_DATA_DIR}"
  CIRCUMPLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CIRCUMPLEX_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(circumplex_test_support PUBLIC circumplex_motion GTest::gtest Eigen3::Eigen)

# One test binary per test source, named after it (tests mirror the source
# layout: tests/engine/motion/bvh_reader_test.cc tests engine/motion/...).
function(circumplex_add_tests dir)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cc")
  foreach(src IN LISTS sources)
    get_filename_component(name "${src}" NAME_WE)
    add_executable(${name} "${src}")
    target_link_libraries(${name} PRIVATE circumplex_test_support ${ARG_LIBS} GTest::gtest_main)
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT 600)
  endforeach()
endfunction()

circumplex_add_tests(engine/common LIBS circumplex_common)
circumplex_add_tests(engine/motion LIBS circumplex_motion)
foreach(module features model synthesis)
  if(TARGET circumplex_${module})
    circumplex_add_tests(engine/${module} LIBS circumplex_${module})
  endif()
endforeach()
# Tests of the command-line tools (they run the built binaries).
circumplex_add_tests(client LIBS circumplex_motion)
file(GLOB client_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/client/*_test.cc")
foreach(src IN LISTS client_tests)
  get_filename_component(name "${src}" NAME_WE)
  add_dependencies(${name} circumplex-offline)
endforeach()
