// TLS, mutual TLS and the bearer token, with a CA and certificates made by
// the openssl CLI inside the test: a good and a bad (other CA) client
// certificate, a good and a bad token, through the stubs and through the
// `circumplex` binary. Health stays open without a token.
#include <cstdlib>
#include <memory>
#include <string>

#include <grpcpp/grpcpp.h>
#include <grpcpp/security/credentials.h>
#include <gtest/gtest.h>

#include "server/bearer_auth.h"
#include "tests/server/health_probe.h"
#include "tests/server/server_child.h"
#include "tests/server/server_test_util.h"
#include "tests/support/error_details.h"

namespace circumplex::testing {
namespace {

constexpr char kToken[] = "tok-6f1d2c9a-correct-horse";

class ServerSecurity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(MakeTempDir("pki"));
    std::string error = MakeCa(*dir_, "ca");
    if (error.empty()) error = MakeCa(*dir_, "rogue");
    if (error.empty()) error = MakeLeaf(*dir_, "ca", "server", /*server=*/true);
    if (error.empty()) error = MakeLeaf(*dir_, "ca", "client", /*server=*/false);
    if (error.empty()) error = MakeLeaf(*dir_, "rogue", "intruder", /*server=*/false);
    pki_error_ = new std::string(error);
    WriteWholeFile(*dir_ + "/token", std::string(kToken) + "\n");
    WriteWholeFile(*dir_ + "/wrong-token", "tok-guess\n");
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete pki_error_;
  }
  void SetUp() override { ASSERT_TRUE(pki_error_->empty()) << "openssl: " << *pki_error_; }

  static std::string Pem(const std::string& name) { return ReadWholeFile(*dir_ + "/" + name); }
  static std::string Path(const std::string& name) { return *dir_ + "/" + name; }

  static Server::Options TlsOptions(bool mutual, const std::string& token = "") {
    Server::Options o = TestOptions();
    o.tls.cert_file = Path("server.crt");
    o.tls.key_file = Path("server.key");
    if (mutual) o.tls.client_ca_file = Path("ca.crt");
    o.auth_token = token;
    return o;
  }

  // A TLS channel trusting `ca`, presenting `client` (a certificate name)
  // unless empty.
  static std::shared_ptr<grpc::Channel> TlsChannel(int port, const std::string& ca,
                                                   const std::string& client) {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = Pem(ca + ".crt");
    if (!client.empty()) {
      ssl.pem_cert_chain = Pem(client + ".crt");
      ssl.pem_private_key = Pem(client + ".key");
    }
    grpc::ChannelArguments args;
    args.SetMaxReceiveMessageSize(-1);
    return grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(port), grpc::SslCredentials(ssl),
                                     args);
  }

  static grpc::Status ModelInfo(const std::shared_ptr<grpc::Channel>& channel,
                                const std::string& authorization = "") {
    auto stub = pb::StylizerService::NewStub(channel);
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    if (!authorization.empty()) context.AddMetadata("authorization", authorization);
    pb::GetModelInfoResponse info;
    return stub->GetModelInfo(&context, pb::GetModelInfoRequest(), &info);
  }

  static std::string* dir_;
  static std::string* pki_error_;
};
std::string* ServerSecurity::dir_ = nullptr;
std::string* ServerSecurity::pki_error_ = nullptr;

