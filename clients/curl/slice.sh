#!/usr/bin/env bash
# Prints a slice of one speed's series as JSON (columnar arrays with units).
#
#   clients/curl/slice.sh JOB_ID K orbit|poincare|contact-forces [QUERY]
#
# K is the speed index (0 = the first speed run). QUERY is e.g.
# "element=journal_left&start=0&count=1000&stride=10"; the server caps the samples of one
# response (its max_points) and gives links.next to continue.
set -euo pipefail
url="${ROTORDEM_URL:-http://127.0.0.1:8080}"
id="${1:?usage: slice.sh JOB_ID K SERIES [QUERY]}"
k="${2:?usage: slice.sh JOB_ID K SERIES [QUERY]}"
series="${3:?usage: slice.sh JOB_ID K SERIES [QUERY]}"
query="${4:-}"
curl -sS --fail-with-body "$url/v1/jobs/$id/speeds/$k/$series${query:+?$query}"
echo
