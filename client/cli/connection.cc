#include "client/cli/connection.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include <grpcpp/support/client_interceptor.h>
#include <grpcpp/support/error_details.h>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"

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

// Adds the bearer token to every call's initial metadata.
class BearerTokenInterceptor final : public grpc::experimental::Interceptor {
 public:
  explicit BearerTokenInterceptor(const std::string* header) : header_(header) {}
  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(
            grpc::experimental::InterceptionHookPoints::PRE_SEND_INITIAL_METADATA)) {
      methods->GetSendInitialMetadata()->insert({"authorization", *header_});
    }
    methods->Proceed();
  }

 private:
  const std::string* header_;
};

class BearerTokenInterceptorFactory final
    : public grpc::experimental::ClientInterceptorFactoryInterface {
 public:
  explicit BearerTokenInterceptorFactory(std::string token) : header_("Bearer " + token) {}
  grpc::experimental::Interceptor* CreateClientInterceptor(
      grpc::experimental::ClientRpcInfo* /*info*/) override {
    return new BearerTokenInterceptor(&header_);
  }

 private:
  // Lives as long as the channel (which owns the factory).
  const std::string header_;
};

[[noreturn]] void ExitWithLocalError(const std::string& message) {
  std::fprintf(stderr, "error: %s\n", message.c_str());
  std::exit(kExitFailure);
}

std::string ReadFileOrExit(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ExitWithLocalError("cannot read " + what + " " + path);
  std::stringstream text;
  text << in.rdbuf();
  if (text.str().empty()) ExitWithLocalError(what + " " + path + " is empty");
  return text.str();
}

// The token from --token-file, else CIRCUMPLEX_TOKEN; empty: none.
std::string BearerToken(const ConnectionFlags& flags) {
  std::string token;
  if (!flags.token_file.empty()) {
    token = ReadFileOrExit(flags.token_file, "token file");
  } else if (const char* env = std::getenv("CIRCUMPLEX_TOKEN")) {
    token = env;
  }
  while (!token.empty() && (token.back() == '\n' || token.back() == '\r' || token.back() == ' ' ||
                            token.back() == '\t')) {
    token.pop_back();
  }
  return token;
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
  app.add_flag("--tls", flags->tls, "Connect with TLS (server verified against system roots)")
      ->envname("CIRCUMPLEX_TLS");
  app.add_option("--tls-ca", flags->tls_ca,
                 "PEM CA certificates to verify the server (implies --tls)")
      ->envname("CIRCUMPLEX_TLS_CA")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-cert", flags->tls_cert, "PEM client certificate, for mutual TLS")
      ->envname("CIRCUMPLEX_CLIENT_CERT")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-key", flags->tls_key, "PEM private key of --tls-cert")
      ->envname("CIRCUMPLEX_CLIENT_KEY")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-server-name", flags->tls_server_name,
                 "Name the server's certificate must carry, if not the --server host")
      ->envname("CIRCUMPLEX_TLS_SERVER_NAME");
  app.add_option("--token-file", flags->token_file,
                 "File with the bearer token to send (else env CIRCUMPLEX_TOKEN)")
      ->envname("CIRCUMPLEX_TOKEN_FILE")
      ->check(CLI::ExistingFile);
}

std::shared_ptr<grpc::Channel> MakeChannel(const ConnectionFlags& flags) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(kMaxReceiveMessageBytes);
  // Requests are split into batches well under the server's limit, but a
  // BVH-text header is one message: let the server be the one to refuse.
  args.SetMaxSendMessageSize(-1);
  return MakeChannel(flags, std::move(args));
}

std::shared_ptr<grpc::Channel> MakeChannel(const ConnectionFlags& flags,
                                           grpc::ChannelArguments args) {
  if (flags.tls_cert.empty() != flags.tls_key.empty()) {
    ExitWithLocalError("--tls-cert and --tls-key go together (a client certificate needs its key)");
  }
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (flags.UsesTls()) {
    grpc::SslCredentialsOptions ssl;
    if (!flags.tls_ca.empty()) ssl.pem_root_certs = ReadFileOrExit(flags.tls_ca, "TLS CA file");
    if (!flags.tls_cert.empty()) {
      ssl.pem_cert_chain = ReadFileOrExit(flags.tls_cert, "TLS certificate file");
      ssl.pem_private_key = ReadFileOrExit(flags.tls_key, "TLS key file");
    }
    credentials = grpc::SslCredentials(ssl);
    if (!flags.tls_server_name.empty()) args.SetSslTargetNameOverride(flags.tls_server_name);
  }
  const std::string token = BearerToken(flags);
  if (token.empty()) return grpc::CreateCustomChannel(flags.server, credentials, args);
  std::vector<std::unique_ptr<grpc::experimental::ClientInterceptorFactoryInterface>> factories;
  factories.push_back(std::make_unique<BearerTokenInterceptorFactory>(token));
  return grpc::experimental::CreateCustomChannelWithInterceptors(flags.server, credentials, args,
                                                                 std::move(factories));
}

