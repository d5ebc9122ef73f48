#!/usr/bin/env bash
# Long-axis views end to end: a phantom with three long-axis planes and
# 2 mm SD short-axis shifts; 'recon --stage registration' estimates the
# shifts (every estimated slice's crossings end on its contour); bad
# long-axis input is named in a warning and nothing is lost; with
# points.breath_hold_correction the summary records the shifts.
set -uo pipefail
bin="$1"
fail() { echo "FAIL: $*"; exit 1; }
d="$(mktemp -d)"; trap 'rm -rf "$d"' EXIT
echo '{"long_axis": {"angles_deg": [0, 60, 120]}}' > "$d/spec.json"
"$bin" phantom --out "$d/p" --frames 2 --shape crescent-rv --noise-shift-mm 2 --spec "$d/spec.json" \
  --no-meshes > /dev/null || fail "phantom"
"$bin" recon "$d/p/contours.json" --stage registration --out "$d/r" > "$d/r.out" 2> "$d/r.err" \
  || fail "registration: $(cat "$d/r.err")"
[ -s "$d/r/registration.json" ] || fail "no registration.json"
python3 - "$d/r/registration.json" <<'PY' || fail "registration.json"
import json, sys
frames = json.load(open(sys.argv[1]))
assert len(frames) == 2
for f in frames:
    assert f["lax_slices"] == 3, f
    est = [s for s in f["slices"] if s["estimated"]]
    assert len(est) >= 8, len(est)
    for s in est:
        assert s["rms_after_mm"] < 0.01 and s["rms_before_mm"] > s["rms_after_mm"], s
    for s in f["slices"]:
        if not s["estimated"]:
            assert s["note"], s
print("registration: ok")
PY
# Bad long-axis input: one slice parallel to the short-axis planes, one
# moved 400 mm away (meets no short-axis plane).
python3 - "$d/p/contours.json" "$d/bad.json" <<'PY'
import copy, json, sys
d = json.load(open(sys.argv[1]))
for f in d["frames"]:
    sa = next(s for s in f["slices"] if s.get("view", "SAX") == "SAX" and s["contours"])
    par = copy.deepcopy(sa); par["id"] = "lax-parallel"; par["view"] = "LAX"
    far = copy.deepcopy(next(s for s in f["slices"] if s.get("view") == "LAX"))
    far["id"] = "lax-far"; far["image_position_patient"][2] += 400
    f["slices"] += [par, far]
json.dump(d, open(sys.argv[2], "w"))
PY
"$bin" recon "$d/bad.json" --stage registration --frames 0 --out "$d/rb" > /dev/null 2> "$d/rb.err" \
  || fail "registration with bad long-axis slices: $(cat "$d/rb.err")"
grep -q "frame 0, slice 'lax-parallel': a long-axis slice within 20" "$d/rb.err" || fail "no parallel warning: $(cat "$d/rb.err")"
grep -q "frame 0, slice 'lax-far': its long-axis contours meet no" "$d/rb.err" || fail "no far warning: $(cat "$d/rb.err")"
# The correction applied in a reconstruction, recorded in the summary.
"$bin" recon "$d/p/contours.json" --frames 0 --out "$d/m" \
  --params '{"points": {"breath_hold_correction": true}}' > /dev/null 2>&1 || fail "recon with correction"
python3 - "$d/m/summary.json" <<'PY' || fail "summary breath_hold"
import json, sys
s = json.load(open(sys.argv[1]))
fr = s["frames"][0]
assert fr["breath_hold"]["lax_slices"] == 3, fr.get("breath_hold")
assert any(x["estimated"] for x in fr["breath_hold"]["slices"])
print("summary records the shifts")
PY
echo "long axis: ok"
