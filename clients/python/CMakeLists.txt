# The Python client (circumplex_client): its gRPC and Protobuf modules are
# generated here at build time, into the build tree (gen/), so they always
# match proto/ and the source tree holds no generated code. Users put
# BUILD/clients/python/gen and clients/python on PYTHONPATH.

# The interpreter that has Debian's python3-grpcio and python3-protobuf:
# they live in /usr/lib/python3/dist-packages, which only /usr/bin/python3
# sees (a pyenv or venv python3 earlier on PATH does not).
find_program(CIRCUMPLEX_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(CIRCUMPLEX_PYTHON NAMES python3)
find_program(CIRCUMPLEX_GRPC_PYTHON_PLUGIN NAMES grpc_python_plugin)
if(NOT CIRCUMPLEX_GRPC_PYTHON_PLUGIN)
  message(STATUS "circumplex: no grpc_python_plugin (protobuf-compiler-grpc); no Python client stubs")
  return()
endif()

set(proto_dir "${PROJECT_SOURCE_DIR}/proto")
set(gen_dir "${CMAKE_CURRENT_BINARY_DIR}/gen")
set(messages circumplex/v1/stylizer.proto google/rpc/status.proto google/rpc/error_details.proto)
set(proto_files "")
foreach(proto IN LISTS messages)
  list(APPEND proto_files "${proto_dir}/${proto}")
endforeach()
set(stubs
  "${gen_dir}/circumplex/v1/stylizer_pb2.py"
  "${gen_dir}/circumplex/v1/stylizer_pb2_grpc.py"
  "${gen_dir}/google/rpc/status_pb2.py"
  "${gen_dir}/google/rpc/error_details_pb2.py")
# Messages for all three files; service stubs only for the one with a
# service (the google.rpc files would get empty *_pb2_grpc.py modules).
# The second -I finds google/protobuf/{any,duration}.proto.
add_custom_command(
  OUTPUT ${stubs}
  COMMAND "${CMAKE_COMMAND}" -E make_directory "${gen_dir}"
  COMMAND protobuf::protoc -I "${proto_dir}" -I "${Protobuf_INCLUDE_DIR}"
          "--python_out=${gen_dir}" ${messages}
  COMMAND protobuf::protoc -I "${proto_dir}" -I "${Protobuf_INCLUDE_DIR}"
          "--grpc_python_out=${gen_dir}"
          "--plugin=protoc-gen-grpc_python=${CIRCUMPLEX_GRPC_PYTHON_PLUGIN}"
          circumplex/v1/stylizer.proto
  WORKING_DIRECTORY "${proto_dir}"
  DEPENDS ${proto_files}
  COMMENT "Generating the Python client's gRPC stubs"
  VERBATIM)
add_custom_target(circumplex_python_stubs ALL DEPENDS ${stubs})

if(NOT CIRCUMPLEX_BUILD_TESTS)
  return()
endif()
execute_process(COMMAND "${CIRCUMPLEX_PYTHON}" -c "import grpc, google.protobuf"
                RESULT_VARIABLE python_result OUTPUT_QUIET ERROR_QUIET)
if(NOT python_result EQUAL 0)
  message(STATUS "circumplex: ${CIRCUMPLEX_PYTHON} lacks grpc or protobuf "
                 "(python3-grpcio, python3-protobuf: scripts/setup-deps); no Python client tests")
  return()
endif()

# One ctest test per module (tests/run.py runs it with unittest -v; exit 77,
# a skip, when every test in it skipped for want of data). They need the
# stubs and the server built: cmake --build BUILD --target circumplex-server
# circumplex_python_stubs. Bytecode caches go to the build tree, not beside
# the sources.
foreach(module local_test server_test data_test retry_test)
  add_test(NAME python_client_${module}
           COMMAND "${CIRCUMPLEX_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/tests/run.py" ${module})
  set_tests_properties(python_client_${module} PROPERTIES
    ENVIRONMENT "PYTHONPATH=${gen_dir}:${CMAKE_CURRENT_SOURCE_DIR};PYTHONPYCACHEPREFIX=${CMAKE_CURRENT_BINARY_DIR}/pycache;CIRCUMPLEX_SERVER_BINARY=$<TARGET_FILE:circumplex-server>;CIRCUMPLEX_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    SKIP_RETURN_CODE 77
    TIMEOUT 600)
endforeach()