TEST_F(ServerSecurity, TlsServesClientsThatTrustItsCaAndNothingElse) {
  auto server = StartServer(TlsOptions(/*mutual=*/false));
  ASSERT_NE(server, nullptr);
  EXPECT_TRUE(ModelInfo(TlsChannel(server->port(), "ca", "")).ok());
  // A real clip over TLS, split into batches, as over plaintext.
  CIRCUMPLEX_REQUIRE_DATA();
  auto stub = pb::StylizerService::NewStub(TlsChannel(server->port(), "ca", ""));
  const RawBvh raw = LoadRaw(BandaiClip("dataset-1_bow_active_001.bvh"));
  const AnalyzeOutcome analyzed = Analyze(*stub, AnalyzeRequestsFor(raw, 16, "bow"));
  EXPECT_TRUE(analyzed.status.ok()) << analyzed.status.error_message();
  EXPECT_EQ(analyzed.report.clip_id(), "bow");

  // Plaintext to a TLS port, and TLS trusting another CA: no handshake.
  EXPECT_EQ(ModelInfo(Connect(server->port())).error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(ModelInfo(TlsChannel(server->port(), "rogue", "")).error_code(),
            grpc::StatusCode::UNAVAILABLE);
}

TEST_F(ServerSecurity, MutualTlsAcceptsOnlyCertificatesFromTheClientCa) {
  auto server = StartServer(TlsOptions(/*mutual=*/true));
  ASSERT_NE(server, nullptr);
  EXPECT_TRUE(ModelInfo(TlsChannel(server->port(), "ca", "client")).ok());
  const grpc::Status none = ModelInfo(TlsChannel(server->port(), "ca", ""));
  EXPECT_EQ(none.error_code(), grpc::StatusCode::UNAVAILABLE) << none.error_message();
  const grpc::Status intruder = ModelInfo(TlsChannel(server->port(), "ca", "intruder"));
  EXPECT_EQ(intruder.error_code(), grpc::StatusCode::UNAVAILABLE) << intruder.error_message();
  // Health is reachable with a good certificate (and only so, as any call).
  EXPECT_EQ(ProbeHealth(TlsChannel(server->port(), "ca", "client"), server::ServiceName()), 1);
}

TEST_F(ServerSecurity, BearerTokenGuardsEveryStylizerMethodButNotHealth) {
  auto server = StartServer(TlsOptions(/*mutual=*/false, kToken));
  ASSERT_NE(server, nullptr);
  auto channel = TlsChannel(server->port(), "ca", "");
  const grpc::Status missing = ModelInfo(channel);
  EXPECT_EQ(missing.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_NE(missing.error_message().find("missing"), std::string::npos) << missing.error_message();
  EXPECT_EQ(DecodeErrorDetails(missing).reason, "UNAUTHENTICATED");
  const grpc::Status wrong = ModelInfo(channel, "Bearer tok-guess");
  EXPECT_EQ(wrong.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(wrong.error_message().find(kToken), std::string::npos);  // never echoed
  // A prefix of the right token, and the right token in another scheme.
  EXPECT_EQ(
      ModelInfo(channel, std::string("Bearer ") + std::string(kToken).substr(0, 10)).error_code(),
      grpc::StatusCode::UNAUTHENTICATED);
  const grpc::Status basic = ModelInfo(channel, std::string("Basic ") + kToken);
  EXPECT_EQ(basic.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_NE(basic.error_message().find("not a bearer token"), std::string::npos);
  EXPECT_TRUE(ModelInfo(channel, std::string("Bearer ") + kToken).ok());

  // The streaming methods refuse before reading a message.
  CIRCUMPLEX_REQUIRE_DATA();
  auto stub = pb::StylizerService::NewStub(channel);
  const RawBvh raw = LoadRaw(BandaiClip("dataset-1_bow_active_001.bvh"));
  {
    grpc::ClientContext context;
    context.AddMetadata("authorization", "Bearer tok-guess");
    pb::AnalyzeEmotionResponse report;
    auto writer = stub->AnalyzeEmotion(&context, &report);
    for (const auto& r : AnalyzeRequestsFor(raw, 32)) {
      if (!writer->Write(r)) break;
    }
    writer->WritesDone();
    EXPECT_EQ(writer->Finish().error_code(), grpc::StatusCode::UNAUTHENTICATED);
  }
  {
    grpc::ClientContext context;
    pb::StylizeHeader options;
    options.set_target_word("happy");
    const StylizeOutcome out = RunStylize(*stub, StylizeRequestsFor(raw, 32, options), &context);
    EXPECT_EQ(out.status.error_code(), grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(DecodeErrorDetails(out.status).reason, "UNAUTHENTICATED");
    EXPECT_EQ(out.messages, 0);
  }
  {
    grpc::ClientContext context;
    context.AddMetadata("authorization", std::string("Bearer ") + kToken);
    pb::AnalyzeEmotionResponse report;
    auto writer = stub->AnalyzeEmotion(&context, &report);
    for (const auto& r : AnalyzeRequestsFor(raw, 32)) writer->Write(r);
    writer->WritesDone();
    const grpc::Status ok = writer->Finish();
    EXPECT_TRUE(ok.ok()) << ok.error_message();
  }
  // Probes hold no token.
  EXPECT_EQ(ProbeHealth(channel, server::ServiceName()), 1);
  EXPECT_EQ(ProbeHealth(channel, ""), 1);
  // Refusals are counted like any call.
  EXPECT_EQ(server->metrics().RequestCount("GetModelInfo", "UNAUTHENTICATED"), 4u);
  EXPECT_EQ(server->metrics().RequestCount("AnalyzeEmotion", "UNAUTHENTICATED"), 1u);
  EXPECT_EQ(server->metrics().RequestCount("Stylize", "UNAUTHENTICATED"), 1u);
}

TEST_F(ServerSecurity, BadTlsConfigurationFailsStartUpNamingTheProblem) {
  Server::Options no_key = TlsOptions(false);
  no_key.tls.key_file.clear();
  auto a = Server::BuildAndStart(no_key);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.status().message().find("--tls-key"), std::string::npos) << a.status().ToString();

  Server::Options missing = TlsOptions(true);
  missing.tls.client_ca_file = Path("nope.crt");
  auto b = Server::BuildAndStart(missing);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("nope.crt"), std::string::npos) << b.status().ToString();

  Server::Options not_pem = TlsOptions(false);
  not_pem.tls.cert_file = Path("token");
  auto c = Server::BuildAndStart(not_pem);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("PEM"), std::string::npos) << c.status().ToString();

  Server::Options ca_alone = TestOptions();
  ca_alone.tls.client_ca_file = Path("ca.crt");
  EXPECT_FALSE(Server::BuildAndStart(ca_alone).ok());
}

TEST_F(ServerSecurity, TheCircumplexClientSpeaksTlsClientCertificatesAndTokens) {
  const std::string cli = ClientTool();
  if (!FileExists(cli)) GTEST_SKIP() << "no client binary at " << cli << " (build `circumplex`)";
  auto server = StartServer(TlsOptions(/*mutual=*/true, kToken));
  ASSERT_NE(server, nullptr);
  const std::string base = cli + " info --server 127.0.0.1:" + std::to_string(server->port()) +
                           " --tls-ca " + Path("ca.crt");
  const std::string good_cert =
      " --tls-cert " + Path("client.crt") + " --tls-key " + Path("client.key");
  const std::string bad_cert =
      " --tls-cert " + Path("intruder.crt") + " --tls-key " + Path("intruder.key");

  const auto ok = RunCommand(base + good_cert + " --token-file " + Path("token") + " --json");
  EXPECT_EQ(ok.exit_code, 0) << ok.out;
  EXPECT_NE(ok.out.find("bundle_hash"), std::string::npos) << ok.out;

  const auto env_token =
      RunCommand("CIRCUMPLEX_TOKEN=" + std::string(kToken) + " " + base + good_cert);
  EXPECT_EQ(env_token.exit_code, 0) << env_token.out;

  const auto no_token = RunCommand(base + good_cert);
  EXPECT_EQ(no_token.exit_code, 1) << no_token.out;
  EXPECT_NE(no_token.out.find("UNAUTHENTICATED"), std::string::npos) << no_token.out;
  EXPECT_NE(no_token.out.find("--token-file"), std::string::npos) << no_token.out;

  const auto wrong_token = RunCommand(base + good_cert + " --token-file " + Path("wrong-token"));
  EXPECT_EQ(wrong_token.exit_code, 1) << wrong_token.out;
  EXPECT_NE(wrong_token.out.find("not valid"), std::string::npos) << wrong_token.out;

  const auto intruder = RunCommand(base + bad_cert + " --token-file " + Path("token"));
  // gRPC reports a refused certificate or plain text to a TLS port as
  // UNAVAILABLE, which the client cannot tell from a server that is down:
  // both exit 75 (retryable).
  EXPECT_EQ(intruder.exit_code, 75) << intruder.out;
  const auto plaintext =
      RunCommand(cli + " info --server 127.0.0.1:" + std::to_string(server->port()) +
                 " --token-file " + Path("token"));
  EXPECT_EQ(plaintext.exit_code, 75) << plaintext.out;

  // Health needs the certificate (mTLS) but no token.
  const auto health =
      RunCommand(cli + " health --server 127.0.0.1:" + std::to_string(server->port()) +
                 " --tls-ca " + Path("ca.crt") + good_cert);
  EXPECT_EQ(health.exit_code, 0) << health.out;
  EXPECT_NE(health.out.find("SERVING"), std::string::npos) << health.out;

  // Flags checked locally: a missing file, a certificate without its key.
  const auto missing = RunCommand(base + " --token-file " + Path("absent"));
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.out.find("absent"), std::string::npos) << missing.out;
  const auto half = RunCommand(base + " --tls-cert " + Path("client.crt"));
  EXPECT_EQ(half.exit_code, 1) << half.out;
  EXPECT_NE(half.out.find("--tls-key"), std::string::npos) << half.out;
}

TEST(BearerAuth, ConstantTimeEqualsComparesWholeStrings) {
  EXPECT_TRUE(server::ConstantTimeEquals("abc", "abc"));
  EXPECT_FALSE(server::ConstantTimeEquals("abd", "abc"));
  EXPECT_FALSE(server::ConstantTimeEquals("ab", "abc"));
  EXPECT_FALSE(server::ConstantTimeEquals("abcd", "abc"));
  EXPECT_FALSE(server::ConstantTimeEquals("", "abc"));
  EXPECT_TRUE(server::ConstantTimeEquals("", ""));
  EXPECT_FALSE(server::ConstantTimeEquals(std::string("ab\0", 3), "ab"));
}

TEST(BearerAuth, TokenComesFromOneFileOrTheEnvironment) {
  const std::string dir = MakeTempDir("token");
  WriteWholeFile(dir + "/t", "  secret-1 \r\n");
  WriteWholeFile(dir + "/empty", "\n");
  auto from_file = server::ResolveAuthToken(dir + "/t", nullptr);
  ASSERT_TRUE(from_file.ok()) << from_file.status().ToString();
  EXPECT_EQ(*from_file, "  secret-1");  // trailing whitespace only
  auto from_env = server::ResolveAuthToken("", "env-secret");
  ASSERT_TRUE(from_env.ok());
  EXPECT_EQ(*from_env, "env-secret");
  auto none = server::ResolveAuthToken("", "");
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(*none, "");
  EXPECT_FALSE(server::ResolveAuthToken(dir + "/t", "env-secret").ok());
  auto empty = server::ResolveAuthToken(dir + "/empty", nullptr);
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.status().message().find("empty"), std::string::npos);
  auto absent = server::ResolveAuthToken(dir + "/absent", nullptr);
  ASSERT_FALSE(absent.ok());
  EXPECT_NE(absent.status().message().find("absent"), std::string::npos);
}

}  // namespace
}  // namespace circumplex::testing
