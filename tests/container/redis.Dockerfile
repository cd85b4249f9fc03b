# A local stand-in for the official Redis image (docker.io/library/redis:7.0-bookworm) that
# deploy/compose.yaml uses: no image registry is reachable from the test machines, so
# tests/container/test_compose.py builds this from Debian's redis-server 7.0 and passes it to
# compose as ROTORDEM_REDIS_IMAGE. Like the official image: the redis user is uid/gid 999, the
# data directory is the volume /data, and `redis-server`, `redis-cli` and /bin/sh are on PATH.
FROM debian:bookworm-slim
ARG DEBIAN_FRONTEND=noninteractive
RUN groupadd --system --gid 999 redis \
 && useradd --system --uid 999 --gid redis --home-dir /data --no-create-home \
      --shell /usr/sbin/nologin redis \
 && apt-get update \
 && apt-get install -y --no-install-recommends redis-server \
 && rm -rf /var/lib/apt/lists/* \
 && mkdir -p /data \
 && chown redis:redis /data
USER redis:redis
WORKDIR /data
VOLUME ["/data"]
EXPOSE 6379
CMD ["redis-server", "--bind", "0.0.0.0", "--protected-mode", "no", "--dir", "/data"]
