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
echo "help and errors: ok"
