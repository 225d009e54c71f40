# Generated Protobuf code. protobuf_generate is called here, with IMPORT_DIRS
# set to this folder, so proto/circumplex/v1/x.proto is included as
# "circumplex/v1/x.pb.h" (see TOOLCHAIN notes).

# circumplex_proto: the model bundle's schema (Protobuf only, no gRPC). The
# gRPC service proto is added to this file separately.
add_library(circumplex_proto circumplex/v1/bundle.proto)
target_link_libraries(circumplex_proto PUBLIC protobuf::libprotobuf)
target_include_directories(circumplex_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET circumplex_proto LANGUAGE cpp
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
# Generated code is not ours to keep warning-free.
target_compile_options(circumplex_proto PRIVATE -Wno-unused-parameter)

# circumplex_rpc_status_proto: the google.rpc error details every failed
# call carries (google/rpc/*.proto, our wire-compatible subset): messages
# only, no service.
add_library(circumplex_rpc_status_proto google/rpc/status.proto google/rpc/error_details.proto)
target_link_libraries(circumplex_rpc_status_proto PUBLIC protobuf::libprotobuf)
target_include_directories(circumplex_rpc_status_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET circumplex_rpc_status_proto LANGUAGE cpp
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_compile_options(circumplex_rpc_status_proto PRIVATE -Wno-unused-parameter)

# circumplex_grpc_proto: the gRPC service (stylizer.proto), messages plus the
# grpc_cpp_plugin stubs, with the error details above. It imports nothing of
# bundle.proto, so the service and the model file can evolve separately;
# only server/ and clients link it.
find_package(gRPC CONFIG REQUIRED)
add_library(circumplex_grpc_proto circumplex/v1/stylizer.proto)
target_link_libraries(circumplex_grpc_proto PUBLIC protobuf::libprotobuf gRPC::grpc++
                                                   circumplex_rpc_status_proto)
target_include_directories(circumplex_grpc_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET circumplex_grpc_proto LANGUAGE cpp
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET circumplex_grpc_proto LANGUAGE grpc
                  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
                  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_compile_options(circumplex_grpc_proto PRIVATE -Wno-unused-parameter)
