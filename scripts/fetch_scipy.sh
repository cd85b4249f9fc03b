#!/usr/bin/env bash
# Unpacks Debian's python3-scipy (and the runtime packages it needs that are not installed)
# into /opt/scipy-root without installing it: apt cannot install python3-scipy next to
# libboost1.81-dev (its dependency python3-pythran pulls libboost1.74-dev). Then:
#   PYTHONPATH=/opt/scipy-root/usr/lib/python3/dist-packages python3 tests/bench/scipy_reference.py
set -euo pipefail
root=${1:-/opt/scipy-root}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
apt-get update -qq
pkgs=(python3-scipy)
# Runtime packages of python3-scipy that are not installed here (virtual names in <> and
# python3-pythran, a build-time compiler whose boost conflicts, are skipped).
for dep in $(apt-cache depends --no-recommends --no-suggests python3-scipy |
             awk '$1 == "Depends:" || $1 == "|Depends:" {print $2}' | grep -v '^<' | sort -u); do
  case "$dep" in
    python3-pythran|python3|python3-numpy) continue ;;
  esac
  if ! dpkg -s "$dep" >/dev/null 2>&1; then pkgs+=("$dep"); fi
done
apt-get download "${pkgs[@]}"
mkdir -p "$root"
for deb in ./*.deb; do dpkg -x "$deb" "$root"; done
# Shared libraries unpacked here (e.g. liblbfgsb0) are found through LD_LIBRARY_PATH.
echo "unpacked: ${pkgs[*]} -> $root"
echo "run: PYTHONPATH=$root/usr/lib/python3/dist-packages LD_LIBRARY_PATH=$root/usr/lib/x86_64-linux-gnu python3 ..."
