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
  zlib1g-dev             # server: gzip Content-Encoding
  libsundials-dev        # stiff/: implicit BDF integration and its tangent (SUNDIALS CVODES 6.4)
  libgtest-dev googletest
  python3 python3-numpy python3-h5py python3-matplotlib python3-jsonschema  # tests, plots
  curl                   # examples and server tests
  clang libclang-rt-14-dev  # tests/fuzz: libFuzzer with ASan/UBSan (clang's runtime libraries)
  chromium               # tests/server/test_browser_cors.py: a real browser on another origin
  wrk                    # tests/bench/http_load.py: the HTTP load benchmark
  python3-pip python3-venv python3-setuptools   # pip install ./clients/python (offline, venv)
  mypy                   # tests: the Python client's type hints (mypy --strict)
  python3-xarray python3-h5netcdf python3-netcdf4  # xarray opens the HDF5 files (tests, users)
  libudunits2-0          # tests: every HDF5 `units` parses with UDUNITS-2
  libhiredis-dev         # server: Redis client for the Streams broker (serve --broker, worker)
  redis-server           # tests/server: the multi-worker tests start a real Redis 7
  # tests/container (opt-in, ROTORDEM_CONTAINER_TESTS=1): the Dockerfile built and run with
  # podman (runc: crun fails on hybrid cgroups here), the Debian base images made by debootstrap
  # (no image registry is reachable), deploy/compose.yaml run by podman-compose, whose services
  # find each other by name through the CNI dnsname plugin.
  podman runc debootstrap podman-compose golang-github-containernetworking-plugin-dnsname
)

# The dashboard's build (npm ci of clients/dashboard) and its browser test (headless Chromium
# with puppeteer-core): Debian's nodejs, npm and chromium, unless node/npm/chromium are already
# there (another node distribution's nodejs conflicts with Debian's npm package).
command -v node >/dev/null 2>&1 || packages+=(nodejs)
command -v npm >/dev/null 2>&1 || packages+=(npm)
command -v chromium >/dev/null 2>&1 || packages+=(chromium)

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
