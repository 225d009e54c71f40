# circumplex-server: the gRPC front door. The code is a library
# (circumplex_server_lib) so tests run the real service in-process; the
# binary is main.cc on top of it. The clip codec and the gRPC code names
# are circumplex_wire's (wire/), shared with the client.
find_package(gRPC CONFIG REQUIRED)
find_package(spdlog REQUIRED)
# cpp-httplib (Debian's libcpp-httplib-dev) serves /metrics. Its header is
# the split build's: the compile definitions must match the library's, so
# they come from its pkg-config file.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(circumplex_server_lib
  analyze_reactor.cc
  bearer_auth.cc
  bundle_watcher.cc
  call_env.cc
  circumplex_service.cc
  idle_memory_trimmer.cc
  idle_watchdog.cc
  inflight_budget.cc
  metrics.cc
  metrics_http.cc
  request_id.cc
  request_log.cc
  request_stream.cc
  server.cc
  status.cc
  stylize_reactor.cc
  tls_credentials.cc
  work_pool.cc
)
target_include_directories(circumplex_server_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(circumplex_server_lib PRIVATE
  CIRCUMPLEX_VERSION="${PROJECT_VERSION}")
target_link_libraries(circumplex_server_lib PUBLIC
  circumplex_wire
  circumplex_grpc_proto
  circumplex_synthesis
  circumplex_model
  circumplex_motion
  gRPC::grpc++
  gRPC::grpc++_reflection
  spdlog::spdlog
  nlohmann_json::nlohmann_json
  Threads::Threads
  PRIVATE PkgConfig::HTTPLIB)

add_executable(circumplex-server main.cc)
target_link_libraries(circumplex-server PRIVATE circumplex_server_lib CLI11::CLI11
                      circumplex_build_info)