double DeadlineSeconds(const ConnectionFlags& flags, double default_s) {
  return flags.deadline_s > 0 ? flags.deadline_s : default_s;
}

void SetDeadline(grpc::ClientContext* context, double deadline_s) {
  context->set_deadline(std::chrono::system_clock::now() +
                        std::chrono::microseconds(std::llround(deadline_s * 1e6)));
}

namespace {

// " [QUEUE_FULL, retry after 0.2 s]", " [INVALID_FIELD: header.target_word]":
// the server's google.rpc details in brief (empty without any), so a
// script's log shows the stable reason beside the message.
std::string DetailsSuffix(const grpc::Status& status) {
  google::rpc::Status details;
  if (status.error_details().empty() || !grpc::ExtractErrorDetails(status, &details).ok()) {
    return "";
  }
  std::string reason;
  std::vector<std::string> parts;
  for (const google::protobuf::Any& any : details.details()) {
    google::rpc::ErrorInfo info;
    google::rpc::BadRequest bad;
    google::rpc::RetryInfo retry;
    if (any.UnpackTo(&info)) {
      reason = info.reason();
    } else if (any.UnpackTo(&bad)) {
      for (const auto& v : bad.field_violations()) parts.push_back(v.field());
    } else if (any.UnpackTo(&retry)) {
      const double s = retry.retry_delay().seconds() + retry.retry_delay().nanos() * 1e-9;
      parts.push_back("retry after " + Seconds(s) + " s");
    }
  }
  if (reason.empty()) return "";
  std::string out = " [" + reason;
  for (size_t i = 0; i < parts.size(); ++i) out += (i == 0 ? ": " : ", ") + parts[i];
  return out + "]";
}

}  // namespace

RpcErrorDetails DecodeErrorDetails(const grpc::Status& status) {
  RpcErrorDetails out;
  google::rpc::Status details;
  if (status.error_details().empty() || !grpc::ExtractErrorDetails(status, &details).ok()) {
    return out;
  }
  for (const google::protobuf::Any& any : details.details()) {
    google::rpc::ErrorInfo info;
    google::rpc::RetryInfo retry;
    if (any.UnpackTo(&info)) {
      out.reason = info.reason();
    } else if (any.UnpackTo(&retry)) {
      out.retry_delay_s = retry.retry_delay().seconds() + retry.retry_delay().nanos() * 1e-9;
    }
  }
  return out;
}

std::string RpcErrorLine(const std::string& rpc, const grpc::Status& status, grpc::Channel* channel,
                         const ConnectionFlags& flags, double deadline_s) {
  const std::string code = GrpcCodeName(status.error_code());
  const std::string message = OneLine(status.error_message());
  const bool connected = channel != nullptr && channel->GetState(false) == GRPC_CHANNEL_READY;
  std::string line;
  switch (status.error_code()) {
    case grpc::StatusCode::UNAVAILABLE:
      line = connected
                 ? rpc + ": the server is not ready (UNAVAILABLE: " + message + ")"
                 : "cannot reach the circumplex server at " + flags.server + " (" + message + ")";
      break;
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      line = rpc + ": no answer within the " + Seconds(deadline_s) +
             " s deadline (DEADLINE_EXCEEDED" + (message.empty() ? "" : ": " + message) +
             "); raise --deadline";
      break;
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      // A full queue or memory budget: the same call may pass later.
      line = "the server is busy: " + rpc + ": " + code + ": " + message + " (try again later)";
      break;
    case grpc::StatusCode::INTERNAL:
    case grpc::StatusCode::UNKNOWN:
    case grpc::StatusCode::DATA_LOSS:
    case grpc::StatusCode::UNIMPLEMENTED:
      line = rpc + " failed (" + code + ": " + message + ")";
      break;
    case grpc::StatusCode::UNAUTHENTICATED:
      line = "the server refused " + rpc + ": " + code + ": " + message +
             " (pass --token-file FILE or set CIRCUMPLEX_TOKEN)";
      break;
    default: line = "the server refused " + rpc + ": " + code + ": " + message;
  }
  return line + DetailsSuffix(status);
}

int ReportRpcError(const std::string& rpc, const grpc::Status& status, grpc::Channel* channel,
                   const ConnectionFlags& flags, double deadline_s) {
  std::fprintf(stderr, "error: %s\n",
               RpcErrorLine(rpc, status, channel, flags, deadline_s).c_str());
  return RpcExitCode(status.error_code());
}

int ReportLocalError(const Status& status) {
  std::fprintf(stderr, "error: %s\n", OneLine(status.message()).c_str());
  // Local problems (a file, a flag value, a disk) are the user's to fix.
  return kExitFailure;
}

}  // namespace circumplex::cli
