# TLS (and optionally mutual TLS and a bearer token) for the single server:
#
#   docker compose -f deploy/docker-compose.yml -f deploy/docker-compose.tls.yml up
#
# The files come from CIRCUMPLEX_TLS_DIR (default deploy/tls/, mounted
# read-only at /etc/circumplex/tls): server.crt, server.key, and for mutual
# TLS client-ca.crt; the token, if any, from token. The health check then
# needs the client's matching flags: see deploy/README.md.
services:
  circumplex:
    environment:
      CIRCUMPLEX_TLS_CERT: /etc/circumplex/tls/server.crt
      CIRCUMPLEX_TLS_KEY: /etc/circumplex/tls/server.key
      # Mutual TLS (clients must present a certificate this CA signed) and a
      # bearer token: uncomment what you use.
      # CIRCUMPLEX_TLS_CLIENT_CA: /etc/circumplex/tls/client-ca.crt
      # CIRCUMPLEX_AUTH_TOKEN_FILE: /etc/circumplex/tls/token
