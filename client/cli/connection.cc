#include "client/cli/connection.h"

#include <cmath>
#include <cstdio>

#include <google/protobuf/util/json_util.h>

#include "client/cli/commands.h"

namespace circumplex::cli {
namespace {

// One line, whatever the server put in the message.
std::string OneLine(std::string s) {
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return s;
}

std::string Seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", s);
  return buf;
}

}  // namespace

void AddConnectionFlags(CLI::App& app, ConnectionFlags* flags) {
  app.add_option("--server", flags->server, "Server address host:port")
      ->envname("CIRCUMPLEX_SERVER")
      ->capture_default_str();
  app.add_option("--deadline", flags->deadline_s,
                 "Seconds a call may take (0: the command's default)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--json", flags->json, "Print the server's reply as JSON");
}

std::shared_ptr<grpc::Channel> MakeChannel(const ConnectionFlags& flags) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(kMaxReceiveMessageBytes);
  // Requests are split into batches well under the server's limit, but a
  // BVH-text header is one message: let the server be the one to refuse.
  args.SetMaxSendMessageSize(-1);
  return grpc::CreateCustomChannel(flags.server, grpc::InsecureChannelCredentials(), args);
}

double DeadlineSeconds(const ConnectionFlags& flags, double default_s) {
  return flags.deadline_s > 0 ? flags.deadline_s : default_s;
}

void SetDeadline(grpc::ClientContext* context, double deadline_s) {
  context->set_deadline(std::chrono::system_clock::now() +
                        std::chrono::microseconds(std::llround(deadline_s * 1e6)));
}

const char* GrpcCodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK: return "OK";
    case grpc::StatusCode::CANCELLED: return "CANCELLED";
    case grpc::StatusCode::UNKNOWN: return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT: return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED: return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND: return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS: return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED: return "PERMISSION_DENIED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED: return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION: return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED: return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE: return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED: return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL: return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE: return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS: return "DATA_LOSS";
    case grpc::StatusCode::UNAUTHENTICATED: return "UNAUTHENTICATED";
    default: return "UNKNOWN";
  }
}

int ReportRpcError(const std::string& rpc, const grpc::Status& status, grpc::Channel* channel,
                   const ConnectionFlags& flags, double deadline_s) {
  const std::string code = GrpcCodeName(status.error_code());
  const std::string message = OneLine(status.error_message());
  const bool connected =
      channel != nullptr && channel->GetState(false) == GRPC_CHANNEL_READY;
  int exit_code = kExitRefused;
  std::string line;
  switch (status.error_code()) {
    case grpc::StatusCode::UNAVAILABLE:
      exit_code = kExitUnreachable;
      line = connected ? rpc + ": the server is not ready (UNAVAILABLE: " + message + ")"
                       : "cannot reach the circumplex server at " + flags.server + " (" +
                             message + ")";
      break;
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      exit_code = kExitUnreachable;
      line = rpc + ": no answer within the " + Seconds(deadline_s) +
             " s deadline (DEADLINE_EXCEEDED" + (message.empty() ? "" : ": " + message) +
             "); raise --deadline";
      break;
    case grpc::StatusCode::INTERNAL:
    case grpc::StatusCode::UNKNOWN:
    case grpc::StatusCode::DATA_LOSS:
    case grpc::StatusCode::UNIMPLEMENTED:
      exit_code = kExitUnreachable;
      line = rpc + " failed (" + code + ": " + message + ")";
      break;
    default:
      line = "the server refused " + rpc + ": " + code + ": " + message;
  }
  std::fprintf(stderr, "error: %s\n", line.c_str());
  return exit_code;
}

int ReportLocalError(const Status& status) {
  std::fprintf(stderr, "error: %s\n", OneLine(status.message()).c_str());
  return status.code() == StatusCode::kInternal ? kExitUnreachable : kExitRefused;
}

std::string ToJson(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  std::string out;
  if (!google::protobuf::util::MessageToJsonString(message, &out, options).ok()) return "{}";
  return out;
}

}  // namespace circumplex::cli
