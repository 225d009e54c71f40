# circumplex-server: the gRPC front door. The code is a library
# (circumplex_server_lib) so tests run the real service in-process; the
# binary is main.cc on top of it. Only this folder sees gRPC.
find_package(gRPC CONFIG REQUIRED)
find_package(spdlog REQUIRED)

add_library(circumplex_server_lib
  analyze_reactor.cc
  call_env.cc
  circumplex_service.cc
  convert.cc
  request_log.cc
  server.cc
  status.cc
  stylize_reactor.cc
  work_pool.cc
)
target_include_directories(circumplex_server_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(circumplex_server_lib PRIVATE
  CIRCUMPLEX_VERSION="${PROJECT_VERSION}")
target_link_libraries(circumplex_server_lib PUBLIC
  circumplex_grpc_proto
  circumplex_synthesis
  circumplex_model
  circumplex_motion
  gRPC::grpc++
  gRPC::grpc++_reflection
  spdlog::spdlog
  nlohmann_json::nlohmann_json
  Threads::Threads)

add_executable(circumplex-server main.cc)
target_link_libraries(circumplex-server PRIVATE circumplex_server_lib CLI11::CLI11)
