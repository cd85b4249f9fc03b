#!/usr/bin/env bash
# The main job on the embedded defaults, end to end: install, build the `rotordem` binary only
# (Release, no test targets, in build/example), start `rotordem serve` (SQLite job store and
# results under ./rotordem-data, nothing else running), submit the bundled Adiletta sweep
# (api/examples/adiletta_sweep.json) through the HTTP API, print the dashboard's URL (open it to
# watch the bifurcation diagram fill in), poll the job, download the JSON summary and the HDF5
# file, draw the bifurcation diagram and Poincare sections. On a terminal the server then keeps
# serving the dashboard until Enter or Ctrl-C; otherwise it is stopped.
#
#   scripts/run_example.sh [JOB.json]      results in ./results/, the server log in ./results/serve.log
#
# ROTORDEM_PORT (default 8080) is the loopback port.
set -euo pipefail
cd "$(dirname "$0")/.."
job="${1:-api/examples/adiletta_sweep.json}"
port="${ROTORDEM_PORT:-8080}"
export ROTORDEM_URL="http://127.0.0.1:$port"

scripts/install_deps.sh
dir=build/example
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release -DROTORDEM_BUILD_TESTS=OFF >&2
cmake --build "$dir" -j"$(nproc)" --target rotordem >&2
mkdir -p results

"$dir/server/rotordem" serve --listen "127.0.0.1:$port" --data rotordem-data > results/serve.log 2>&1 &
server=$!
trap 'kill -TERM "$server" 2>/dev/null; wait "$server" 2>/dev/null || true' EXIT
for _ in $(seq 1 100); do
  curl -sf "$ROTORDEM_URL/readyz" >/dev/null 2>&1 && break
  if ! kill -0 "$server" 2>/dev/null; then
    echo "run_example: the server did not start:" >&2
    cat results/serve.log >&2
    exit 1
  fi
  sleep 0.1
done
echo "server ready at $ROTORDEM_URL (pid $server)"

id=$(clients/curl/submit.sh "$job")
echo "submitted $job as job $id"
if curl -sf -o /dev/null "$ROTORDEM_URL/"; then
  echo "dashboard: $ROTORDEM_URL/?job=$id   (open it in a browser: the diagram fills in as speeds finish)"
else
  echo "dashboard: not in this build ($ROTORDEM_URL/ says why); the API is at $ROTORDEM_URL/v1/jobs"
fi
clients/curl/poll.sh "$id" 1
clients/curl/download.sh "$id" results
/usr/bin/python3 clients/plot_sweep.py "results/$id.h5" --out-dir "results/$id-plots" \
  --speeds 3000,4600,5000,5400,6000,6080,8000
/usr/bin/python3 - "results/$id.json" <<'PY'
import collections, json, sys
doc = json.load(open(sys.argv[1]))
speeds = doc["speeds"]
counts = collections.Counter(s["regime"] for s in speeds)
print(f"{len(speeds)} speeds classified: " + ", ".join(f"{r} x{n}" for r, n in counts.most_common()))
prev = None
for s in speeds:
    if s["regime"] != prev:
        print(f"  from {s['rpm']:.0f} rpm: {s['regime']}")
        prev = s["regime"]
PY
echo "results: results/$id.json, results/$id.h5, results/$id-plots/*.png"
if [ -t 0 ] && [ -t 1 ]; then
  echo "the server keeps serving the dashboard at $ROTORDEM_URL/?job=$id; press Enter (or Ctrl-C) to stop it"
  read -r _ || true
fi
