#!/usr/bin/env bash
# One entry point for a fresh Debian 12 machine:
#   ./demlab.sh demo    install what is missing, build, run the main job on the embedded default
#   ./demlab.sh test    install what is missing, build, run the test suite (what CI runs)
#   ./demlab.sh build   install and build only
# Installing is idempotent and needs root (no sudo is used).
set -euo pipefail
cd "$(dirname "$0")"

PACKAGES=(build-essential cmake ninja-build pkg-config git
  libeigen3-dev libboost-program-options-dev libhdf5-dev zlib1g-dev liblua5.4-dev
  gnuplot-nox libgtest-dev libbenchmark-dev nlohmann-json3-dev
  libopenmpi-dev openmpi-bin)
BUILD_DIR=${DEMLAB_BUILD_DIR:-build}

install_deps() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "demlab.sh: installing ${missing[*]}" >&2
    if [ "$(id -u)" -ne 0 ]; then
      echo "demlab.sh: need root to install packages: ${missing[*]}" >&2
      exit 1
    fi
    apt-get update -q
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
  fi
}

build() {
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDEMLAB_MPI=ON "$@" >/dev/null
  cmake --build "$BUILD_DIR" -j "$(nproc)"
}

cmd=${1:-demo}
shift || true
case "$cmd" in
  deps) install_deps ;;
  build) install_deps; build "$@" ;;
  demo) install_deps; build; "$BUILD_DIR/demlab" demo "$@" ;;
  test)
    install_deps
    build
    ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$(nproc)" "$@"
    ;;
  *) echo "usage: ./demlab.sh demo|test|build|deps" >&2; exit 2 ;;
esac
