// How `circumplex` talks to the server: the shared flags (--server,
// --deadline, --json), the channel, per-call deadlines, and the one-line
// error messages every command prints.
//
// Calls fail fast (no wait-for-ready): a server that is down answers
// UNAVAILABLE at once instead of hanging until the deadline. An UNAVAILABLE
// on a channel that never became READY means the server could not be
// reached; on a connected channel it is the server's own answer (still
// loading its bundle), so the message can say which.
//
// Security: --tls (system roots) or --tls-ca FILE speaks TLS; --tls-cert
// and --tls-key present a client certificate (mutual TLS); --token-file
// FILE or CIRCUMPLEX_TOKEN adds "authorization: Bearer <token>" to every
// call (by a channel interceptor, so it works with and without TLS).
#ifndef CIRCUMPLEX_CLIENT_CLI_CONNECTION_H_
#define CIRCUMPLEX_CLIENT_CLI_CONNECTION_H_

#include <memory>
#include <string>

#include <google/protobuf/message.h>
#include <grpcpp/grpcpp.h>
#include <CLI/CLI.hpp>

#include "client/common/proto_json.h"
#include "engine/common/status.h"
#include "wire/grpc_code_names.h"

namespace circumplex::cli {

struct ConnectionFlags {
  std::string server = "localhost:50051";  // host:port
  double deadline_s = 0.0;                 // per call; 0: the command's own default
  bool json = false;                       // print the reply as JSON (proto field names)
  bool tls = false;                        // TLS; implied by any tls_* file
  std::string tls_ca;                      // PEM CAs to verify the server (empty: system roots)
  std::string tls_cert;                    // PEM client certificate (mutual TLS)
  std::string tls_key;                     // its private key
  std::string tls_server_name;             // name to verify instead of the --server host
  std::string token_file;                  // bearer token file; else env CIRCUMPLEX_TOKEN

  bool UsesTls() const { return tls || !tls_ca.empty() || !tls_cert.empty(); }
};

// Puts the flags on `app`; with app.fallthrough() subcommands accept them
// after their own arguments too.
void AddConnectionFlags(CLI::App& app, ConnectionFlags* flags);

// Largest reply the client accepts, bytes: a stylised clip comes back in
// ~1 MiB batches, but BVH-text replies can be larger than gRPC's 4 MiB.
constexpr int kMaxReceiveMessageBytes = 256 << 20;

// The channel the flags describe (TLS, client certificate, bearer token).
// A TLS or token file that cannot be read prints one error line and exits
// with kExitFailure (the flags are checked to exist at parse time, so only
// a file that vanished or is empty gets here).
std::shared_ptr<grpc::Channel> MakeChannel(const ConnectionFlags& flags);
// The same with the caller's channel arguments (bench: one connection each).
std::shared_ptr<grpc::Channel> MakeChannel(const ConnectionFlags& flags,
                                           grpc::ChannelArguments args);

// The deadline a call gets: --deadline when set, else `default_s`.
double DeadlineSeconds(const ConnectionFlags& flags, double default_s);
void SetDeadline(grpc::ClientContext* context, double deadline_s);

// "INVALID_ARGUMENT", ...: the server's spelling (the wire library both
// ends share), so logs and client reports name codes the same way.
using server::GrpcCodeName;

// Prints one line to stderr saying why `rpc` failed, and returns the exit
// code (RpcExitCode, commands.h). `channel` tells an unreachable server from
// a refusal.
int ReportRpcError(const std::string& rpc, const grpc::Status& status, grpc::Channel* channel,
                   const ConnectionFlags& flags, double deadline_s);
// The line ReportRpcError prints, without "error: " and the newline (a
// batch puts it in its table instead).
std::string RpcErrorLine(const std::string& rpc, const grpc::Status& status, grpc::Channel* channel,
                         const ConnectionFlags& flags, double deadline_s);
// "error: <message>" for local problems (bad file, bad flags, cannot write).
int ReportLocalError(const Status& status);

// What a program acts on in a failure's google.rpc details (the
// "grpc-status-details-bin" trailer): the ErrorInfo reason ("QUEUE_FULL";
// empty without details) and the RetryInfo delay (negative without one).
struct RpcErrorDetails {
  std::string reason;
  double retry_delay_s = -1.0;
};
RpcErrorDetails DecodeErrorDetails(const grpc::Status& status);

// JSON of a reply: proto field names, zero values included (shared with
// circumplex-offline, which prints the same messages).
using client::ToJson;

}  // namespace circumplex::cli

#endif  // CIRCUMPLEX_CLIENT_CLI_CONNECTION_H_
