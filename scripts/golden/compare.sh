#!/usr/bin/env bash
# compare.sh BASELINE_BINARY NEW_BINARY   writes the golden set (make.sh) with both binaries into
# temp dirs and compares every file bit for bit (compare.py). Exit 0 = identical.
# Use two builds of the same type (e.g. RelWithDebInfo of the old and the new commit).
set -uo pipefail
here=$(dirname "$(readlink -f "$0")")
repo=$(cd "$here/../.." && pwd)
a=$(mktemp -d /tmp/golden-a.XXXX); b=$(mktemp -d /tmp/golden-b.XXXX)
"$here/make.sh" "$1" "$a" "$repo" && "$here/make.sh" "$2" "$b" "$repo" || { echo "make.sh failed"; exit 2; }
rc=0
for f in "$a"/*.h5 "$a"/*.json; do
  /usr/bin/python3 "$here/compare.py" "$f" "$b/$(basename "$f")" || rc=1
done
echo "outputs in $a and $b"; exit $rc
