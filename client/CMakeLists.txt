# circumplex_client_common: what both command-line tools share beyond the
# engine: "-" as a BVH path (stdin/stdout, common/bvh_stdio.h), the --help
# footers (common/help_footer.h), --json of proto messages
# (common/proto_json.h) and the stylize commands' --curve and
# --range/--blend/--parts flags (common/curve_flags.h,
# common/edit_region_flags.h); the exit codes are a header
# (common/exit_codes.h).
add_library(circumplex_client_common
  common/bvh_stdio.cc
  common/curve_flags.cc
  common/edit_region_flags.cc
  common/help_footer.cc
  common/proto_json.cc
)
target_include_directories(circumplex_client_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(circumplex_client_common PUBLIC circumplex_motion circumplex_model
                      circumplex_synthesis CLI11::CLI11 protobuf::libprotobuf)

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
  offline/preview_command.cc
)
# circumplex_wire: analyze/stylize --json print the proto messages the
# server replies with, filled by the same conversions (wire/clip_codec.h).
target_link_libraries(circumplex-offline PRIVATE circumplex_client_common circumplex_wire
                      circumplex_motion circumplex_model circumplex_preview CLI11::CLI11
                      nlohmann_json::nlohmann_json circumplex_synthesis circumplex_build_info)
# Where commands that take --model look when it is not given and
# CIRCUMPLEX_BUNDLE is not set (client/offline/model_flags.h): the checkout
# this binary is built from, then the share folder of the install prefix.
# Nothing installs the bundle there yet (the project has no install rules).
include(GNUInstallDirs)
target_compile_definitions(circumplex-offline PRIVATE
  CIRCUMPLEX_SOURCE_BUNDLE="${PROJECT_SOURCE_DIR}/models/default.bundle"
  CIRCUMPLEX_INSTALLED_BUNDLE="${CMAKE_INSTALL_FULL_DATADIR}/circumplex/default.bundle")

# circumplex_preview: the preview page of `circumplex-offline preview` and
# `circumplex stylize --preview` (client/preview/preview_writer.h, README.md):
# the page's data from what each command has, filled into page.html with
# preview.js and three.js (pinned in preview/package-lock.json) bundled in by
# esbuild, embedded as a generated source that belongs to this library. npm
# ci installs them into the build tree at build time
# (scripts/setup-node-modules), so building needs npm, node and the npm
# registry; viewing the page needs no network. Without npm or node, or with
# CIRCUMPLEX_PREVIEW_PAGE=OFF, both commands are still there and say they
# were built without the page.
add_library(circumplex_preview preview/preview_writer.cc)
target_include_directories(circumplex_preview PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(circumplex_preview PUBLIC circumplex_model circumplex_motion
                      PRIVATE circumplex_client_common nlohmann_json::nlohmann_json)
option(CIRCUMPLEX_PREVIEW_PAGE "Bundle three.js into the preview page (needs npm)" ON)
find_program(CIRCUMPLEX_NPM npm)
find_program(CIRCUMPLEX_NODE node)
if(CIRCUMPLEX_PREVIEW_PAGE AND CIRCUMPLEX_NPM AND CIRCUMPLEX_NODE)
  set(preview_src "${CMAKE_CURRENT_SOURCE_DIR}/preview")
  set(preview_out "${CMAKE_CURRENT_BINARY_DIR}/preview")
  add_custom_command(
    OUTPUT "${preview_out}/preview_page.cc"
    COMMAND "${PROJECT_SOURCE_DIR}/scripts/setup-node-modules" "${preview_src}" "${preview_out}" preview
    # Beside its node_modules, so esbuild resolves 'three' there.
    COMMAND ${CMAKE_COMMAND} -E copy "${preview_src}/preview.js" "${preview_out}/preview.js"
    COMMAND "${preview_out}/node_modules/.bin/esbuild" "${preview_out}/preview.js" --bundle --minify
            --format=iife --target=es2020 --legal-comments=none --log-level=warning
            "--outfile=${preview_out}/bundle.js"
    COMMAND "${CIRCUMPLEX_NODE}" "${preview_src}/embed.mjs" "${preview_src}/page.html"
            "${preview_out}/bundle.js" "${preview_out}/node_modules/three" "${preview_out}/preview_page.cc"
    DEPENDS "${preview_src}/package.json" "${preview_src}/package-lock.json" "${preview_src}/preview.js"
            "${preview_src}/page.html" "${preview_src}/embed.mjs"
    COMMENT "Bundling three.js into the preview page"
    VERBATIM)
  target_sources(circumplex_preview PRIVATE "${preview_out}/preview_page.cc")
  target_compile_definitions(circumplex_preview PRIVATE CIRCUMPLEX_HAVE_PREVIEW_PAGE=1)
else()
  message(STATUS "circumplex: the preview page is not built in (npm: "
                 "${CIRCUMPLEX_NPM}, node: ${CIRCUMPLEX_NODE}, CIRCUMPLEX_PREVIEW_PAGE: "
                 "${CIRCUMPLEX_PREVIEW_PAGE})")
endif()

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
  cli/stylize_preview.cc
  cli/analyze_command.cc
  cli/stylize_command.cc
  cli/info_command.cc
  cli/health_command.cc
  cli/bench_command.cc
  cli/batch.cc
)
target_link_libraries(circumplex PRIVATE circumplex_client_common circumplex_wire circumplex_plot
                      circumplex_preview circumplex_grpc_proto CLI11::CLI11 nlohmann_json::nlohmann_json
                      Threads::Threads circumplex_build_info)
