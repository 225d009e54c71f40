# libFuzzer targets. Convention: fuzz/<name>_fuzzer.cc becomes the target
# <name>_fuzzer, seeded from fuzz/corpus/<name>/ (or fuzz/corpus/<name up to
# its first "_">/, so bvh_reader uses corpus/bvh/); scripts/fuzz-smoke builds
# and runs every one of them. A fuzzer that needs more than circumplex_motion
# sets CIRCUMPLEX_FUZZER_LIBS_<name>_fuzzer before the loop below.
#
# Configure a separate tree with clang and the sanitizers, and build only the
# fuzz targets there:
#   CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -DCIRCUMPLEX_BUILD_FUZZ=ON \
#       -DCIRCUMPLEX_SANITIZE=address,undefined
#   cmake --build build-fuzz --target circumplex_fuzzers
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CIRCUMPLEX_BUILD_FUZZ needs clang for libFuzzer "
                      "(configure with CXX=clang++-14)")
endif()

# The engine libraries get coverage instrumentation too: without it libFuzzer
# would only see the fuzzer's own branches, not the parser's. (The sanitizers
# themselves come from CIRCUMPLEX_SANITIZE, for the whole tree.)
foreach(lib circumplex_common circumplex_motion circumplex_features circumplex_model
            circumplex_synthesis circumplex_wire circumplex_server_lib)
  if(TARGET ${lib})
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endforeach()

set(CIRCUMPLEX_FUZZER_LIBS_bvh_reader_fuzzer circumplex_motion)
set(CIRCUMPLEX_FUZZER_LIBS_bundle_loader_fuzzer circumplex_model)
# The server's validation of untrusted request messages (server/request_stream.h,
# over wire/clip_codec.h; the server library brings circumplex_wire).
set(CIRCUMPLEX_FUZZER_LIBS_request_validation_fuzzer circumplex_server_lib)

add_custom_target(circumplex_fuzzers)
file(GLOB fuzzer_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_fuzzer.cc")
foreach(src IN LISTS fuzzer_sources)
  get_filename_component(name "${src}" NAME_WE)
  add_executable(${name} "${src}")
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  if(DEFINED CIRCUMPLEX_FUZZER_LIBS_${name})
    target_link_libraries(${name} PRIVATE ${CIRCUMPLEX_FUZZER_LIBS_${name}})
  else()
    target_link_libraries(${name} PRIVATE circumplex_motion)
  endif()
  add_dependencies(circumplex_fuzzers ${name})
endforeach()
