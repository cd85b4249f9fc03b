#!/usr/bin/env bash
# Runs the README's curl examples (clients/curl/*.sh), exactly as a user would, against a test
# server on a free loopback port: submit, poll (ETag/304), download the JSON and the HDF5 file,
# read a slice. The job is the bundled Adiletta sweep cut to two speeds (the whole sweep runs
# for minutes). Bounded in time; the server is stopped with SIGTERM (it must exit 0) or killed.
#
#   tests/server/readme_examples_test.sh ROTORDEM_BINARY SOURCE_DIR [PYTHON]
set -euo pipefail
bin="${1:?usage: readme_examples_test.sh ROTORDEM_BINARY SOURCE_DIR [PYTHON]}"
src="${2:?usage: readme_examples_test.sh ROTORDEM_BINARY SOURCE_DIR [PYTHON]}"
python="${3:-python3}"
tmp="$(mktemp -d)"
server_pid=""
cleanup() {
  if [ -n "$server_pid" ] && kill -0 "$server_pid" 2>/dev/null; then kill -9 "$server_pid"; fi
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
  echo "readme examples: FAILED: $*" >&2
  echo "---- server log ----" >&2
  cat "$tmp/server.log" >&2 || true
  exit 1
}

"$bin" serve --listen 127.0.0.1:0 --data "$tmp/data" --workers 1 \
  > "$tmp/server.out" 2> "$tmp/server.log" &
server_pid=$!
for _ in $(seq 200); do
  grep -q "listening on http://" "$tmp/server.out" && break
  sleep 0.1
done
ROTORDEM_URL="$(sed -n 's/^rotordem serve: listening on //p' "$tmp/server.out")"
[ -n "$ROTORDEM_URL" ] || fail "the server did not start"
export ROTORDEM_URL

PYTHONPATH="$src/tests/server" "$python" -c \
  'import harness, json; print(json.dumps(harness.adiletta_job("readme")))' > "$tmp/job.json"

id="$(timeout 30 "$src/clients/curl/submit.sh" "$tmp/job.json")" || fail "submit.sh"
[[ "$id" =~ ^[0-9a-f]{32}$ ]] || fail "submit.sh printed \"$id\", not a job id"
# The same document with the same Idempotency-Key is the same job.
again="$(IDEMPOTENCY_KEY=readme-1 timeout 30 "$src/clients/curl/submit.sh" "$tmp/job.json")"
again2="$(IDEMPOTENCY_KEY=readme-1 timeout 30 "$src/clients/curl/submit.sh" "$tmp/job.json")"
[ "$again" = "$again2" ] || fail "Idempotency-Key gave two jobs: $again $again2"

timeout 120 "$src/clients/curl/poll.sh" "$id" 0.2 > "$tmp/poll.out" || fail "poll.sh"
grep -q "$id: succeeded, 2/2 speeds" "$tmp/poll.out" || fail "poll.sh: $(cat "$tmp/poll.out")"
timeout 120 "$src/clients/curl/poll.sh" "$again" 0.2 > /dev/null || fail "poll.sh $again"

timeout 60 "$src/clients/curl/download.sh" "$id" "$tmp/results" > "$tmp/download.out" \
  || fail "download.sh"
[ -s "$tmp/results/$id.json" ] || fail "no JSON summary"
[ -s "$tmp/results/$id.h5" ] || fail "no HDF5 file"
grep -q '"rpm":3500.0' "$tmp/results/$id.json" || fail "the summary lacks the 3500 rpm speed"
if "$python" -c 'import h5py' 2>/dev/null; then
  "$python" - "$tmp/results/$id.h5" <<'PY' || fail "the HDF5 file does not read back"
import sys, h5py
with h5py.File(sys.argv[1], "r") as f:
    assert f.attrs["format"] == "rotordem-results", dict(f.attrs)
    assert sorted(f["runs"]) == ["0", "1"], list(f["runs"])
PY
fi

timeout 30 "$src/clients/curl/slice.sh" "$id" 0 orbit "element=journal_left&count=5&stride=2" \
  > "$tmp/slice.json" || fail "slice.sh"
"$python" - "$tmp/slice.json" <<'PY' || fail "slice.sh output"
import json, sys
doc = json.load(open(sys.argv[1]))
assert doc["series"]["journal_left"]["count"] == 5, doc
assert doc["series"]["journal_left"]["columns"]["x"]["unit"] == "m", doc
PY
# An error is a problem on stderr and exit status 1.
if timeout 30 "$src/clients/curl/submit.sh" "$src/api/examples/invalid/job_sweep_step_zero.json" \
  2> "$tmp/problem.out"; then
  fail "submit.sh accepted an invalid job"
fi
grep -q '/sweep/range_rpm/step' "$tmp/problem.out" || fail "no pointer in $(cat "$tmp/problem.out")"

kill -TERM "$server_pid"
status=0
wait "$server_pid" || status=$?
server_pid=""
[ "$status" = 0 ] || fail "the server exited $status after SIGTERM"
echo "readme examples: 1 passed, 0 failed"
