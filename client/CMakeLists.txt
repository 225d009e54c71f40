# circumplex_client_common: what both command-line tools share beyond the
# engine: "-" as a BVH path (stdin/stdout, common/bvh_stdio.h), the --help
# footers (common/help_footer.h) and --json of proto messages
# (common/proto_json.h); the exit codes are a header (common/exit_codes.h).
add_library(circumplex_client_common
  common/bvh_stdio.cc
  common/help_footer.cc
  common/proto_json.cc
)
target_include_directories(circumplex_client_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(circumplex_client_common PUBLIC circumplex_motion CLI11::CLI11
                      protobuf::libprotobuf)

# circumplex-offline: local inspect/train/evaluate/analyze/stylize.
add_executable(circumplex-offline
  offline/main.cc
  offline/commands.cc
  offline/inspect_command.cc
  offline/model_flags.cc
  offline/model_report.cc
  offline/train_command.cc
  offline/evaluate_command.cc
  offline/analyze_command.cc
  offline/model_info_command.cc
  offline/features_command.cc
  offline/stylize_command.cc
)
# circumplex_wire: analyze/stylize --json print the proto messages the
# server replies with, filled by the same conversions (wire/clip_codec.h).
target_link_libraries(circumplex-offline PRIVATE circumplex_client_common circumplex_wire
                      circumplex_motion circumplex_model CLI11::CLI11
                      nlohmann_json::nlohmann_json circumplex_synthesis circumplex_build_info)
# Where commands that take --model look when it is not given and
# CIRCUMPLEX_BUNDLE is not set (client/offline/model_flags.h): the checkout
# this binary is built from, then the share folder of the install prefix.
# Nothing installs the bundle there yet (the project has no install rules).
include(GNUInstallDirs)
target_compile_definitions(circumplex-offline PRIVATE
  CIRCUMPLEX_SOURCE_BUNDLE="${PROJECT_SOURCE_DIR}/models/default.bundle"
  CIRCUMPLEX_INSTALLED_BUNDLE="${CMAKE_INSTALL_FULL_DATADIR}/circumplex/default.bundle")

# circumplex_plot: the circumplex drawn as SVG (pure C++, no gRPC), used by
# `circumplex --plot` and unit-tested on its own.
add_library(circumplex_plot plot/svg_plot.cc)
target_include_directories(circumplex_plot PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(circumplex_plot PUBLIC circumplex_model)

# circumplex: the gRPC client (analyze, stylize, info, health, bench; analyze
# and stylize also run batches of files, cli/batch.h). The
# proto <-> engine conversion and the gRPC code names are the wire library
# both ends share (circumplex_wire: wire/clip_codec.h, wire/grpc_code_names.h),
# linked rather than repeated, so client and server encode clips the same
# way; the client does not link the server (no spdlog, httplib or metrics).
add_executable(circumplex
  cli/main.cc
  cli/connection.cc
  cli/clip_upload.cc
  cli/rpc_calls.cc
  cli/progress_bar.cc
  cli/plots.cc
  cli/analyze_command.cc
  cli/stylize_command.cc
  cli/info_command.cc
  cli/health_command.cc
  cli/bench_command.cc
  cli/batch.cc
)
target_link_libraries(circumplex PRIVATE circumplex_client_common circumplex_wire circumplex_plot
                      circumplex_grpc_proto CLI11::CLI11 nlohmann_json::nlohmann_json
                      Threads::Threads circumplex_build_info)
