# metachron daemon image (docs/service.md "Dockerfile", docs/service.md in this repository).
#
# Build stage: Debian bookworm with the build's packages (scripts/setup.sh's base list, which
# .ci/run installs too, with the tests' extras: one list, so the image and CI cannot drift apart).
# Runtime stage: the two binaries plus the runtime libraries of those packages, a non-root
# user, and a volume for the data directory (jobs survive container restarts).
#
#   docker build -t metachron .
#   docker run -d -p 50051:50051 -v metachron-data:/data metachron
#   metachron submit spec.json --server HOST:50051
#
# Inside a container the daemon must listen on all interfaces to be reachable, which is why the
# default command says 0.0.0.0; give it a token (and TLS) before exposing it beyond a trusted
# network, e.g. -v $PWD/secrets:/secrets:ro ... --token-file /secrets/token.
# Reference data (../shared/reference) is not part of the image: mount it and pass
# --allowed-data-dir if specs name data files by path.

FROM debian:bookworm AS build
COPY scripts/setup.sh /tmp/setup.sh
RUN /tmp/setup.sh && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
RUN cmake -S . -B build -DCMAKE_BUILD_TYPE=Release \
 && cmake --build build -j"$(nproc)" --target metachron metachrond \
 && install -D -m 0755 build/clients/cli/metachron /out/bin/metachron \
 && install -D -m 0755 build/server/metachrond /out/bin/metachrond \
 && cp -r examples /out/examples

FROM debian:bookworm-slim AS runtime
# Runtime libraries of the build packages: gRPC 1.51 (with reflection), protobuf 3.21,
# spdlog 1.10 + fmt 9, OpenMP, SQLite, libpq (a pool's PostgreSQL store, deploy/), OpenSSL.
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      libgrpc++1.51 libgrpc29 libprotobuf32 libspdlog1.10 libfmt9 libgomp1 libsqlite3-0 libpq5 libssl3 ca-certificates \
 && rm -rf /var/lib/apt/lists/*
RUN useradd --system --create-home --home-dir /home/metachron --uid 10001 metachron \
 && mkdir -p /data && chown metachron:metachron /data
COPY --from=build /out/bin/ /usr/local/bin/
COPY --from=build /out/examples/ /usr/local/share/metachron/examples/
USER metachron
WORKDIR /data
VOLUME ["/data"]
EXPOSE 50051
# SIGTERM (docker stop) drains: running jobs checkpoint and resume when the container restarts.
STOPSIGNAL SIGTERM
ENTRYPOINT ["metachrond"]
CMD ["--listen", "0.0.0.0:50051", "--data-dir", "/data"]
