#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan, -DROTORDEM_FUZZ=ON) in build/fuzz and runs
# each for SECONDS (default 60). A crash, a sanitizer report, a leak or an input slower than
# the per-input timeout fails (exit 1) and leaves the input in build/fuzz/artifacts/.
#
#   tests/fuzz/run.sh [SECONDS] [TARGET...]     # targets: fuzz_job_json fuzz_http
#   build/fuzz/tests/fuzz/fuzz_http ARTIFACT    # replays one input
#
# Seeds: tests/fuzz/corpus/<target without fuzz_> (kept in the repository) and, for the JSON
# target, api/examples and api/examples/invalid. What a run finds new goes to
# build/fuzz/corpus/<target> (kept between runs, not committed; copy the interesting inputs
# into tests/fuzz/corpus).
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_job_json fuzz_http)
dir=build/fuzz

if ! command -v clang++ >/dev/null; then
  echo "fuzz: clang++ not found (scripts/install_deps.sh installs clang)" >&2
  exit 1
fi
CC=clang CXX=clang++ cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DROTORDEM_FUZZ=ON -DROTORDEM_BUILD_TESTS=OFF -DROTORDEM_WERROR=OFF >/dev/null
cmake --build "$dir" -j"$(nproc)" --target "${targets[@]}"

mkdir -p "$dir/artifacts"
status=0
for target in "${targets[@]}"; do
  name="${target#fuzz_}"
  work="$dir/corpus/$name"
  mkdir -p "$work"
  seeds=("tests/fuzz/corpus/$name")
  max_len=70000
  if [ "$target" = fuzz_job_json ]; then seeds+=(api/examples api/examples/invalid); fi
  echo "fuzz: $target for ${seconds} s (seeds: ${seeds[*]})"
  # -timeout: one input taking longer is a finding (a hang); -rss_limit_mb: a memory blow-up.
  if ! UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      "$dir/tests/fuzz/$target" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 \
      -max_len="$max_len" -print_final_stats=1 -artifact_prefix="$dir/artifacts/$target-" \
      "$work" "${seeds[@]}" >"$dir/$target.log" 2>&1; then
    echo "fuzz: $target FAILED; its log, $dir/$target.log, ends:" >&2
    tail -n 60 "$dir/$target.log" >&2
    ls -l "$dir/artifacts" >&2
    status=1
  else
    grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb|^#[0-9]+.*DONE" \
      "$dir/$target.log" | sed "s/^/fuzz: $target: /" || true
  fi
done
exit "$status"
