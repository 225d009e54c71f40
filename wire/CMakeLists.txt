# circumplex_wire: what both ends of the gRPC API share, so they encode and
# name things the same way: the proto <-> engine clip codec with every check
# of untrusted request fields (clip_codec.h, ClipReceiver), and the gRPC code
# names (grpc_code_names.h). The server library and the circumplex client
# link it; it carries no logging, metrics or HTTP (no spdlog, no httplib).
find_package(gRPC CONFIG REQUIRED)

add_library(circumplex_wire
  clip_codec.cc
  grpc_code_names.cc
)
target_include_directories(circumplex_wire PUBLIC ${PROJECT_SOURCE_DIR})
# grpc++: grpc_code_names.h takes grpc::StatusCode.
target_link_libraries(circumplex_wire PUBLIC
  circumplex_grpc_proto
  circumplex_synthesis
  circumplex_model
  circumplex_motion
  gRPC::grpc++)
