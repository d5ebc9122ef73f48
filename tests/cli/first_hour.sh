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

# A study's mistakes are named where they were written: the method entry by
# index and name, a top-level phantom key at .phantom, not at a variant.
cat > "$d/typo.json" <<'JSON'
{"format": "rvbench-study", "version": 1, "name": "t", "seed": 1,
 "phantom": {"family": "ellipsoid", "motion": {"frames": 2}},
 "methods": [{"name": "graph-cut", "kind": "graph-cut"}, {"name": "d", "kind": "disc-sumation"}],
 "reference": "truth"}
JSON
out=$("$bin" study check "$d/typo.json" 2>&1); rc=$?
[ $rc -eq 2 ] || fail "a method kind typo: exit $rc"
grep -qF '.methods[1] ("d"): unknown method kind' <<<"$out" || fail "method not named: $out"
sed -i 's/"disc-sumation"/"disc-summation"/; s/"frames": 2}/"frames": 2, "frobnicate": 1}/' "$d/typo.json"
out=$("$bin" study check "$d/typo.json" 2>&1); rc=$?
[ $rc -eq 2 ] || fail "a phantom key typo: exit $rc"
grep -qF "typo.json'.phantom.motion: unknown key 'frobnicate'" <<<"$out" || fail "wrong path: $out"
python3 - "$d/typo.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["variants"] = [{"name": "a", "phantom": {"acquisition": {"slice_thickness_mm": 8}}}]
json.dump(s, open(sys.argv[1], "w"))
PY
out=$("$bin" study check "$d/typo.json" 2>&1)
grep -qF "typo.json'.phantom.motion: unknown key 'frobnicate'" <<<"$out" || fail "base mistake named at a variant: $out"
python3 - "$d/typo.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
del s["phantom"]["motion"]["frobnicate"]
s["variants"][0]["phantom"]["acquisition"]["slice_thicknes_mm"] = 8
json.dump(s, open(sys.argv[1], "w"))
PY
out=$("$bin" study check "$d/typo.json" 2>&1)
grep -qF ".variants.a.phantom.acquisition: unknown key 'slice_thicknes_mm'" <<<"$out" || fail "variant mistake: $out"
# An RT structure set of several phases read without --images: every phase
# lands on one plane; the message says so and how to split them.
"$bin" phantom --out "$d/rs" --shape ellipsoid --frames 2 --format rtstruct --no-meshes >/dev/null || fail "phantom rtstruct"
out=$("$bin" recon "$d/rs/rtstruct.dcm" --roi RV=RV --out "$d/rs-out" 2>&1); rc=$?
[ $rc -eq 2 ] || fail "rtstruct without --images: exit $rc"
grep -qF "give --images FOLDER" <<<"$out" || fail "no hint at --images: $out"
grep -qF "overlapping RV contours" <<<"$out" || fail "unclear message: $out"
"$bin" recon "$d/rs/rtstruct.dcm" --roi RV=RV --images "$d/rs/images" --out "$d/rs-out" >/dev/null 2>&1 || fail "rtstruct with --images"
# An RV-only input's group is named with the structures it holds.
"$bin" phantom --out "$d/n" --shape crescent-rv --frames 10 --no-meshes --noise-radial-mm 0.8 \
  --noise-shift-mm 1 --seed 1 >/dev/null || fail "noisy phantom"
out=$("$bin" recon "$d/n/contours.json" --out "$d/n-out" --frames 2 2>&1) || fail "noisy recon: $out"
grep -qF "group RV-RA (contours: RV): 0.01 mL" <<<"$out" || fail "group not labelled by its contours: $out"
# Every field a reconstruction writes to summary.json is described in
# recon/docs/summary.md; the run records the program's version and commit.
"$bin" recon "$(dirname "$0")/../malformed/contours/coplanar-slices.json" --out "$d/bad" >/dev/null 2>&1
python3 - "$(dirname "$0")/../../recon/docs/summary.md" "$d/r/summary.json" "$d/n-out/summary.json" "$d/bad/summary.json" <<'PY' || fail "summary.json fields not in recon/docs/summary.md"
import json, sys
doc = open(sys.argv[1]).read().splitlines()
keys = set()
def walk(o, path):
    if isinstance(o, dict) and o:
        for k, v in o.items():
            walk(v, f"{path}.{k}" if path else k)
    elif isinstance(o, list) and o and isinstance(o[0], (dict, list)):
        for v in o:
            walk(v, path + "[]")
    else:
        keys.add(path)
