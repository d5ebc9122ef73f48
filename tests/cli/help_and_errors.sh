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
grep -q "semi-axes" <<<"$out" || fail "unclear message: $out"
out=$("$bin" phantom --frames 0 --out "$d/y" 2>&1); rc=$?
[ $rc -ne 0 ] || fail "zero frames accepted"
grep -q "frames" <<<"$out" || fail "unclear message: $out"
[ ! -e "$d/y/contours.json" ] || fail "output written despite the error"
# A frame that fails names its problem once (on stderr), not again in the
# summary on stdout; the run exits 2 (invalid input) and says where to look.
out=$("$bin" recon "$(dirname "$0")/../malformed/contours/coplanar-slices.json" --out "$d/r" --jobs 1 2>&1); rc=$?
[ $rc -eq 2 ] || fail "a frame failing on its input: exit $rc, expected 2"
[ "$(echo "$out" | grep -c "lie in the same plane")" -eq 1 ] || fail "the failure's message is not printed exactly once: $out"
grep -q "see summary.json" <<<"$out" || fail "no pointer to summary.json: $out"
# A bad smoothing, remeshing or clean-up value in --params fails when the
# parameters are read, naming the key, before any frame runs.
example="$(dirname "$0")/../../recon/examples/two-slices.json"
for case in 'smoothing|{"beta":2}|--params.smoothing: HC smoothing: beta' \
            'remesh|{"target_edge_mm":-1}|--params.remesh: remeshing: target_edge_mm' \
            'low_angle|{"min_angle_deg":70}|--params.low_angle: low-angle clean-up: min_angle_deg'; do
  IFS='|' read -r key value expected <<<"$case"
  out=$("$bin" recon "$example" --out "$d/p-$key" --params "{\"$key\": $value}" 2>&1); rc=$?
  [ $rc -eq 2 ] || fail "--params $key $value: exit $rc, expected 2"
  grep -qF -- "$expected" <<<"$out" || fail "--params $key $value: unclear message: $out"
  [ ! -e "$d/p-$key" ] || fail "--params $key $value: output folder created before the check"
done
# Command-line mistakes are invalid input (exit 2, not CLI11's 105-109), and
# a mistyped option gets the one it was probably meant to be.
out=$("$bin" recon "$example" --output "$d/o" 2>&1); rc=$?
[ $rc -eq 2 ] || fail "an unknown option: exit $rc, expected 2"
grep -qF -- "--output: did you mean --out?" <<<"$out" || fail "no suggestion: $out"
out=$("$bin" recon "$example" --out "$d/o" --frame 0 2>&1); rc=$?
[ $rc -eq 2 ] || fail "--frame: exit $rc, expected 2"
grep -qF -- "--frame: did you mean --frames?" <<<"$out" || fail "no suggestion for --frame: $out"
out=$("$bin" recon 2>&1); rc=$?
[ $rc -eq 2 ] || fail "a missing argument: exit $rc, expected 2"
"$bin" recon --help >/dev/null || fail "recon --help does not exit 0"
# A preset's name as --params; an unknown one is named.
out=$("$bin" recon "$example" --out "$d/pp" --params fancy 2>&1); rc=$?
[ $rc -eq 2 ] || fail "--params fancy: exit $rc, expected 2"
grep -q "unknown parameter preset 'fancy'" <<<"$out" || fail "unclear preset message: $out"
"$bin" recon "$example" --out "$d/paper" --params paper >/dev/null 2>&1 || fail "--params paper"
echo "help and errors: ok"
