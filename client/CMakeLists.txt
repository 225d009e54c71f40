# circumplex-offline: local inspect/train/evaluate/analyze/stylize.
add_executable(circumplex-offline
  offline/main.cc
  offline/inspect_command.cc
)
target_link_libraries(circumplex-offline PRIVATE circumplex_motion CLI11::CLI11
                      nlohmann_json::nlohmann_json)
