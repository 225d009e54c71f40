// The server's transport credentials: plaintext, TLS from PEM files, or
// mutual TLS.
//
// --tls-cert and --tls-key (a PEM certificate chain and its private key)
// turn TLS on; --tls-client-ca (PEM CA certificates) adds mutual TLS:
// every client must present a certificate that chains to one of them, and
// a handshake without one, or with one from another CA, fails before any
// call (the client sees UNAVAILABLE). The files are read once at start-up;
// a missing or empty file fails start-up naming it.
#ifndef CIRCUMPLEX_SERVER_TLS_CREDENTIALS_H_
#define CIRCUMPLEX_SERVER_TLS_CREDENTIALS_H_

#include <memory>
#include <string>

#include <grpcpp/security/server_credentials.h>

#include "engine/common/status.h"

namespace circumplex::server {

struct TlsFiles {
  std::string cert_file;       // PEM certificate chain
  std::string key_file;        // PEM private key
  std::string client_ca_file;  // PEM CAs for client certificates; empty: no mTLS

  bool enabled() const { return !cert_file.empty() || !key_file.empty(); }
  // Cert and key together; a client CA only with them.
  Status Validate() const;
};

// A PEM file's text; errors name the file and `what` it should hold.
Result<std::string> ReadPemFile(const std::string& path, const std::string& what);

// Insecure credentials when `files` is not enabled, else SSL credentials
// (requiring and verifying client certificates when client_ca_file is set).
Result<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(const TlsFiles& files);

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_SERVER_TLS_CREDENTIALS_H_
