#!/usr/bin/env bash
# Polls a job until it has finished, printing its state and progress when they change.
#
#   clients/curl/poll.sh JOB_ID [INTERVAL_SECONDS]       default interval: 2
#
# Each poll sends the last ETag in If-None-Match: while the job does not change the server
# answers 304 Not Modified with no body. Exit status 0 when the job succeeded, 1 when it failed
# or was cancelled (the job is then printed on stderr), 2 on an HTTP error.
set -euo pipefail
url="${ROTORDEM_URL:-http://127.0.0.1:8080}"
id="${1:?usage: poll.sh JOB_ID [INTERVAL_SECONDS]}"
interval="${2:-2}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

etag=""
state=""
while true; do
  status="$(curl -sS -o "$tmp/new" -D "$tmp/headers" -w '%{http_code}' \
    ${etag:+-H "If-None-Match: $etag"} "$url/v1/jobs/$id")"
  case "$status" in
    200)
      mv "$tmp/new" "$tmp/job"
      etag="$(tr -d '\r' < "$tmp/headers" | sed -n 's/^[Ee][Tt][Aa][Gg]: *//p')"
      state="$(grep -o '"state":"[a-z]*"' "$tmp/job" | head -n 1 | cut -d'"' -f4)"
      done_speeds="$(grep -o '"speeds_done":[0-9]*' "$tmp/job" | cut -d: -f2)"
      total="$(grep -o '"speeds_total":[0-9]*' "$tmp/job" | cut -d: -f2)"
      echo "$id: $state, $done_speeds/$total speeds"
      ;;
    304) ;;  # unchanged since the last poll
    *)
      echo "poll: HTTP $status" >&2
      cat "$tmp/new" >&2
      echo >&2
      exit 2
      ;;
  esac
  case "$state" in
    succeeded) exit 0 ;;
    failed | cancelled)
      cat "$tmp/job" >&2
      echo >&2
      exit 1
      ;;
  esac
  sleep "$interval"
done
