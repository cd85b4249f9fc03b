#!/usr/bin/env bash
# Runs the README's curl examples against a test server on a free loopback port: the fenced block
# under "### Submit, poll, download" in README.md, line for line, with two substitutions only:
# the server's address (http://127.0.0.1:8080 -> the test port) and the job (the bundled Adiletta
# sweep cut to two speeds: the whole sweep runs for 20 s or more). Then the output of every step
# is checked: the job id and the plain curl replay of it (200, not a second job), the 304 on an unchanged ETag, the JSON summary and the HDF5
# files read back, the slice, the 409 of cancelling a finished job, the 204 of the delete. Also:
# Idempotency-Key replays and an invalid job's problem. Bounded in time; the server is stopped
# with SIGTERM (it must exit 0) or killed.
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

# The README's block, extracted and run as a user pastes it (from a directory of their own).
awk '/^### Submit, poll, download/ {sec = 1; next}
     sec && /^```sh/ {inblock = 1; next}
     inblock && /^```/ {exit}
     inblock {print}' "$src/README.md" > "$tmp/readme_block.sh"
[ "$(wc -l < "$tmp/readme_block.sh")" -gt 10 ] || fail "no curl block in README.md"
grep -q 'api/examples/adiletta_sweep.json' "$tmp/readme_block.sh" || fail "the block does not submit the sweep"
sed -e "s#http://127.0.0.1:8080#$ROTORDEM_URL#g" \
    -e "s#api/examples/adiletta_sweep.json#$tmp/job.json#g" -e "s#api/examples/#$src/api/examples/#g" \
    -e "s#clients/curl/#$src/clients/curl/#g" "$tmp/readme_block.sh" > "$tmp/readme_run.sh"
mkdir -p "$tmp/user"
(cd "$tmp/user" && timeout 180 bash -euo pipefail "$tmp/readme_run.sh") > "$tmp/readme.out" 2>&1 \
  || fail "the README block failed: $(cat "$tmp/readme.out")"
out="$tmp/readme.out"
# The plain curl submit repeats submit.sh's request with its Idempotency-Key: a replay, not a
# second job.
grep -q '^HTTP/1.1 200' "$out" || fail "no 200 replay from the plain curl submit: $(cat "$out")"
grep -qi '^Idempotent-Replayed: true' "$out" || fail "the plain curl submit was not a replay: $(cat "$out")"
[ "$(grep -c '^HTTP/1.1 202' "$out")" = 0 ] || fail "the README block queued the sweep twice: $(cat "$out")"
grep -Eq '^[0-9a-f]{32}: succeeded, 2/2 speeds' "$out" || fail "poll.sh did not report success: $(cat "$out")"
grep -qx '304' "$out" || fail "If-None-Match with the job's ETag was not a 304: $(cat "$out")"
grep -qx '204' "$out" || fail "the delete was not a 204: $(cat "$out")"
grep -q '"status":409' "$out" || fail "cancelling a finished job was not a 409 problem: $(cat "$out")"
grep -q '"rpm":3500.0' "$tmp/user/results/summary.json" || fail "the summary lacks the 3500 rpm speed"
ls "$tmp/user/results/"*.json "$tmp/user/results/"*.h5 > "$tmp/files" || fail "no result files"
[ "$(grep -c '\.h5$' "$tmp/files")" = 3 ] || fail "expected 3 HDF5 downloads: $(cat "$tmp/files")"
[ "$(grep -Ec '^[0-9a-f]{32}: succeeded, (2/2|4/4) speeds' "$out")" -ge 2 ] \
  || fail "poll.sh did not report both jobs' success: $(cat "$out")"
"$python" - "$out" <<'PY' || fail "the series slices: $(cat "$out")"
import json, sys
docs = []
for line in open(sys.argv[1]):
    line = line.strip()
    if line.startswith("{") and '"series"' in line:
        docs.append(json.loads(line))
kinds = {d["kind"]: d for d in docs}
assert set(kinds) >= {"poincare", "orbit", "contact-forces"}, sorted(kinds)
assert kinds["orbit"]["series"]["rotor"]["columns"]["x"]["unit"] == "m"
assert kinds["orbit"]["series"]["rotor"]["count"] == 1000
assert "rotor:case" in kinds["contact-forces"]["series"], list(kinds["contact-forces"]["series"])
assert kinds["poincare"]["series"]["rotor"]["count"] > 0
PY
if "$python" -c 'import h5py' 2>/dev/null; then
  for f in "$tmp/user/results/"*.h5; do
    "$python" - "$f" <<'PY' || fail "$f does not read back"
import sys, h5py
with h5py.File(sys.argv[1], "r") as f:
    assert f.attrs["format"] == "rotordem-results", dict(f.attrs)
    assert sorted(f["runs"]) == ["0", "1"], list(f["runs"])
PY
  done
  cmp "$tmp/user/results/run.h5" "$(grep -v '/run.h5$' "$tmp/files" | grep '/[0-9a-f]\{32\}\.h5$')" \
    || fail "the download and the resumable download differ"
fi

# The same document with the same Idempotency-Key is the same job.
id="$(timeout 30 "$src/clients/curl/submit.sh" "$tmp/job.json")" || fail "submit.sh"
[[ "$id" =~ ^[0-9a-f]{32}$ ]] || fail "submit.sh printed \"$id\", not a job id"
again="$(IDEMPOTENCY_KEY=readme-1 timeout 30 "$src/clients/curl/submit.sh" "$tmp/job.json")"
again2="$(IDEMPOTENCY_KEY=readme-1 timeout 30 "$src/clients/curl/submit.sh" "$tmp/job.json")"
[ "$again" = "$again2" ] || fail "Idempotency-Key gave two jobs: $again $again2"
timeout 120 "$src/clients/curl/poll.sh" "$again" 0.2 > /dev/null || fail "poll.sh $again"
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
