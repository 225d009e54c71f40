// `circumplex health [--service NAME]`: grpc.health.v1 Check. Prints the
// status (SERVING, NOT_SERVING while the bundle loads, ...) and exits 0 only
// for SERVING, so scripts can wait on it.
#include <cstdio>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "client/cli/commands.h"
#include "client/cli/rpc_calls.h"

namespace circumplex::cli {
namespace {

constexpr double kDefaultDeadlineS = 5.0;

int RunHealth(const std::string& service, const ConnectionFlags& connection) {
  auto channel = MakeChannel(connection);
  grpc::ClientContext context;
  const double deadline_s = DeadlineSeconds(connection, kDefaultDeadlineS);
  SetDeadline(&context, deadline_s);
  bool serving = false;
  std::string name;
  const grpc::Status status = CallHealthCheck(channel, &context, service, &serving, &name);
  if (!status.ok()) {
    return ReportRpcError("grpc.health.v1.Health/Check", status, channel.get(), connection,
                          deadline_s);
  }
  if (connection.json) {
    nlohmann::ordered_json j;
    j["service"] = service;
    j["status"] = name;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%s %s\n", service.empty() ? "(server)" : service.c_str(), name.c_str());
  }
  return serving ? kExitOk : kExitFailure;
}

}  // namespace

void AddHealthCommand(CLI::App& app, const ConnectionFlags& connection) {
  auto service = std::make_shared<std::string>("circumplex.v1.StylizerService");
  CLI::App* cmd =
      app.add_subcommand("health", "Is the server serving? (grpc.health.v1; exit 0 when SERVING)");
  cmd->add_option("--service", *service, "Service to ask about (\"\": the whole server)")
      ->capture_default_str();
  SetCommandHelpFooter(cmd, "health --server localhost:50051 --deadline 2");
  cmd->callback([service, &connection]() { SetExitCode(RunHealth(*service, connection)); });
}

}  // namespace circumplex::cli
