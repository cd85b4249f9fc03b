# rotordem serve with Docker Compose: `docker compose -f deploy/compose.yaml up -d --build`.
# The job store and results live in the named volume `rotordem-data`; the options come from
# deploy/rotordem.json (flags after the image's entrypoint override it).
#
# API tokens (required: the server listens on 0.0.0.0 in the container and refuses to start
# without them): create deploy/tokens.json before `up`, holding only hashes, e.g.
#   t=$(rotordem token-hash --generate | tee /dev/stderr | head -n1)   # keep the printed token
#   printf '{"tokens": [{"name": "lab", "scopes": ["read", "submit"], "sha256": "%s"}]}\n' \
#     "$(printf %s "$t" | sha256sum | cut -d' ' -f1)" > deploy/tokens.json
#   chmod 0644 deploy/tokens.json        # read by uid 10001 in the container; hashes only
# It is mounted as a compose secret at /run/secrets/rotordem_tokens. Publish through a
# TLS-terminating reverse proxy (the port below is bound to loopback only): bearer tokens must
# not cross a network in clear. Add the proxy's public origin to "cors_origins" in
# rotordem.json when browser pages on other origins call the API.
services:
  rotordem:
    build:
      context: ..
      dockerfile: Dockerfile
    image: rotordem:latest
    command: ["--config", "/etc/rotordem/rotordem.json",
              "--tokens", "/run/secrets/rotordem_tokens"]
    secrets:
      - rotordem_tokens
    ports:
      - "127.0.0.1:8080:8080"   # loopback only; put a TLS-terminating proxy in front for more
    volumes:
      - rotordem-data:/data
      - ./rotordem.json:/etc/rotordem/rotordem.json:ro
    # SIGTERM drains: running jobs get drain_grace (rotordem.json) seconds, requests in flight
    # up to 5 s more; past that Docker sends SIGKILL (jobs are then re-run at the next start).
    stop_signal: SIGTERM
    stop_grace_period: 40s
    restart: unless-stopped
    read_only: true            # everything the server writes is under /data
    tmpfs:
      - /tmp
    security_opt:
      - no-new-privileges:true
    cap_drop: [ALL]

volumes:
  rotordem-data:

secrets:
  rotordem_tokens:
    file: ./tokens.json
