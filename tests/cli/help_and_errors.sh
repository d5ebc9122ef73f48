#!/usr/bin/env bash
# --help / --version work; bad input gives one clear line and a non-zero exit.
set -uo pipefail
bin="$1"; data="$2"
fail() { echo "FAIL: $*"; exit 1; }
"$bin" --help | grep -q "phantom" || fail "--help does not list phantom"
"$bin" --version | grep -q "rvbench" || fail "--version"
"$bin" phantom --help | grep -q -- "--out" || fail "phantom --help"
d="$(mktemp -d)"; trap 'rm -rf "$d"' EXIT
out=$("$bin" phantom --shape ellipsoid --params '{"semi_axes_mm":[-1,2,3]}' --out "$d/x" 2>&1); rc=$?
[ $rc -ne 0 ] || fail "negative axis accepted"
echo "$out" | grep -q "semi-axes" || fail "unclear message: $out"
out=$("$bin" phantom --frames 0 --out "$d/y" 2>&1); rc=$?
[ $rc -ne 0 ] || fail "zero frames accepted"
echo "$out" | grep -q "frames" || fail "unclear message: $out"
[ ! -e "$d/y/contours.json" ] || fail "output written despite the error"
# A frame that fails names its problem once (on stderr), not again in the
# summary on stdout; the run exits 2 (invalid input) and says where to look.
out=$("$bin" recon "$(dirname "$0")/../malformed/contours/coplanar-slices.json" --out "$d/r" --jobs 1 2>&1); rc=$?
[ $rc -eq 2 ] || fail "a frame failing on its input: exit $rc, expected 2"
[ "$(echo "$out" | grep -c "lie in the same plane")" -eq 1 ] || fail "the failure's message is not printed exactly once: $out"
echo "$out" | grep -q "see summary.json" || fail "no pointer to summary.json: $out"
echo "help and errors: ok"
