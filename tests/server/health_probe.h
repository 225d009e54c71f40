// grpc.health.v1.Health/Check over any channel (plaintext, TLS), through a
// generic stub with hand-encoded messages (Debian ships no health stubs).
#ifndef CIRCUMPLEX_TESTS_SERVER_HEALTH_PROBE_H_
#define CIRCUMPLEX_TESTS_SERVER_HEALTH_PROBE_H_

#include <chrono>
#include <memory>
#include <string>

#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>

namespace circumplex::testing {

// 1 SERVING, 2 NOT_SERVING, 0 unparsable, or -(gRPC code) on a call error
// (-14: UNAVAILABLE).
inline int ProbeHealth(const std::shared_ptr<grpc::Channel>& channel, const std::string& service,
                       std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
  grpc::GenericStub stub(channel);
  grpc::CompletionQueue cq;
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + timeout);
  // HealthCheckRequest { string service = 1; }
  std::string request_bytes;
  if (!service.empty()) {
    request_bytes = std::string(1, static_cast<char>(0x0a)) +
                    std::string(1, static_cast<char>(service.size())) + service;
  }
  grpc::Slice slice(request_bytes);
  const grpc::ByteBuffer request(&slice, 1);
  auto call = stub.PrepareUnaryCall(&context, "/grpc.health.v1.Health/Check", request, &cq);
  call->StartCall();
  grpc::ByteBuffer response;
  grpc::Status status;
  call->Finish(&response, &status, reinterpret_cast<void*>(1));
  void* tag;
  bool ok;
  cq.Next(&tag, &ok);
  if (!status.ok()) return -static_cast<int>(status.error_code());
  grpc::Slice out;
  if (!response.DumpToSingleSlice(&out).ok()) return 0;
  const std::string bytes(reinterpret_cast<const char*>(out.begin()), out.size());
  // HealthCheckResponse { ServingStatus status = 1; }: 0x08 <varint>.
  if (bytes.size() != 2 || bytes[0] != 0x08) return 0;
  return bytes[1];
}

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_SERVER_HEALTH_PROBE_H_
