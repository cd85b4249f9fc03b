# rotordem with Docker Compose: one API node, Redis, and any number of workers.
#
#   docker compose -f deploy/compose.yaml up -d --build                 # 1 worker
#   docker compose -f deploy/compose.yaml up -d --scale worker=8        # 8 workers
#   ROTORDEM_WORKERS=8 podman-compose -f deploy/compose.yaml up -d      # podman-compose 1.0.3
#                                                                       # ignores --scale: replicas
#
# - api: `rotordem serve --broker redis://redis:6379/0`. It keeps the job store (SQLite) and the
#   result files in the volume `rotordem-data`, splits each job into shards on the Redis stream
#   and merges the workers' results; it does not simulate itself. Its port is published on
#   loopback only: put a TLS-terminating reverse proxy in front (bearer tokens must not cross a
#   network in clear). Options: deploy/rotordem.json (flags after the entrypoint override it).
# - worker: `rotordem worker`, scalable: no published port, no volume (results go back to the API
#   over HTTP), nothing written to disk. Each runs one shard at a time on --threads threads:
#   run about one worker per core of the host (or fewer workers with more threads).
# - redis: Redis 7 with append-only persistence in the volume `redis-data` (not needed for
#   correctness: the API publishes missing shards again to a Redis that came back empty). No
#   published port; it listens only on the compose network. ROTORDEM_REDIS_IMAGE picks another
#   image (tests/container builds a local stand-in from Debian's redis-server: no registry there).
#
# Secrets (create both before `up`; never commit them):
#   t=$(rotordem token-hash --generate | head -n1); w=$(rotordem token-hash --generate | head -n1)
#   printf '{"tokens": [{"name": "lab", "scopes": ["read", "submit"], "sha256": "%s"},\n' \
#     "$(printf %s "$t" | sha256sum | cut -d' ' -f1)" > deploy/tokens.json
#   printf '  {"name": "worker", "scopes": ["worker"], "sha256": "%s"}]}\n' \
#     "$(printf %s "$w" | sha256sum | cut -d' ' -f1)" >> deploy/tokens.json
#   printf %s "$w" > deploy/worker_token; echo "lab token: $t"
#   chmod 0644 deploy/tokens.json deploy/worker_token  # read by uid 10001 in the containers
# tokens.json holds only hashes (the API reads it); worker_token is the workers' plain token
# (scope `worker`: it may only upload results). Both are mounted as compose secrets.
#
# Health checks are written in the string (shell) form: podman-compose 1.0.3 mishandles the list
# form (it joins CMD's words into one and, for a service with replicas, fails on the second).
#
# Every container runs unprivileged on a read-only root filesystem with no capabilities. The
# ulimits are explicit because podman's defaults can exceed a host's hard limits (setrlimit then
# fails at start); 16384 open files is ample for the API's connections.
name: rotordem

x-hardening: &hardening
  read_only: true
  tmpfs:
    - /tmp
  security_opt:
    - no-new-privileges:true
  cap_drop: [ALL]
  ulimits:
    nofile: {soft: 16384, hard: 16384}
    nproc: {soft: 4096, hard: 4096}

services:
  redis:
    <<: *hardening
    image: ${ROTORDEM_REDIS_IMAGE:-docker.io/library/redis:7.0-bookworm}
    user: "999:999"             # the redis user of the official image (and of the test stand-in)
    # protected-mode off: Redis is reachable only on the compose network (no published port).
    # noeviction: a full Redis refuses new shards (the API retries) instead of dropping queued ones.
    command: ["redis-server", "--bind", "0.0.0.0", "--port", "6379", "--protected-mode", "no",
              "--dir", "/data", "--appendonly", "yes", "--save", "",
              "--maxmemory", "256mb", "--maxmemory-policy", "noeviction"]
    volumes:
      - redis-data:/data
    healthcheck:
      test: "redis-cli -p 6379 ping | grep -qx PONG"
      interval: 10s
      timeout: 3s
      start_period: 5s
      retries: 3
    restart: unless-stopped
    stop_grace_period: 10s
    deploy:
      resources:
        limits: {cpus: "0.5", memory: 512M}
        reservations: {memory: 64M}

  api:
    <<: *hardening
    build:
      context: ..
      dockerfile: Dockerfile
    image: ${ROTORDEM_IMAGE:-localhost/rotordem:latest}
    command: ["--config", "/etc/rotordem/rotordem.json",
              "--tokens", "/run/secrets/rotordem_tokens",
              "--broker", "redis://redis:6379/0"]
    secrets:
      - rotordem_tokens
    ports:
      - "127.0.0.1:${ROTORDEM_API_PORT:-8080}:8080"   # loopback only; a TLS proxy in front for more
    volumes:
      - rotordem-data:/data
      # A bind mount rather than a compose `configs:` entry: podman-compose 1.0.3 ignores
      # `configs:` (the file would silently be missing); both behave the same for one host.
      - ./rotordem.json:/etc/rotordem/rotordem.json:ro
    depends_on:
      redis:
        condition: service_healthy
    # The image's own HEALTHCHECK (GET /livez with a deadline), more often than its 30 s so that
    # the workers' depends_on is released quickly.
    healthcheck:
      test: "exec /usr/local/bin/rotordem healthcheck --listen 127.0.0.1:8080 --timeout 3"
      interval: 10s
      timeout: 5s
      start_period: 10s
      retries: 3
    # SIGTERM drains: running jobs get drain_grace (rotordem.json) seconds, requests in flight
    # up to 5 s more; past that SIGKILL (the jobs then run again at the next start).
    stop_signal: SIGTERM
    stop_grace_period: 40s
    restart: unless-stopped
    deploy:
      resources:
        limits: {cpus: "1.0", memory: 1G}
        reservations: {memory: 128M}

  worker:
    <<: *hardening
    image: ${ROTORDEM_IMAGE:-localhost/rotordem:latest}
    entrypoint: ["/usr/local/bin/rotordem", "worker"]
    command: ["--threads", "1"]
    environment:
      ROTORDEM_BROKER: redis://redis:6379/0
      ROTORDEM_API: http://api:8080
      ROTORDEM_TOKEN_FILE: /run/secrets/rotordem_worker_token
    secrets:
      - rotordem_worker_token
    depends_on:
      redis:
        condition: service_healthy
      api:
        condition: service_healthy
    # Healthy when Redis answers and this worker's own heartbeat is fresh. The worker's default
    # consumer name is "<hostname>-<pid>", and it is PID 1 in its container.
    healthcheck:
      test: "exec /usr/local/bin/rotordem worker --check --name \"$$(hostname)-1\""
      interval: 15s
      timeout: 5s
      start_period: 10s
      retries: 3
    # SIGTERM: the worker takes no new shard and finishes (or leaves pending, for another
    # worker after the visibility timeout) the one it runs.
    stop_signal: SIGTERM
    stop_grace_period: 30s
    restart: unless-stopped
    deploy:
      replicas: ${ROTORDEM_WORKERS:-1}
      resources:
        limits: {cpus: "1.0", memory: 1G}
        reservations: {memory: 128M}

volumes:
  rotordem-data:
  redis-data:

secrets:
  rotordem_tokens:
    file: ./tokens.json
  rotordem_worker_token:
    file: ./worker_token
