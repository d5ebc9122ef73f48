#!/usr/bin/env bash
# rvbench entry point: installs what is missing (Debian 12, as root), builds
# into build/, then runs the main job or the test suite.
#   bash bootstrap.sh         install, build, run the default study and its report
#   bash bootstrap.sh test    install, build, run the whole test suite (ctest), then
#                             again under ASan+UBSan with the fuzz targets (build-asan/)
set -euo pipefail
cd "$(dirname "$0")"
mode="${1:-main}"

packages=(cmake make g++ pkg-config git
  libcgal-dev libtet1.5-dev libvtk9-dev libeigen3-dev libboost-math-dev
  libgtest-dev libbenchmark-dev libmaxflow-dev nlohmann-json3-dev
  libcli11-dev libtbb-dev libnanoflann-dev xvfb xauth
  clang libclang-rt-14-dev   # clang: the sanitizer and libFuzzer build of the test suite
  python3)                   # python3: table checks in tests/cli/report_checks.sh and tests/gate
# One dpkg-query for all of them (one per package cost 0.7 s of each run).
installed="$(dpkg-query -W -f='${Package} ${Status}\n' "${packages[@]}" 2>/dev/null || true)"
missing=()
for p in "${packages[@]}"; do
  [[ $'\n'"$installed"$'\n' == *$'\n'"$p install ok installed"$'\n'* ]] || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "[rvbench] installing: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

jobs="$(nproc 2>/dev/null || echo 2)"
# Configure when build/ is missing or not a release build; otherwise the
# build re-runs CMake by itself when a CMakeLists changes (configuring every
# time cost 0.8 s of each main job).
grep -qs '^CMAKE_BUILD_TYPE:STRING=Release$' build/CMakeCache.txt || cmake --preset release >/dev/null
# The main job needs only the program; the test mode builds everything.
if [ "$mode" = main ]; then
  cmake --build --preset release -j "$jobs" --target rvbench
else
  cmake --build --preset release -j "$jobs"
fi

case "$mode" in
  test)
    ctest --preset release -j "$jobs"
    # The same suite built with clang, AddressSanitizer and UBSan (build-asan/),
    # then every input parser's libFuzzer target for a bounded time (label fuzz).
    # The gate label runs in the release build only: it gates release numbers.
    cmake --preset asan >/dev/null
    cmake --build --preset asan -j "$jobs"
    ctest --preset asan -j "$jobs"
    ;;
  main)
    # The default study: the paper's cohort (Table I) as crescent phantoms,
    # graph cut against disc summation and both against truth, then its report.
    ./build/rvbench study run studies/paper-cohort.json --out out/paper-cohort --jobs "$jobs" --rerun-stale
    # Figures need a display: xvfb-run provides one (the report says so when none can be had).
    if command -v xvfb-run >/dev/null 2>&1; then
      xvfb-run -a ./build/rvbench report out/paper-cohort
    else
      ./build/rvbench report out/paper-cohort
    fi
    ;;
  *)
    echo "usage: bash bootstrap.sh [main|test]" >&2; exit 2 ;;
esac