for f in sys.argv[2:]:
    s = json.load(open(f))
    assert s["rvbench"]["version"] and s["rvbench"]["commit"], f
    walk({k: v for k, v in s.items() if k != "parameters"}, "")
def described(key):
    if key.startswith("frames[].groups[]."):
        key = key[len("frames[]."):]
    if any(f"`{key}`" in line for line in doc):
        return True
    parent, leaf = key.rsplit(".", 1) if "." in key else ("", key)
    return any(f"`{parent}." in line and f"`{leaf}`" in line for line in doc)
missing = sorted(k for k in keys if not described(k))
assert len(keys) > 60, keys
assert not missing, missing
print(f"summary.json: {len(keys)} fields, all described")
PY
# The study-format page's example parses as it stands.
awk '/^```json$/{f=1;next}/^```$/{if(f)exit}f' "$(dirname "$0")/../../studies/docs/study-format.md" > "$d/example.json"
"$bin" study check "$d/example.json" >/dev/null 2>&1 || fail "the study-format example does not parse: $(cat "$d/example.json")"
# convert --frames cuts a small test file.
"$bin" convert "$d/p/contours.json" --out "$d/one.json" --frames 1 >/dev/null || fail "convert --frames"
n=$(python3 -c 'import json,sys; print([f["index"] for f in json.load(open(sys.argv[1]))["frames"]])' "$d/one.json")
[ "$n" = "[1]" ] || fail "convert --frames 1 kept frames $n"
# --stage registration names its axes, flags shifts over 5 mm, and says how
# to apply the shifts.
echo '{"family": "crescent-rv", "motion": {"frames": 1}, "long_axis": {"angles_deg": [0, 60, 120]},
       "noise": {"shift_sd_mm": 4}, "seed": 3}' > "$d/lax-spec.json"
"$bin" phantom --spec "$d/lax-spec.json" --out "$d/lax" --no-meshes >/dev/null || fail "long-axis phantom"
out=$("$bin" recon "$d/lax/contours.json" --out "$d/reg" --stage registration 2>/dev/null) || fail "registration"
grep -qF "along its image row (X) and column (Y)" <<<"$out" || fail "no axis names: $out"
grep -qF '"breath_hold_correction": true' <<<"$out" || fail "no hint how to apply: $out"
large=$(python3 -c '
import json, sys
r = json.load(open(sys.argv[1]))
print(sum(1 for f in r for s in f["slices"] if s["estimated"] and (s["shift_mm"][0]**2 + s["shift_mm"][1]**2) ** 0.5 > 5))' "$d/reg/registration.json")
[ "$(grep -c "LARGE: over 5 mm" <<<"$out")" -eq "$large" ] || fail "flagged shifts do not match registration.json ($large over 5 mm): $out"
[ "$large" -gt 0 ] || fail "the test's 4 mm SD shifts drew none over 5 mm: $out"
# agree filters a long-format file by method, reads quoted cells, and says
# how to leave out a failed case's empty value.
cat > "$d/long.csv" <<'CSV'
key,method,error,volume_ml,truth_ml
a,gc,,101,100
b,gc,,152,150
c,gc,"failed, on its input",,120
d,gc,,205,200
e,disc,,90,100
f,gc,,61,60
CSV
out=$("$bin" agree "$d/long.csv" --x volume_ml --y truth_ml --where method=gc 2>&1); rc=$?
[ $rc -eq 2 ] || fail "agree over a missing value: exit $rc"
grep -qF "line 4: missing value in column volume_ml (--skip-missing" <<<"$out" || fail "unclear: $out"
out=$("$bin" agree "$d/long.csv" --x volume_ml --y truth_ml --where method=gc --skip-missing 2>&1) || fail "agree --skip-missing: $out"
grep -qF "n = 4" <<<"$out" || fail "--where/--skip-missing kept the wrong rows: $out"
grep -qF "1 row with a missing value left out" <<<"$out" || fail "no note of the skipped row: $out"
grep -qF "Bland-Altman of volume_ml - truth_ml: bias 2.25 " <<<"$out" || fail "bias not labelled: $out"
grep -q "Regression truth_ml = [0-9.]* \* volume_ml [+-] [0-9]" <<<"$out" || fail "regression sign: $out"
! grep -qF "+ -" <<<"$out" || fail "'+ -' in the regression: $out"
echo "ok"
