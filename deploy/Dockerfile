# syntax=docker/dockerfile:1
# smoke-server image: a build stage with the project's Debian 12 toolchain, and a runtime stage
# with only the shared libraries the binaries load, a non-root user and smoke-server as the
# entrypoint. Build from the repository root (the context; .dockerignore keeps builds out):
#
#   docker build -f deploy/Dockerfile -t smoke-server:0.1.0 .
#
# Run (TLS and tokens mounted as files; see docs/deploy.md for making them):
#
#   docker run --rm -p 50051:50051 -p 9464:9464 \
#     -v "$PWD/secrets/tls:/etc/smoke/tls:ro" -v "$PWD/secrets/tokens:/etc/smoke/tokens:ro" \
#     smoke-server:0.1.0
#
# Arguments after the image name replace CMD (the flags) and keep the entrypoint; `--help`
# lists them. GPU: with the NVIDIA container toolkit, `docker run --gpus all` (the image asks
# for the "graphics" driver capability, which brings the NVIDIA EGL vendor library); without a
# GPU, --backend auto runs the cpu backend and --backend gpu runs on Mesa's llvmpipe.

FROM debian:12 AS build
# The same package list as the README's set-up (scripts/install-deps.sh is the one place it is
# kept); this layer is cached until that script changes.
COPY scripts/install-deps.sh /src/scripts/install-deps.sh
RUN bash /src/scripts/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . /src
RUN cmake -S /src -B /build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DSMOKE_BUILD_TESTS=OFF -DSMOKE_BUILD_BENCH=OFF \
 && cmake --build /build --target smoke-server smoke-sim \
 && install -D -m 0755 -s /build/server/service/smoke-server /out/usr/local/bin/smoke-server \
 && install -D -m 0755 -s /build/server/tools/smoke-sim /out/usr/local/bin/smoke-sim \
 && install -D -m 0755 /src/deploy/health/smoke_health.py /out/usr/local/bin/smoke-health \
 && install -D -m 0644 -t /out/usr/share/smoke/scenarios /src/scenarios/*.textproto \
      /src/scenarios/*.obj

FROM debian:12-slim AS runtime
# Runtime libraries only: gRPC, protobuf, Abseil, zstd, libspng (smoke-sim), assimp (mesh
# geometry in scenarios), EGL + GLES through glvnd with Mesa as the fallback vendor (llvmpipe),
# and python3-grpcio for smoke-health.
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      libgrpc++1.51 libprotobuf32 libabsl20220623 libzstd1 libspng0 libassimp5 \
      libegl1 libgles2 libegl-mesa0 libgl1-mesa-dri \
      python3-minimal python3-grpcio \
 && rm -rf /var/lib/apt/lists/* \
 && groupadd --system --gid 10001 smoke \
 && useradd --system --uid 10001 --gid smoke --home-dir /var/lib/smoke --create-home \
      --shell /usr/sbin/nologin smoke \
 && install -d -m 0750 -o smoke -g smoke /etc/smoke /etc/smoke/tls /etc/smoke/tokens
COPY --from=build /out/ /

ENV NVIDIA_DRIVER_CAPABILITIES=compute,utility,graphics \
    SMOKE_HEALTH_SERVER=127.0.0.1:50051 \
    SMOKE_HEALTH_TLS_CA_FILE=/etc/smoke/tls/ca.crt \
    SMOKE_HEALTH_TLS_SERVER_NAME=smoke-server
USER 10001:10001
WORKDIR /var/lib/smoke
# 50051: gRPC (smoke.v1.SmokeService, grpc.health.v1, reflection); 9464: Prometheus /metrics.
EXPOSE 50051 9464
# One grpc.health.v1 call over TLS on loopback; SERVING exits 0. The server's certificate must
# name SMOKE_HEALTH_TLS_SERVER_NAME and be signed by SMOKE_HEALTH_TLS_CA_FILE (override both
# with -e). It turns unhealthy as soon as SIGTERM starts the graceful shutdown.
HEALTHCHECK --interval=15s --timeout=5s --start-period=10s --retries=3 \
  CMD ["/usr/local/bin/smoke-health", "check"]
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/smoke-server"]
CMD ["--listen=0.0.0.0:50051", "--metrics_address=0.0.0.0", "--metrics_port=9464", \
     "--tls_cert_file=/etc/smoke/tls/tls.crt", "--tls_key_file=/etc/smoke/tls/tls.key", \
     "--token_file=/etc/smoke/tokens/tokens.txt"]
