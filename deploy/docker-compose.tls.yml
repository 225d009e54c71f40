# TLS (and optionally mutual TLS and a bearer token) for the single server:
#
#   docker compose -f deploy/docker-compose.yml -f deploy/docker-compose.tls.yml up
#
# The files come from CIRCUMPLEX_TLS_DIR (default deploy/tls/, mounted
# read-only at /etc/circumplex/tls): server.crt, server.key, ca.crt (for the
# health check), and for mutual TLS client-ca.crt; the token, if any, from
# token. tests/deploy/healthcheck_tls_test.py runs this overlay's health
# check natively against a TLS server.
services:
  circumplex:
    environment:
      CIRCUMPLEX_TLS_CERT: /etc/circumplex/tls/server.crt
      CIRCUMPLEX_TLS_KEY: /etc/circumplex/tls/server.key
      # The image's HEALTHCHECK runs the circumplex client in this container
      # against 127.0.0.1: it verifies the server with ca.crt (the CA that
      # signed server.crt) and expects CIRCUMPLEX_TLS_SERVER_NAME, a name
      # server.crt carries (default localhost).
      CIRCUMPLEX_TLS_CA: /etc/circumplex/tls/ca.crt
      CIRCUMPLEX_TLS_SERVER_NAME: ${CIRCUMPLEX_TLS_SERVER_NAME:-localhost}
      # Mutual TLS (clients must present a certificate this CA signed) and a
      # bearer token: uncomment what you use.
      # CIRCUMPLEX_TLS_CLIENT_CA: /etc/circumplex/tls/client-ca.crt
      # With mutual TLS the health check must present a client certificate
      # too (health needs no bearer token):
      # CIRCUMPLEX_CLIENT_CERT: /etc/circumplex/tls/health.crt
      # CIRCUMPLEX_CLIENT_KEY: /etc/circumplex/tls/health.key
      # CIRCUMPLEX_AUTH_TOKEN_FILE: /etc/circumplex/tls/token
