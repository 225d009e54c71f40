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
