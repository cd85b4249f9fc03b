#!/usr/bin/env bash
# The whole test suite from a clean clone: install, build, run every test (the server tests
# start and stop their own servers on ephemeral loopback ports). `.ci/run` calls this.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
dir=$(scripts/build.sh RelWithDebInfo | tail -n 1)
(cd "$dir" && ctest --output-on-failure --timeout 900 -j"$(nproc)")
# libFuzzer targets (own build dir, clang + ASan/UBSan): each runs ROTORDEM_FUZZ_SECONDS
# (default 60); a crash, sanitizer report, leak or hang fails. ROTORDEM_FUZZ_SECONDS=0 skips.
fuzz_seconds="${ROTORDEM_FUZZ_SECONDS:-60}"
if [ "$fuzz_seconds" != 0 ]; then
  tests/fuzz/run.sh "$fuzz_seconds"
fi
