# metachron container image (docs/service.md "Dockerfile").
#
# Build stage: Debian bookworm with exactly CI's packages (scripts/setup.sh, run by .ci/run too).
# Runtime stage: the binaries plus their shared libraries, a non-root user, a data volume.
# The daemon `metachrond` is a later issue; until it exists the entrypoint is the CLI
# (`docker run IMAGE run /data/spec.json --out /data/out`). Swap the ENTRYPOINT for
# metachrond --listen 0.0.0.0:50051 --data-dir /data when the server lands.
#
# Reference data (../shared/reference) is not part of the image: mount it if a spec needs it.

FROM debian:bookworm AS build
COPY scripts/setup.sh /tmp/setup.sh
RUN /tmp/setup.sh && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
RUN cmake -S . -B build -DCMAKE_BUILD_TYPE=Release \
 && cmake --build build -j"$(nproc)" --target metachron \
 && install -D -m 0755 build/clients/cli/metachron /out/bin/metachron \
 && cp -r examples /out/examples

FROM debian:bookworm-slim AS runtime
# Runtime libraries of the packages above (protobuf 3.21, spdlog 1.10 + fmt 9, OpenMP, gRPC 1.51,
# SQLite), so the daemon can land without changing this stage.
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      libprotobuf32 libspdlog1.10 libfmt9 libgomp1 libgrpc++1.51 libsqlite3-0 \
 && rm -rf /var/lib/apt/lists/*
RUN useradd --system --create-home --home-dir /home/metachron --uid 10001 metachron \
 && mkdir -p /data && chown metachron:metachron /data
COPY --from=build /out/bin/ /usr/local/bin/
COPY --from=build /out/examples/ /usr/local/share/metachron/examples/
USER metachron
WORKDIR /data
VOLUME ["/data"]
ENTRYPOINT ["metachron"]
CMD ["--help"]
