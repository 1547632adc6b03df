#!/usr/bin/env bash
# One entry point for a fresh Debian 12 machine:
#   ./demlab.sh demo    install what is missing, build, run the main job on the embedded default
#   ./demlab.sh test    install what is missing, build, run the test suite (what CI runs)
#   ./demlab.sh build   install and build only
#   ./demlab.sh asan    the AddressSanitizer + UBSan build (build-asan) and its fast tests (labels unit, laws)
#   ./demlab.sh tsan    the ThreadSanitizer build (build-tsan) and its fast tests
#   ./demlab.sh fuzz [SECONDS]  the libFuzzer build (build-fuzz, clang) and each fuzz target for SECONDS (20)
# `test` runs the whole suite in build/, then `asan` (skip it with
# DEMLAB_TEST_ASAN=0; with ctest arguments, e.g. `test -R regress`, it is
# skipped unless DEMLAB_TEST_ASAN=1).
# Installing is idempotent and needs root (no sudo is used).
set -euo pipefail
cd "$(dirname "$0")"

PACKAGES=(build-essential cmake ninja-build pkg-config git
  libeigen3-dev libboost-program-options-dev libhdf5-dev zlib1g-dev liblua5.4-dev
  gnuplot-nox libgtest-dev libbenchmark-dev nlohmann-json3-dev
  libopenmpi-dev openmpi-bin
  python3  # the doc test (tests/docs) and bench/*.py; not in a bare debian:12 image
  python3-h5py)  # the Python example of docs/run-file.md, run by the doc test
BUILD_DIR=${DEMLAB_BUILD_DIR:-build}
FUZZ_PACKAGES=(clang libclang-rt-14-dev)  # libclang-rt: libFuzzer and the sanitizer runtimes (only a Recommends of clang)

install_deps() {
  local missing=()
  for p in "${PACKAGES[@]}" "$@"; do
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

# Sanitizer builds: -O1 with debug information (fast enough for the tests,
# readable stacks), assertions on. Only the test binaries the fast tests need
# are built. UBSan is fatal (-fno-sanitize-recover, CMakeLists.txt); the LSan
# suppressions (tests/sanitizers/lsan.supp) are compiled into every binary.
sanitizer_build() {  # DIR OPTION [cmake args...]
  local dir=$1 option=$2
  shift 2
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g" "-DCMAKE_C_FLAGS_DEBUG=-O1 -g" \
    "-D$option=ON" "$@" >/dev/null
  cmake --build "$dir" -j "$(nproc)" --target unit_tests laws_tests
}
FAST_LABELS='^(unit|laws)$'  # the fast tests (tests/CMakeLists.txt)
# EnergyConservation.BondedFccBlockOfSpheres is left out of the sanitizer runs
# in ./demlab.sh test: 284 of their 312 s, a long physics run through code
# the other tests cover (it runs in the normal build). asan/tsan run it.
SLOW_UNDER_SANITIZERS='^EnergyConservation\.BondedFccBlockOfSpheres$'
sanitizer_test() {  # DIR [ctest args...]
  local dir=$1
  shift
  ctest --test-dir "$dir" -L "$FAST_LABELS" --output-on-failure -j "$(nproc)" "$@"
}

fuzz() {  # SECONDS
  install_deps "${FUZZ_PACKAGES[@]}"
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g" -DDEMLAB_FUZZ=ON -DDEMLAB_TESTS=OFF \
    "-DDEMLAB_FUZZ_SECONDS=${1:-20}" >/dev/null
  cmake --build build-fuzz -j "$(nproc)"
  local log=build-fuzz/fuzz_tests.log
  if ctest --test-dir build-fuzz -L fuzz -V >"$log" 2>&1; then
    grep -E "^[0-9]+: fuzz_[a-z_]+: [0-9]+ executions" "$log" || true
  else
    grep -E "fuzz_[a-z_]+: |SUMMARY|ERROR|Failed|FAILED" "$log" | tail -40
    echo "demlab.sh: a fuzz test failed; the whole output is in $log" >&2
    exit 1
  fi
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
    status=0
    ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$(nproc)" "$@" || status=$?
    asan=${DEMLAB_TEST_ASAN:-$([ $# -eq 0 ] && echo 1 || echo 0)}
    if [ "$asan" = 1 ]; then
      echo "demlab.sh: the ASan/UBSan build (build-asan) and its fast tests" >&2
      start=$(date +%s)
      sanitizer_build build-asan DEMLAB_ASAN
      sanitizer_test build-asan -E "$SLOW_UNDER_SANITIZERS" || status=$?
      echo "demlab.sh: ASan/UBSan stage took $(( $(date +%s) - start )) s" >&2
    fi
    exit $status
    ;;
  asan) install_deps; sanitizer_build build-asan DEMLAB_ASAN "$@"; sanitizer_test build-asan ;;
  tsan) install_deps; sanitizer_build build-tsan DEMLAB_TSAN "$@"; sanitizer_test build-tsan ;;
  fuzz) fuzz "${1:-20}" ;;
  *) echo "usage: ./demlab.sh demo|test|build|deps|asan|tsan|fuzz [SECONDS]" >&2; exit 2 ;;
esac
