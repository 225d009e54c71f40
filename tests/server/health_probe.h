// grpc.health.v1.Health/Check and /Watch over any channel (plaintext, TLS),
// through a generic stub with hand-encoded messages (Debian ships no health
// stubs).
#ifndef CIRCUMPLEX_TESTS_SERVER_HEALTH_PROBE_H_
#define CIRCUMPLEX_TESTS_SERVER_HEALTH_PROBE_H_

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>

namespace circumplex::testing {

namespace health_internal {
// HealthCheckRequest { string service = 1; }
inline grpc::ByteBuffer Request(const std::string& service) {
  std::string bytes;
  if (!service.empty()) {
    bytes = std::string(1, static_cast<char>(0x0a)) +
            std::string(1, static_cast<char>(service.size())) + service;
  }
  grpc::Slice slice(bytes);
  return grpc::ByteBuffer(&slice, 1);
}
// HealthCheckResponse { ServingStatus status = 1; }: 0x08 <varint>; 0 when
// it is not that.
inline int Status(const grpc::ByteBuffer& response) {
  grpc::Slice out;
  if (!response.DumpToSingleSlice(&out).ok()) return 0;
  const std::string bytes(reinterpret_cast<const char*>(out.begin()), out.size());
  if (bytes.size() != 2 || bytes[0] != 0x08) return 0;
  return bytes[1];
}
}  // namespace health_internal

// 1 SERVING, 2 NOT_SERVING, 0 unparsable, or -(gRPC code) on a call error
// (-14: UNAVAILABLE).
inline int ProbeHealth(const std::shared_ptr<grpc::Channel>& channel, const std::string& service,
                       std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
  grpc::GenericStub stub(channel);
  grpc::CompletionQueue cq;
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + timeout);
  const grpc::ByteBuffer request = health_internal::Request(service);
  auto call = stub.PrepareUnaryCall(&context, "/grpc.health.v1.Health/Check", request, &cq);
  call->StartCall();
  grpc::ByteBuffer response;
  grpc::Status status;
  call->Finish(&response, &status, reinterpret_cast<void*>(1));
  void* tag;
  bool ok;
  cq.Next(&tag, &ok);
  if (!status.ok()) return -static_cast<int>(status.error_code());
  return health_internal::Status(response);
}

// A Health/Watch stream: Next() returns each status the server sends, in
// order (1 SERVING, 2 NOT_SERVING, 0 unparsable), -1 once the stream has
// ended, -2 when nothing came within the timeout (the watch is then
// cancelled). The destructor cancels the stream, so a watching test never
// holds up the server's shutdown.
class HealthWatch {
 public:
  HealthWatch(const std::shared_ptr<grpc::Channel>& channel, const std::string& service)
      : stub_(channel) {
    call_ = stub_.PrepareCall(&context_, "/grpc.health.v1.Health/Watch", &cq_);
    call_->StartCall(Tag(1));
    open_ = Await(1) && (call_->Write(health_internal::Request(service), Tag(2)), Await(2)) &&
            (call_->WritesDone(Tag(3)), Await(3));
  }
  HealthWatch(const HealthWatch&) = delete;
  HealthWatch& operator=(const HealthWatch&) = delete;

  int Next(std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    if (!open_) return -1;
    grpc::ByteBuffer response;
    call_->Read(&response, Tag(4));
    void* tag = nullptr;
    bool ok = false;
    const auto r = cq_.AsyncNext(&tag, &ok, std::chrono::system_clock::now() + timeout);
    if (r == grpc::CompletionQueue::TIMEOUT) {
      context_.TryCancel();
      cq_.Next(&tag, &ok);  // the read, now failed
      open_ = false;
      return -2;
    }
    if (r != grpc::CompletionQueue::GOT_EVENT || !ok) {
      open_ = false;
      return -1;
    }
    return health_internal::Status(response);
  }

  ~HealthWatch() {
    context_.TryCancel();
    grpc::Status status;
    call_->Finish(&status, Tag(5));
    cq_.Shutdown();
    void* tag = nullptr;
    bool ok = false;
    while (cq_.Next(&tag, &ok)) {
    }
  }

 private:
  static void* Tag(intptr_t n) { return reinterpret_cast<void*>(n); }
  bool Await(intptr_t want) {
    void* tag = nullptr;
    bool ok = false;
    return cq_.Next(&tag, &ok) && tag == Tag(want) && ok;
  }

  grpc::GenericStub stub_;
  grpc::ClientContext context_;
  grpc::CompletionQueue cq_;
  std::unique_ptr<grpc::GenericClientAsyncReaderWriter> call_;
  bool open_ = false;
};

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_SERVER_HEALTH_PROBE_H_
