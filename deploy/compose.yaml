# rotordem serve with Docker Compose: `docker compose -f deploy/compose.yaml up -d --build`.
# The job store and results live in the named volume `rotordem-data`; the options come from
# deploy/rotordem.json (flags after the image's entrypoint override it).
services:
  rotordem:
    build:
      context: ..
      dockerfile: Dockerfile
    image: rotordem:latest
    command: ["--config", "/etc/rotordem/rotordem.json"]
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
