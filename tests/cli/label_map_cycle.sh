#!/usr/bin/env bash
# Issue 37's 4D acceptance: a 25-frame phantom written as one 4D NIfTI label
# map gives, through `rvbench recon --labels`, the volume curve, ED, ES and
# EF of the same phantom's rasterised contours through the contour JSON.
# The label map thresholds each voxel's slab coverage at 1/2 where the
# contours trace its sub-pixel 50 % iso-line: measured, the same ED (0) and
# ES (10) frames, EF 56.4 against 56.6 %, per-frame volumes -1.6 to +2.0 %
# apart (mean |difference| 0.6 %). Bounds: the same ED and ES frames, EF
# within 1 point, mean |difference| within 1 %, each frame within 3 %.
set -euo pipefail
bin="$1"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
"$bin" phantom --out "$work/nii" --frames 25 --format nifti --no-meshes >/dev/null
"$bin" phantom --out "$work/json" --frames 25 --mode rasterised --no-meshes >/dev/null
"$bin" recon "$work/nii/labels.nii.gz" --labels RV=1 --out "$work/rn" --jobs 2 >/dev/null 2>&1
"$bin" recon "$work/json/contours.json" --out "$work/rj" --jobs 2 >/dev/null 2>&1
python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
a = json.load(open(f"{w}/rn/summary.json")); b = json.load(open(f"{w}/rj/summary.json"))
fails = []
if len(a["frames"]) != 25 or len(b["frames"]) != 25: fails.append("not 25 frames")
if (a["ed_frame"], a["es_frame"]) != (b["ed_frame"], b["es_frame"]):
    fails.append(f"ED/ES {a['ed_frame']}/{a['es_frame']} vs {b['ed_frame']}/{b['es_frame']}")
va = {f["frame"]: f["volume_ml"] for f in a["frames"]}; vb = {f["frame"]: f["volume_ml"] for f in b["frames"]}
ef = lambda v, s: 100 * (v[s["ed_frame"]] - v[s["es_frame"]]) / v[s["ed_frame"]]
if abs(ef(va, a) - ef(vb, b)) > 1: fails.append(f"EF {ef(va, a):.2f} vs {ef(vb, b):.2f} %")
d = [100 * (va[k] / vb[k] - 1) for k in vb]
if sum(map(abs, d)) / len(d) > 1: fails.append(f"mean |volume difference| {sum(map(abs, d)) / len(d):.2f} %")
if max(map(abs, d)) > 3: fails.append(f"largest volume difference {max(map(abs, d)):.2f} %")
print(f"label-map cycle: ED {a['ed_frame']} ES {a['es_frame']}, EF {ef(va, a):.2f} vs {ef(vb, b):.2f} %, "
      f"volume differences {min(d):.2f} to {max(d):.2f} %")
for f in fails: print("FAIL:", f)
sys.exit(1 if fails else 0)
PY
