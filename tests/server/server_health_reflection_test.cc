// grpc.health.v1 (NOT_SERVING until the model is in) and server reflection
// (what grpcurl list/describe use), spoken through generic stubs with
// hand-encoded messages, since neither service's stubs ship with Debian.
#include <string>

#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include "tests/server/health_probe.h"
#include "tests/server/server_test_util.h"

namespace circumplex::testing {
namespace {

grpc::ByteBuffer ToBuffer(const std::string& bytes) {
  grpc::Slice slice(bytes);
  return grpc::ByteBuffer(&slice, 1);
}

std::string FromBuffer(const grpc::ByteBuffer& buffer) {
  grpc::Slice slice;
  EXPECT_TRUE(buffer.DumpToSingleSlice(&slice).ok());
  return std::string(reinterpret_cast<const char*>(slice.begin()), slice.size());
}

// A length-delimited field (wire type 2) with a one-byte tag and length.
std::string StringField(int number, const std::string& value) {
  return std::string(1, static_cast<char>((number << 3) | 2)) +
         std::string(1, static_cast<char>(value.size())) + value;
}

// grpc.health.v1.Health/Check (health_probe.h): 1 SERVING, 2 NOT_SERVING.
int HealthStatus(int port, const std::string& service) {
  return ProbeHealth(Connect(port), service);
}

// One ServerReflectionInfo exchange; returns the raw response bytes.
std::string Reflect(int port, const std::string& request_bytes) {
  grpc::GenericStub stub(Connect(port));
  grpc::CompletionQueue cq;
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  auto call = stub.PrepareCall(
      &context, "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", &cq);
  void* tag;
  bool ok;
  auto step = [&] {
    EXPECT_TRUE(cq.Next(&tag, &ok));
    return ok;
  };
  call->StartCall(reinterpret_cast<void*>(1));
  EXPECT_TRUE(step());
  call->Write(ToBuffer(request_bytes), reinterpret_cast<void*>(2));
  EXPECT_TRUE(step());
  grpc::ByteBuffer response;
  call->Read(&response, reinterpret_cast<void*>(3));
  const bool got = step();
  call->WritesDone(reinterpret_cast<void*>(4));
  step();
  grpc::Status status;
  call->Finish(&status, reinterpret_cast<void*>(5));
  step();
  EXPECT_TRUE(status.ok()) << status.error_message();
  return got ? FromBuffer(response) : std::string();
}

TEST(Health, NotServingUntilTheModelIsLoaded) {
  auto server = StartServer(TestOptions(), /*with_model=*/false);
  ASSERT_NE(server, nullptr);
  EXPECT_EQ(HealthStatus(server->port(), ""), 2);
  EXPECT_EQ(HealthStatus(server->port(), "circumplex.v1.StylizerService"), 2);
  server->SetModel(TestModel(), server::BundleInfo{});
  EXPECT_EQ(HealthStatus(server->port(), ""), 1);
  EXPECT_EQ(HealthStatus(server->port(), "circumplex.v1.StylizerService"), 1);
}

TEST(Reflection, ListsAndDescribesTheServiceWithoutProtoFiles) {
  auto server = StartServer();
  ASSERT_NE(server, nullptr);
  // ServerReflectionRequest { string list_services = 7; }
  const std::string list = Reflect(server->port(), StringField(7, "*"));
  EXPECT_NE(list.find("circumplex.v1.StylizerService"), std::string::npos);
  EXPECT_NE(list.find("grpc.health.v1.Health"), std::string::npos);
  // ServerReflectionRequest { string file_containing_symbol = 4; }
  const std::string file = Reflect(server->port(), StringField(4, "circumplex.v1.StylizerService"));
  EXPECT_NE(file.find("circumplex/v1/stylizer.proto"), std::string::npos);
  EXPECT_NE(file.find("AnalyzeEmotion"), std::string::npos);
  EXPECT_NE(file.find("StylizeResponse"), std::string::npos);
}

}  // namespace
}  // namespace circumplex::testing
