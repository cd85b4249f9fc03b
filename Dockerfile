# rotordem serve in a container.
#
#   docker build -t rotordem .
#   docker run -d --name rotordem -p 127.0.0.1:8080:8080 -v rotordem-data:/data \
#     -v "$PWD/tokens.json:/run/secrets/rotordem_tokens:ro" \
#     rotordem --tokens /run/secrets/rotordem_tokens [--workers 4 ...]
#   docker stop -t 40 rotordem        # SIGTERM: drains (drain_grace 30 s + 5 s for requests)
#
# Publishing safely: the server listens on 0.0.0.0 inside the container, which is not loopback,
# so it refuses to start without API tokens: mount a tokens file (SHA-256 of each token, made
# with `rotordem token-hash --generate`; README "Tokens and scopes") as a secret and pass
# --tokens, or pass --insecure-no-auth only when a proxy in front authenticates every request.
# The server speaks plain HTTP: publish the port on loopback or a private network and put a
# TLS-terminating reverse proxy in front, so tokens never cross a network in clear. Browser
# pages on other origins need --cors-origins (their exact origins). /livez and /readyz need no
# token (the HEALTHCHECK below); /metrics needs an admin token.
#
# Two stages: a Debian bookworm build stage with the -dev packages (the same Debian packages as
# scripts/install_deps.sh, without the test ones; nodejs and npm build the dashboard, which is
# embedded in the binary), and a bookworm-slim runtime stage with only
# the shared libraries the binary links (HDF5 C, C++ and high-level, SQLite, zlib, libstdc++; apt brings their own
# dependencies). The server runs as PID 1 (exec form, no shell): it receives SIGTERM itself and
# drains. It runs as an unprivileged user; its data (job store and result files) live in the
# /data volume, so a new container with the same volume serves the finished jobs and re-runs the
# interrupted ones. Extra `docker run` arguments are appended to the serve command line.
#
# Builders: `RUN --mount=type=cache` needs BuildKit (Docker 23+ by default, or DOCKER_BUILDKIT=1)
# or podman/buildah 4+. Without a registry (these test machines), podman builds it once the two
# Debian base images exist locally: tests/container/base_images.sh and deploy/README.md.
#
# HEALTHCHECK: `rotordem healthcheck` (a GET /livez with a deadline, built into the binary)
# rather than curl: the runtime image needs no HTTP client program, and the check cannot hang.

FROM debian:bookworm AS build
ARG DEBIAN_FRONTEND=noninteractive
# SUNDIALS: the server links only libsundials_cvodes (stiff/CMakeLists.txt: CVODE plus forward
# sensitivity, for bdf's Lyapunov exponent), but Debian's
# libsundials-dev depends on every SUNDIALS module and their MPI, PETSc, hypre and Fortran
# development packages (about 500 packages, most of this stage's download). The stage installs
# the CVODES runtime library and unpacks only the headers and the linker symlink of
# libsundials-dev (the same source version; the headers need no MPI: sundials_config.h is
# self-contained), so the build is identical and the stage several minutes cheaper.
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      build-essential cmake ninja-build pkg-config \
      libeigen3-dev libboost1.81-dev nlohmann-json3-dev libhdf5-dev libsqlite3-dev zlib1g-dev \
      libsundials-cvodes6 libhiredis-dev nodejs npm ccache \
 && cd /tmp && apt-get download libsundials-dev \
 && dpkg-deb -x libsundials-dev_*.deb /tmp/sundials \
 && cp -a /tmp/sundials/usr/include/. /usr/include/ \
 && multiarch=$(dpkg-architecture -qDEB_HOST_MULTIARCH) \
 && cp -a /tmp/sundials/usr/lib/$multiarch/libsundials_cvodes.so /usr/lib/$multiarch/ \
 && rm -rf /tmp/sundials /tmp/libsundials-dev_*.deb /var/lib/apt/lists/*
WORKDIR /src
COPY . .
# ccache and npm's download cache live in build cache mounts (BuildKit and podman/buildah keep
# them between builds, outside every image layer): a rebuild after a source change recompiles
# only the changed translation units instead of the whole server (tests/container measures both).
RUN --mount=type=cache,id=rotordem-ccache,target=/ccache \
    --mount=type=cache,id=rotordem-npm,target=/root/.npm \
    export CCACHE_DIR=/ccache CCACHE_MAXSIZE=2G \
 && cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DROTORDEM_BUILD_TESTS=OFF \
      -DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache \
 && cmake --build /build --target rotordem \
 && { ccache --show-stats | grep -E 'Hits|Misses' || true; } \
 && install -D -m 0755 /build/server/rotordem /out/rotordem \
 && strip /out/rotordem \
 && rm -rf /build

FROM debian:bookworm-slim AS runtime
ARG DEBIAN_FRONTEND=noninteractive
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libhdf5-103-1 libhdf5-cpp-103-1 libhdf5-hl-100 libsqlite3-0 libsundials-cvodes6 libhiredis0.14 libstdc++6 zlib1g \
 && rm -rf /var/lib/apt/lists/*
RUN groupadd --system --gid 10001 rotordem \
 && useradd --system --uid 10001 --gid rotordem --home-dir /data --no-create-home \
      --shell /usr/sbin/nologin rotordem \
 && mkdir -p /data \
 && chown rotordem:rotordem /data
COPY --from=build /out/rotordem /usr/local/bin/rotordem
COPY api/examples /usr/local/share/rotordem/examples
USER rotordem:rotordem
WORKDIR /data
VOLUME ["/data"]
EXPOSE 8080
STOPSIGNAL SIGTERM
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 \
  CMD ["/usr/local/bin/rotordem", "healthcheck", "--listen", "127.0.0.1:8080", "--timeout", "3"]
ENTRYPOINT ["/usr/local/bin/rotordem", "serve", "--listen", "0.0.0.0:8080", "--data", "/data"]
