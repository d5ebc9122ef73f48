#!/usr/bin/env bash
# What a new user runs into (recon, measure, a one-frame input): each check
# failed before its fix. Usage: first_hour.sh RVBENCH
set -uo pipefail
bin="$1"
fail() { echo "FAIL: $*"; exit 1; }
d="$(mktemp -d)"; trap 'rm -rf "$d"' EXIT
"$bin" phantom --shape ellipsoid --frames 3 --out "$d/p" >/dev/null || fail "phantom"
"$bin" recon "$d/p/contours.json" --out "$d/r" >/dev/null 2>&1 || fail "recon"

# measure takes the frame from a mesh named frame_NNN, so frame 1's mesh is
# not compared with frame 0's truth.
j=$("$bin" measure "$d/r/frame_001.vtp" --phantom "$d/p/truth.json") || fail "measure frame 1"
grep -q '"frame": 1,' <<<"$j" || fail "measure did not take frame 1 from the file name: $j"
err=$(python3 -c 'import json,sys; print(abs(json.load(sys.stdin)["volume_error_percent"]) < 5)' <<<"$j")
[ "$err" = True ] || fail "frame 1 compared with the wrong truth: $j"
# Another name: the frame must be given, and one the truth lacks is refused.
cp "$d/r/frame_001.vtp" "$d/mine.vtp"
out=$("$bin" measure "$d/mine.vtp" --phantom "$d/p/truth.json" 2>&1); rc=$?
[ $rc -eq 2 ] || fail "a mesh of no stated frame: exit $rc, expected 2"
grep -qF "give --frame" <<<"$out" || fail "unclear message: $out"
out=$("$bin" measure "$d/mine.vtp" --phantom "$d/p/truth.json" --frame 7 2>&1); rc=$?
[ $rc -eq 2 ] || fail "a frame the truth lacks: exit $rc, expected 2"
grep -qF "holds no frame 7" <<<"$out" || fail "unclear message: $out"
out=$("$bin" measure "$d/r/frame_001.vtp" --phantom "$d/p/truth.json" --frame 2 2>&1 >/dev/null); rc=$?
[ $rc -eq 0 ] || fail "--frame against the file name: exit $rc"
grep -qF "named for frame 1" <<<"$out" || fail "no warning when --frame contradicts the name: $out"

# Reconstructing into the folder of an earlier run removes its meshes that
# this run does not write; one frame is no ED/ES pair.
out=$("$bin" recon "$d/p/contours.json" --out "$d/r" --frames 0 2>&1) || fail "recon --frames 0: $out"
[ ! -e "$d/r/frame_001.vtp" ] && [ ! -e "$d/r/frame_002.vtp" ] || fail "stale meshes left: $(ls "$d/r")"
[ -e "$d/r/frame_000.vtp" ] || fail "this run's mesh removed"
grep -qF "removed 2 mesh files of an earlier run" <<<"$out" || fail "no note of the removal: $out"
grep -qF "no ED/ES pair" <<<"$out" || fail "one frame reported as an ED/ES pair: $out"
! grep -q "ejection fraction [0-9]" <<<"$out" || fail "an ejection fraction of one frame: $out"
es=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["es_frame"])' "$d/r/summary.json")
[ "$es" = "-1" ] || fail "summary.json: es_frame $es for one frame"
echo "ok"
