find_package(GTest REQUIRED)
include(GoogleTest)

add_library(circumplex_test_support
  support/child_process.cc
  support/run_command.cc
  support/test_data.cc
)
target_include_directories(circumplex_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(circumplex_test_support PRIVATE
  CIRCUMPLEX_DEFAULT_DATA_DIR="${CIRCUMPLEX_DEFAULT_DATA_DIR}"
  CIRCUMPLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CIRCUMPLEX_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(circumplex_test_support PUBLIC circumplex_motion GTest::gtest Eigen3::Eigen)

# Tests that measure the machine (resident memory under load) run alone:
# ctest starts nothing beside them.
set(CIRCUMPLEX_SERIAL_TESTS soak_test)

# One test binary per test source, named after it (tests mirror the source
# layout: tests/engine/motion/bvh_reader_test.cc tests engine/motion/...).
function(circumplex_add_tests dir)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cc")
  foreach(src IN LISTS sources)
    get_filename_component(name "${src}" NAME_WE)
    add_executable(${name} "${src}")
    target_link_libraries(${name} PRIVATE circumplex_test_support ${ARG_LIBS} GTest::gtest_main)
    set(serial FALSE)
    if(name IN_LIST CIRCUMPLEX_SERIAL_TESTS)
      set(serial TRUE)
    endif()
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT 600 RUN_SERIAL ${serial})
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
find_package(ZLIB REQUIRED)  # the screenshot test's PNG decoding
foreach(src IN LISTS client_tests)
  get_filename_component(name "${src}" NAME_WE)
  add_dependencies(${name} circumplex-offline)
  # circumplex (the gRPC client) tests: the plot library, the engine to
  # compare against, and the binaries they run.
  # circumplex-offline stylize is compared with the engine it runs.
  if(name MATCHES "^offline_stylize")
    target_link_libraries(${name} PRIVATE circumplex_synthesis circumplex_model)
  endif()
  if(name MATCHES "^(cli_|svg_)")
    target_link_libraries(${name} PRIVATE circumplex_plot circumplex_model ZLIB::ZLIB)
    if(name MATCHES "^cli_")
      target_link_libraries(${name} PRIVATE circumplex_synthesis)
      foreach(tool circumplex circumplex-server)
        if(TARGET ${tool})
          add_dependencies(${name} ${tool})
        endif()
      endforeach()
    endif()
  endif()
endforeach()
# --version runs all three binaries.
if(TARGET version_flag_test)
  foreach(tool circumplex circumplex-server)
    if(TARGET ${tool})
      add_dependencies(version_flag_test ${tool})
    endif()
  endforeach()
endif()
# The --model default (ChooseBundle) is also tested directly: that test
# links the source that has it.
if(TARGET offline_bundle_default_test)
  target_sources(offline_bundle_default_test PRIVATE
                 ${PROJECT_SOURCE_DIR}/client/offline/model_flags.cc
                 ${PROJECT_SOURCE_DIR}/client/offline/commands.cc)
  target_link_libraries(offline_bundle_default_test PRIVATE circumplex_model CLI11::CLI11
                        nlohmann_json::nlohmann_json circumplex_client_common)
endif()
# The preview page's Chromium test decodes its screenshots (png_image.h).
if(TARGET offline_preview_test)
  target_link_libraries(offline_preview_test PRIVATE ZLIB::ZLIB)
endif()
# "-" as a BVH path (client/common/bvh_stdio.h) and the stylize commands'
# curve and edit-region flags (client/common/*_flags.h), tested in-process.
foreach(name bvh_stdio_test curve_flags_test edit_region_flags_test)
  if(TARGET ${name})
    target_link_libraries(${name} PRIVATE circumplex_client_common)
  endif()
endforeach()
# The client's exit codes: the codes no test server sends on demand go
# through ReportRpcError itself, so the test links the source that has it.
if(TARGET cli_exit_codes_test)
  target_sources(cli_exit_codes_test PRIVATE ${PROJECT_SOURCE_DIR}/client/cli/connection.cc)
  target_link_libraries(cli_exit_codes_test PRIVATE circumplex_wire CLI11::CLI11)
endif()
# The wire library both ends share (clip codec, gRPC code names): no server.
if(TARGET circumplex_wire)
  circumplex_add_tests(wire LIBS circumplex_wire)
endif()
# The gRPC server: in-process tests link the server library; one test runs
# the built binary.
if(TARGET circumplex_server_lib)
  circumplex_add_tests(server LIBS circumplex_server_lib)
  if(TARGET server_binary_test)
    add_dependencies(server_binary_test circumplex-server)
  endif()
  # These run the server binary and the circumplex client.
  foreach(t server_lifecycle_test server_security_test)
    if(TARGET ${t})
      add_dependencies(${t} circumplex-server circumplex)
    endif()
  endforeach()
endif()

# Interop: a Node.js client nobody here wrote (@grpc/grpc-js with
# grpc-reflection-js, pinned in tests/interop/package-lock.json) discovers
# the service by reflection and calls it. The InteropSetup.npm_ci fixture runs
# `npm ci` into <build>/interop (skipping, saying so, without npm); the
# test skips visibly without node.
add_test(NAME InteropSetup.npm_ci
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/setup-node-modules
                 ${CMAKE_CURRENT_SOURCE_DIR}/interop ${PROJECT_BINARY_DIR}/interop interop)
set_tests_properties(InteropSetup.npm_ci PROPERTIES FIXTURES_SETUP interop_node_modules TIMEOUT 600)
add_executable(interop_reflection_test interop/interop_reflection_test.cc)
target_link_libraries(interop_reflection_test PRIVATE circumplex_test_support circumplex_model
                      GTest::gtest_main)
if(TARGET circumplex-server)
  add_dependencies(interop_reflection_test circumplex-server)
endif()
gtest_discover_tests(interop_reflection_test DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 600 FIXTURES_REQUIRED interop_node_modules)

# Deployment (tests/deploy). The topologies of deploy/ run natively (no
# Docker engine here): nginx balancing two servers, a soak with mixed load,
# a client killed mid-stream; they run the built binaries. The compose
# files, Kubernetes manifests and Dockerfile are checked by python3 scripts
# (exit 77: skipped, saying why).
if(TARGET circumplex-server AND TARGET circumplex)
  circumplex_add_tests(deploy LIBS circumplex_model circumplex_grpc_proto circumplex_wire)
  file(GLOB deploy_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/deploy/*_test.cc")
  foreach(src IN LISTS deploy_tests)
    get_filename_component(name "${src}" NAME_WE)
    add_dependencies(${name} circumplex-server circumplex)
  endforeach()
endif()
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  # The Dockerfile check also maps the binaries' shared libraries to the
  # runtime packages; sanitizer builds link runtimes no image ships.
  set(deploy_binaries "")
  if(NOT CIRCUMPLEX_SANITIZE AND TARGET circumplex-server AND TARGET circumplex)
    set(deploy_binaries $<TARGET_FILE:circumplex-server> $<TARGET_FILE:circumplex>)
  endif()
  foreach(check compose_config k8s_manifests dockerfile)
    set(extra "")
    if(check STREQUAL "dockerfile")
      set(extra ${deploy_binaries})
    endif()
    add_test(NAME DeployFiles.${check}
             COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/deploy/${check}_test.py
                     ${PROJECT_SOURCE_DIR} ${extra})
    set_tests_properties(DeployFiles.${check} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
  endforeach()
  # The image's HEALTHCHECK under the TLS overlay, against the real server.
  if(TARGET circumplex-server AND TARGET circumplex)
    add_test(NAME DeployFiles.healthcheck_tls
             COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/deploy/healthcheck_tls_test.py
                     ${PROJECT_SOURCE_DIR} $<TARGET_FILE:circumplex-server>
                     $<TARGET_FILE:circumplex>)
    set_tests_properties(DeployFiles.healthcheck_tls PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
  endif()
endif()
