#!/usr/bin/env bash
# The whole test suite from a clean clone: install, build, run every test (the server tests
# start and stop their own servers on ephemeral loopback ports). `.ci/run` calls this.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
dir=$(scripts/build.sh RelWithDebInfo | tail -n 1)
cd "$dir"
ctest --output-on-failure --timeout 900 -j"$(nproc)"
