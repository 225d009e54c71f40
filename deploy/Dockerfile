# circumplex-server (and the circumplex client, for the health check and for
# operators) in a Debian bookworm image.
#
#   docker build -f deploy/Dockerfile -t circumplex .        (from the repository root)
#   podman build --format docker -f deploy/Dockerfile -t circumplex .
#
# (podman: --format docker keeps the HEALTHCHECK, which the OCI image format
# has no field for; deploy/README.md.) The build context is filtered by the
# allow-list in the repository's root .dockerignore, which both engines read.
#
# Two stages: `build` installs only what building needs
# (`scripts/setup-deps --build-only`, the repository's own package list) and
# builds the two binaries in Release with Ninja; the runtime stage holds
# only the shared libraries they link, the binaries, the default bundle and
# an unprivileged user. Configuration is by CIRCUMPLEX_* environment
# variables (server/README.md, the top-level README's flag table); bundles
# and TLS material are mounted (deploy/README.md).

# No ENV DEBIAN_FRONTEND in either stage: it would stay in the shipped
# image's environment, and two stages opening with the same instruction
# race for one cache entry when podman builds them side by side (--jobs),
# which made every later build miss the cache. apt runs noninteractive
# per command instead (setup-deps sets it itself).
FROM debian:bookworm AS build
WORKDIR /src
# setup-deps first, alone, so the (slow) package layer is cached across
# source changes. Documentation and manuals are not unpacked (nothing here
# reads them; less to write), and apt's downloads and lists are dropped in
# the same layer so they never reach the image store.
COPY scripts/setup-deps scripts/setup-deps
RUN printf '%s\n' 'path-exclude=/usr/share/doc/*' 'path-exclude=/usr/share/man/*' \
      'path-exclude=/usr/share/info/*' > /etc/dpkg/dpkg.cfg.d/circumplex-build-nodoc \
 && scripts/setup-deps --build-only && apt-get clean && rm -rf /var/lib/apt/lists/*
COPY . .
# Only the two shipped targets; no tests, benchmarks, fuzzers or the offline
# tool's preview page (that one needs npm), and the default linker (lld is
# not installed: GNU ld links two binaries without debug information fast).
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCIRCUMPLEX_BUILD_TESTS=OFF -DCIRCUMPLEX_BUILD_BENCH=OFF -DCIRCUMPLEX_BUILD_FUZZ=OFF \
      -DCIRCUMPLEX_PREVIEW_PAGE=OFF -DCIRCUMPLEX_LINKER= \
 && cmake --build /build --target circumplex-server circumplex \
 && strip /build/server/circumplex-server /build/client/circumplex

FROM debian:bookworm AS runtime
# The runtime halves of the -dev packages the build used (`ldd` of both
# binaries, mapped with `dpkg -S`); apt pulls their own dependencies (abseil,
# glog, SuiteSparse, BLAS/LAPACK, c-ares, re2, OpenSSL). libcpp-httplib0.11
# serves the metrics endpoint.
# Manuals and documentation other than the copyright notices are not
# unpacked; apt's downloads and lists do not stay in the layer.
RUN printf '%s\n' 'path-exclude=/usr/share/doc/*' 'path-include=/usr/share/doc/*/copyright' \
      'path-exclude=/usr/share/man/*' 'path-exclude=/usr/share/info/*' \
      > /etc/dpkg/dpkg.cfg.d/circumplex-nodoc \
 && apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libgrpc++1.51 libgrpc29 libprotobuf32 libceres3 libspdlog1.10 libfmt9 \
      libcpp-httplib0.11 libssl3 \
 && apt-get clean && rm -rf /var/lib/apt/lists/*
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
