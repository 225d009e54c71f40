# One circumplex-server on port 50051 with the default bundle:
#
#   docker compose -f deploy/docker-compose.yml up --build
#   circumplex health --server localhost:50051
#
# Every setting is an environment variable with the server's default
# (CIRCUMPLEX_* as in the top-level README's flag table); put overrides in
# deploy/.env or the shell. Another bundle: drop it in deploy/bundles/ and
# set CIRCUMPLEX_BUNDLE=/etc/circumplex/bundles/NAME.bundle. TLS: see
# docker-compose.tls.yml. N replicas behind nginx: docker-compose.scale.yml.
services:
  circumplex:
    build:
      context: ..
      dockerfile: deploy/Dockerfile
    image: circumplex:latest
    ports:
      - "${CIRCUMPLEX_PORT:-50051}:50051"
    environment:
      CIRCUMPLEX_LISTEN: 0.0.0.0:50051
      CIRCUMPLEX_BUNDLE: ${CIRCUMPLEX_BUNDLE:-/usr/share/circumplex/default.bundle}
      CIRCUMPLEX_WORKERS: ${CIRCUMPLEX_WORKERS:-0}
      CIRCUMPLEX_QUEUE_LENGTH: ${CIRCUMPLEX_QUEUE_LENGTH:-16}
      CIRCUMPLEX_DEFAULT_DEADLINE_MS: ${CIRCUMPLEX_DEFAULT_DEADLINE_MS:-600000}
      CIRCUMPLEX_SHUTDOWN_GRACE_MS: ${CIRCUMPLEX_SHUTDOWN_GRACE_MS:-5000}
      CIRCUMPLEX_LOG_FORMAT: ${CIRCUMPLEX_LOG_FORMAT:-json}
      CIRCUMPLEX_LOG_LEVEL: ${CIRCUMPLEX_LOG_LEVEL:-info}
    volumes:
      - ${CIRCUMPLEX_BUNDLES_DIR:-./bundles}:/etc/circumplex/bundles:ro
      - ${CIRCUMPLEX_TLS_DIR:-./tls}:/etc/circumplex/tls:ro
    # Longer than --shutdown-grace-ms, so calls in flight finish on `down`.
    stop_grace_period: 30s
    restart: unless-stopped
    read_only: true
    cap_drop: [ALL]
    security_opt: ["no-new-privileges:true"]
