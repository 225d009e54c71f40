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
)
target_link_libraries(circumplex-offline PRIVATE circumplex_motion circumplex_model CLI11::CLI11
                      nlohmann_json::nlohmann_json)
