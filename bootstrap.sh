#!/usr/bin/env bash
# rvbench entry point: installs what is missing (Debian 12, as root), builds
# into build/, then runs the main job or the test suite.
#   bash bootstrap.sh         install, build, run the default study and its report
#   bash bootstrap.sh test    install, check the formatting, build, run the whole test
#                             suite (ctest), then build with ASan+UBSan (build-asan/) and
#                             run there the unit tier, the malformed-input corpus and
#                             the fuzz targets
#   bash bootstrap.sh validation  install, build, run every shipped study and write
#                             studies/docs/validation.md from their run folders
#   bash bootstrap.sh format  format every C++ source with .clang-format
set -euo pipefail
cd "$(dirname "$0")"
mode="${1:-main}"

packages=(cmake make g++ pkg-config git
  libcgal-dev libtet1.5-dev libvtk9-dev libeigen3-dev libboost-math-dev
  libgtest-dev libbenchmark-dev libmaxflow-dev nlohmann-json3-dev
  libcli11-dev libnanoflann-dev xvfb xauth
  ccache                     # a compiler cache: the test command builds twice, CI from clean clones
  universal-ctags            # function extents for tests/lint/function_size.sh
  clang libclang-rt-14-dev   # clang: the sanitizer and libFuzzer build of the test suite
  clang-format               # the formatting check of the test mode
  python3                    # python3: table checks in tests/cli/report_checks.sh and tests/gate
  libdcmtk-dev               # DICOM RT structure sets (recon/contours/rtstruct_io.h)
  python3-nibabel            # an independent NIfTI reader and writer: tests/cli/nifti_crosscheck.py
  python3-pydicom)           # an independent DICOM reader and writer: tests/cli/rtstruct_crosscheck.py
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

# The C++ sources git tracks (a clean clone's, without build folders).
cxx_sources() { git ls-files '*.h' '*.cpp'; }
if [ "$mode" = format ]; then
  cxx_sources | xargs clang-format -i
  exit 0
fi
if [ "$mode" = test ]; then
  # A source that clang-format would change fails the run before anything builds.
  if ! cxx_sources | xargs clang-format --dry-run --Werror >/dev/null 2>&1; then
    cxx_sources | xargs clang-format --dry-run --Werror 2>&1 | grep 'error:' | head -20 >&2
    echo "[rvbench] formatting: these files differ from .clang-format (bash bootstrap.sh format)" >&2
    exit 1
  fi
fi

jobs="$(nproc 2>/dev/null || echo 2)"
# The compiler cache serves any clone of the repository: paths relative to
# it, and the build folder left out of the hash (ccache(1), base_dir).
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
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
    # Built again with clang, AddressSanitizer and UBSan (build-asan/): the unit
    # tier, the malformed-input corpus (label parsers) and every input parser's
    # libFuzzer target for a bounded time (label fuzz). The study-sized tests
    # and the gate run in the release build only (the asan test preset).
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
  validation)
    # Every shipped study, then the page generated from their run folders.
    studies=(paper-cohort method-comparison long-axis long-axis-real phantom-accuracy sensitivity real-bivme density label-map gate gate-real)
    for s in "${studies[@]}"; do
      ./build/rvbench study run "studies/$s.json" --out "out/$s" --jobs "$jobs" --rerun-stale --quiet
    done
    ./build/rvbench validation "${studies[@]/#/out/}" --out studies/docs/validation.md
    ;;
  *)
    echo "usage: bash bootstrap.sh [main|test|validation|format]" >&2; exit 2 ;;
esac
