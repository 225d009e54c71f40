#include "server/tls_credentials.h"

#include <fstream>
#include <sstream>

#include <grpcpp/security/server_credentials.h>

namespace circumplex::server {

Status TlsFiles::Validate() const {
  if (cert_file.empty() != key_file.empty()) {
    return InvalidArgumentError("--tls-cert and --tls-key go together (TLS needs both)");
  }
  if (!client_ca_file.empty() && cert_file.empty()) {
    return InvalidArgumentError(
        "--tls-client-ca needs --tls-cert and --tls-key (mutual TLS is TLS)");
  }
  return Status::Ok();
}

Result<std::string> ReadPemFile(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError("cannot read " + what + " file " + path);
  std::stringstream text;
  text << in.rdbuf();
  std::string pem = text.str();
  if (pem.find("-----BEGIN ") == std::string::npos) {
    return InvalidArgumentError(what + " file " + path + " holds no PEM block (-----BEGIN ...)");
  }
  return pem;
}

Result<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(const TlsFiles& files) {
  CIRCUMPLEX_RETURN_IF_ERROR(files.Validate());
  if (!files.enabled()) return grpc::InsecureServerCredentials();
  grpc::SslServerCredentialsOptions options;
  grpc::SslServerCredentialsOptions::PemKeyCertPair pair;
  CIRCUMPLEX_ASSIGN_OR_RETURN(pair.cert_chain, ReadPemFile(files.cert_file, "TLS certificate"));
  CIRCUMPLEX_ASSIGN_OR_RETURN(pair.private_key, ReadPemFile(files.key_file, "TLS private key"));
  options.pem_key_cert_pairs.push_back(std::move(pair));
  if (!files.client_ca_file.empty()) {
    CIRCUMPLEX_ASSIGN_OR_RETURN(options.pem_root_certs,
                                ReadPemFile(files.client_ca_file, "TLS client CA"));
    options.client_certificate_request = GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  } else {
    options.client_certificate_request = GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE;
  }
  return grpc::SslServerCredentials(options);
}

}  // namespace circumplex::server
