#!/usr/bin/env bash
# Submits a job document to rotordem serve and prints the new job's id on stdout.
#
#   clients/curl/submit.sh [JOB.json]        default: api/examples/adiletta_sweep.json
#
# ROTORDEM_URL (default http://127.0.0.1:8080) is the server; IDEMPOTENCY_KEY, when set, is sent
# as Idempotency-Key (a retry with the same key and document returns the same job).
# On an error the problem (application/problem+json) is printed on stderr and the exit status
# is 1.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
url="${ROTORDEM_URL:-http://127.0.0.1:8080}"
job="${1:-$here/../../api/examples/adiletta_sweep.json}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

status="$(curl -sS -o "$tmp/body" -D "$tmp/headers" -w '%{http_code}' \
  -H 'Content-Type: application/json' \
  ${IDEMPOTENCY_KEY:+-H "Idempotency-Key: $IDEMPOTENCY_KEY"} \
  --data-binary "@$job" "$url/v1/jobs")"
if [ "$status" != 202 ] && [ "$status" != 200 ]; then
  echo "submit: HTTP $status" >&2
  cat "$tmp/body" >&2
  echo >&2
  exit 1
fi
# Location: /v1/jobs/<id>
tr -d '\r' < "$tmp/headers" | sed -n 's|^[Ll]ocation: */v1/jobs/||p'
