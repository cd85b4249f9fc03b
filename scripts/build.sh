#!/usr/bin/env bash
# Configures and builds rotordem into build/<type> (default Release). Usage: build.sh [Release|RelWithDebInfo]
set -euo pipefail
cd "$(dirname "$0")/.."
type="${1:-Release}"
dir="build/$(echo "$type" | tr '[:upper:]' '[:lower:]')"
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE="$type" >&2
cmake --build "$dir" -j"$(nproc)" >&2
echo "$dir"
