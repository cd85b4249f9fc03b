#!/usr/bin/env bash
# Downloads a finished job's results: the JSON summary (every speed, with links to its series)
# and the whole job as one HDF5 file (streamed by the server).
#
#   clients/curl/download.sh JOB_ID [DIR]      default DIR: .
#
# Writes DIR/JOB_ID.json and DIR/JOB_ID.h5. An interrupted HDF5 download can be resumed with
# `curl -C - -o DIR/JOB_ID.h5 $ROTORDEM_URL/v1/jobs/JOB_ID/result.h5` (the server takes Range).
set -euo pipefail
url="${ROTORDEM_URL:-http://127.0.0.1:8080}"
id="${1:?usage: download.sh JOB_ID [DIR]}"
dir="${2:-.}"
mkdir -p "$dir"
curl -sS --fail-with-body -o "$dir/$id.json" "$url/v1/jobs/$id/result"
curl -sS --fail-with-body -o "$dir/$id.h5" "$url/v1/jobs/$id/result.h5"
echo "$dir/$id.json"
echo "$dir/$id.h5"
