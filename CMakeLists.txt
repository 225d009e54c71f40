cmake_minimum_required(VERSION 3.25)
project(circumplex VERSION 0.1.0 LANGUAGES CXX)

# C++17: Debian's abseil and gRPC are built for it (see TOOLCHAIN notes).
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(CIRCUMPLEX_BUILD_TESTS "Build the test suite" ON)
option(CIRCUMPLEX_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(CIRCUMPLEX_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
set(CIRCUMPLEX_SANITIZE "" CACHE STRING "Sanitizers, e.g. address,undefined or thread")

add_compile_options(-Wall -Wextra)

# How much debug information the RelWithDebInfo and Debug builds carry.
# "lines" (-g1, the default): file and line in stack traces, sanitizer
# reports and profiles, no variables or types, which is what CI and
# benchmarks need; it compiles rules.cc in 8.9 s against 15.1 s with -g
# (gcc 12) and shrinks what the linker writes for every test binary. "full"
# (-g) for a debugger, "none" (-g0).
set(CIRCUMPLEX_DEBUG_INFO "lines" CACHE STRING "Debug information: lines (-g1), full (-g) or none")
set_property(CACHE CIRCUMPLEX_DEBUG_INFO PROPERTY STRINGS lines full none)
if(CIRCUMPLEX_DEBUG_INFO STREQUAL "lines")
  set(circumplex_debug_flag "-g1")
elseif(CIRCUMPLEX_DEBUG_INFO STREQUAL "full")
  set(circumplex_debug_flag "-g")
elseif(CIRCUMPLEX_DEBUG_INFO STREQUAL "none")
  set(circumplex_debug_flag "-g0")
else()
  message(FATAL_ERROR "CIRCUMPLEX_DEBUG_INFO must be lines, full or none, got '${CIRCUMPLEX_DEBUG_INFO}'")
endif()
foreach(config RELWITHDEBINFO DEBUG)
  string(REGEX REPLACE "(^| )-g( |$)" "\\1${circumplex_debug_flag}\\2" CMAKE_CXX_FLAGS_${config}
         "${CMAKE_CXX_FLAGS_${config}}")
endforeach()

# The linker. lld by default when the compiler can use it: each test binary
# carries static engine libraries and their debug information, which GNU ld
# took 4.7 s to write for server_analyze_test against lld's 0.8 s (with -g),
# and CI links about 90 such binaries per build tree. Empty: the
# compiler's default linker.
set(CIRCUMPLEX_LINKER "lld" CACHE STRING "Linker for -fuse-ld= (lld, gold, bfd; empty: the default)")
if(CIRCUMPLEX_LINKER)
  include(CheckLinkerFlag)
  check_linker_flag(CXX "-fuse-ld=${CIRCUMPLEX_LINKER}" CIRCUMPLEX_LINKER_${CIRCUMPLEX_LINKER}_WORKS)
  if(CIRCUMPLEX_LINKER_${CIRCUMPLEX_LINKER}_WORKS)
    add_link_options("-fuse-ld=${CIRCUMPLEX_LINKER}")
  else()
    message(STATUS "circumplex: -fuse-ld=${CIRCUMPLEX_LINKER} does not work here; the default linker links")
  endif()
endif()
if(CIRCUMPLEX_SANITIZE)
  add_compile_options(-fsanitize=${CIRCUMPLEX_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${CIRCUMPLEX_SANITIZE})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(Protobuf REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Where tests and tools look for ../shared/data unless CIRCUMPLEX_DATA_DIR says.
set(CIRCUMPLEX_DEFAULT_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data")

# What --version prints (cmake/build_info.h.in): the version above and the
# checkout's commit when configured ("unknown" outside a git checkout).
execute_process(COMMAND git rev-parse --short=12 HEAD
                WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
                OUTPUT_VARIABLE CIRCUMPLEX_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET RESULT_VARIABLE git_result)
if(NOT git_result EQUAL 0 OR CIRCUMPLEX_GIT_COMMIT STREQUAL "")
  set(CIRCUMPLEX_GIT_COMMIT "unknown")
endif()
configure_file(cmake/build_info.h.in "${PROJECT_BINARY_DIR}/generated/circumplex/build_info.h" @ONLY)
add_library(circumplex_build_info INTERFACE)
target_include_directories(circumplex_build_info INTERFACE "${PROJECT_BINARY_DIR}/generated")

add_subdirectory(proto)
add_subdirectory(engine)
add_subdirectory(wire)
add_subdirectory(server)
add_subdirectory(client)
if(CIRCUMPLEX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(clients/python)  # after enable_testing(): it registers its tests
add_subdirectory(clients/blender)  # after clients/python: its tests use the client
if(CIRCUMPLEX_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(CIRCUMPLEX_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
