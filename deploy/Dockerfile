# circumplex-server (and the circumplex client, for the health check and for
# operators) in a Debian bookworm image.
#
#   docker build -f deploy/Dockerfile -t circumplex .        (from the repository root)
#
# Two stages: `build` installs the toolchain with the repository's own
# scripts/setup-deps (the same package list CI uses) and builds the two
# binaries in Release; the runtime stage holds only the shared libraries
# they link, the binaries, the default bundle and an unprivileged user.
# Configuration is by CIRCUMPLEX_* environment variables (server/README.md,
# the top-level README's flag table); bundles and TLS material are mounted
# (deploy/README.md).

FROM debian:bookworm AS build
ENV DEBIAN_FRONTEND=noninteractive
RUN apt-get update -qq && apt-get install -y -qq --no-install-recommends ca-certificates \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
# setup-deps first, alone, so the (slow) package layer is cached across
# source changes.
COPY scripts/setup-deps scripts/setup-deps
RUN scripts/setup-deps && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCIRCUMPLEX_BUILD_TESTS=OFF -DCIRCUMPLEX_BUILD_BENCH=OFF -DCIRCUMPLEX_BUILD_FUZZ=OFF \
 && cmake --build /build --target circumplex-server circumplex \
 && strip /build/server/circumplex-server /build/client/circumplex

FROM debian:bookworm AS runtime
ENV DEBIAN_FRONTEND=noninteractive
# The runtime halves of the -dev packages the build used (`ldd` of both
# binaries, mapped with `dpkg -S`); apt pulls their own dependencies (abseil,
# glog, SuiteSparse, BLAS/LAPACK, c-ares, re2, OpenSSL). libcpp-httplib0.11
# serves the metrics endpoint.
RUN apt-get update -qq && apt-get install -y -qq --no-install-recommends \
      libgrpc++1.51 libgrpc29 libprotobuf32 libceres3 libspdlog1.10 libfmt9 \
      libcpp-httplib0.11 libssl3 \
 && rm -rf /var/lib/apt/lists/*
RUN groupadd --system --gid 10001 circumplex \
 && useradd --system --uid 10001 --gid circumplex --home-dir /nonexistent --no-create-home \
      --shell /usr/sbin/nologin circumplex
COPY --from=build /build/server/circumplex-server /build/client/circumplex /usr/local/bin/
COPY models/default.bundle /usr/share/circumplex/default.bundle
# Mount points: a directory of bundles (CIRCUMPLEX_BUNDLE points into it)
# and the TLS files. Both read-only in compose and k8s.
RUN mkdir -p /etc/circumplex/bundles /etc/circumplex/tls

ENV CIRCUMPLEX_LISTEN=0.0.0.0:50051 \
    CIRCUMPLEX_BUNDLE=/usr/share/circumplex/default.bundle \
    CIRCUMPLEX_LOG_FORMAT=json \
    CIRCUMPLEX_SERVER=127.0.0.1:50051
USER circumplex:circumplex
EXPOSE 50051
# grpc.health.v1 through the client: exit 0 only when SERVING (NOT_SERVING
# while the bundle loads). CIRCUMPLEX_SERVER says where to ask; override it
# together with CIRCUMPLEX_LISTEN.
HEALTHCHECK --interval=10s --timeout=5s --start-period=30s --retries=3 \
  CMD ["circumplex", "health", "--deadline", "4"]
# SIGTERM: the server stops taking calls and lets those in flight finish
# (--shutdown-grace-ms) before it exits.
STOPSIGNAL SIGTERM
ENTRYPOINT ["circumplex-server"]
