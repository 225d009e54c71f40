# Three circumplex-server replicas behind nginx, the gRPC load balancer, on
# port 50051 (the replicas publish nothing):
#
#   docker compose -f deploy/docker-compose.scale.yml up --build
#
# nginx spreads calls round robin and, when a replica is down, sends the
# call to the next one (deploy/nginx/circumplex.conf.template). More
# replicas: copy a circumplex-N service and add its `server` line to
# CIRCUMPLEX_UPSTREAM_SERVERS. tests/deploy runs this topology natively.

# What every replica shares (YAML merge keys).
x-circumplex: &circumplex
  image: circumplex:latest
  expose: ["50051"]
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
  stop_grace_period: 30s
  restart: unless-stopped
  read_only: true
  cap_drop: [ALL]
  security_opt: ["no-new-privileges:true"]

services:
  circumplex-1:
    <<: *circumplex
    # Only one replica builds; the others run the image it tagged.
    build:
      context: ..
      dockerfile: deploy/Dockerfile
  circumplex-2:
    <<: *circumplex
  circumplex-3:
    <<: *circumplex

  nginx:
    # Debian's nginx on the same debian:bookworm base, built here
    # (nginx/Dockerfile): the stack pulls no image but that base.
    build:
      context: nginx
    image: circumplex-nginx:latest
    ports:
      - "${CIRCUMPLEX_PORT:-50051}:50051"
    environment:
      CIRCUMPLEX_NGINX_LISTEN: "50051"
      CIRCUMPLEX_UPSTREAM_SERVERS: >-
        server circumplex-1:50051 max_fails=1 fail_timeout=10s;
        server circumplex-2:50051 max_fails=1 fail_timeout=10s;
        server circumplex-3:50051 max_fails=1 fail_timeout=10s;
    volumes:
      # The image renders /etc/nginx/templates/*.template into conf.d/ at
      # start; the mount makes edits of the template take effect on restart.
      - ./nginx/circumplex.conf.template:/etc/nginx/templates/circumplex.conf.template:ro
    # nginx resolves the replica names once, at start. (podman-compose 1.0.3
    # ignores the condition and only orders the starts: deploy/README.md.)
    depends_on:
      circumplex-1: {condition: service_healthy}
      circumplex-2: {condition: service_healthy}
      circumplex-3: {condition: service_healthy}
    restart: unless-stopped
