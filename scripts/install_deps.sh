#!/usr/bin/env bash
# Installs what rotordem needs on Debian 12 (bookworm), from Debian's packages only.
# Skips apt-get entirely when everything is already installed (offline re-runs).
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev          # core: linear algebra
  libboost1.81-dev       # server: Boost.Beast / Asio (header-only)
  nlohmann-json3-dev     # api: JSON
  libhdf5-dev            # api: HDF5 C++ API
  libsqlite3-dev         # server: job records
  libgtest-dev googletest
  python3 python3-numpy python3-h5py python3-matplotlib python3-jsonschema  # tests, plots
  curl                   # examples and server tests
  clang libclang-rt-14-dev  # tests/fuzz: libFuzzer with ASan/UBSan (clang's runtime libraries)
  chromium               # tests/server/test_browser_cors.py: a real browser on another origin
  wrk                    # tests/bench/http_load.py: the HTTP load benchmark
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install_deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
# --no-install-recommends: python3-matplotlib's recommends would pull libboost1.74-dev via
# python3-scipy/pythran, which conflicts with libboost1.81-dev.
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
