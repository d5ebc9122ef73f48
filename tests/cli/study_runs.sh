#!/usr/bin/env bash
# Studies: identical results for --jobs 1 and 2, resume after SIGKILL with
# every case once and the same numbers, shards + merge, clear errors before
# any case runs.
set -uo pipefail
bin="$1"; src="$2"
fail() { echo "FAIL: $*"; exit 1; }
d="$(mktemp -d)"; trap 'rm -rf "$d"' EXIT
cat > "$d/small.json" <<'JSON'
{"format": "rvbench-study", "version": 1, "name": "small", "seed": 3,
 "cohort": {"kind": "draw", "n": 2},
 "phantom": {"family": "ellipsoid", "motion": {"frames": 4},
             "noise": {"radial_sd_mm": 0.5, "shift_sd_mm": 0.5}},
 "methods": [{"name": "graph-cut", "kind": "graph-cut", "params": {"remesh": {"enabled": false}}},
             {"name": "disc-summation", "kind": "disc-summation"}],
 "reference": "truth", "surface_frames": "none"}
JSON
"$bin" study run "$d/small.json" --out "$d/j1" --jobs 1 --quiet >/dev/null || fail "run jobs 1"
"$bin" study run "$d/small.json" --out "$d/j2" --jobs 2 --quiet >/dev/null || fail "run jobs 2"
cmp "$d/j1/results.jsonl" "$d/j2/results.jsonl" || fail "--jobs 1 and --jobs 2 differ"
cmp "$d/j1/subjects.json" "$d/j2/subjects.json" || fail "subjects.json differs"
[ "$(wc -l < "$d/j1/results.jsonl")" -eq 16 ] || fail "expected 16 cases"
# The same with surface distances to a crescent's exact truth at ED and ES,
# whose cases share one parsed truth shape and its crease samples.
cat > "$d/surf.json" <<'JSON'
{"format": "rvbench-study", "version": 1, "name": "surf", "seed": 5,
 "cohort": {"kind": "draw", "n": 1},
 "phantom": {"family": "crescent-rv", "motion": {"frames": 4}},
 "methods": [{"name": "graph-cut", "kind": "graph-cut"}],
 "reference": "truth", "frames": "ed-es", "surface_frames": "ed-es"}
JSON
"$bin" study run "$d/surf.json" --out "$d/surf1" --jobs 1 --quiet >/dev/null || fail "surface run jobs 1"
"$bin" study run "$d/surf.json" --out "$d/surf2" --jobs 2 --quiet >/dev/null || fail "surface run jobs 2"
cmp "$d/surf1/results.jsonl" "$d/surf2/results.jsonl" || fail "surface distances differ between --jobs 1 and 2"
[ "$(grep -c '"hausdorff_mm"' "$d/surf1/results.jsonl")" -eq 2 ] || fail "expected surface distances at ED and ES"
# A folder whose cases another build computed is refused (results left as
# they were), or recomputed with --rerun-stale.
[ -f "$d/j1/build.json" ] || fail "no build.json recorded"
cp -r "$d/j1" "$d/stale"
echo '{"build_id": "0.0.0-someotherbuild"}' > "$d/stale/build.json"
out=$("$bin" study run "$d/small.json" --out "$d/stale" --quiet 2>&1); rc=$?
[ $rc -eq 2 ] || fail "a stale folder was accepted (exit $rc)"
grep -q "another rvbench build (0.0.0-someotherbuild" <<<"$out" || fail "unclear stale message: $out"
cmp "$d/j1/results.jsonl" "$d/stale/results.jsonl" || fail "a refused run touched the results"
out=$("$bin" study run "$d/small.json" --out "$d/stale" --rerun-stale --quiet 2>&1) || fail "--rerun-stale: $out"
grep -q "16 cases, 16 run now, 0 already done" <<<"$out" || fail "--rerun-stale did not recompute: $out"
cmp "$d/j1/results.jsonl" "$d/stale/results.jsonl" || fail "recomputed results differ"
cmp "$d/j1/build.json" "$d/stale/build.json" || fail "build.json not updated"
# frames "ed-es": the summary counts only the ED and ES cases it runs.
sed 's/"surface_frames": "none"}/"surface_frames": "none", "frames": "ed-es"}/' "$d/small.json" > "$d/edes.json"
out=$("$bin" study run "$d/edes.json" --out "$d/edes" --quiet 2>&1) || fail "ed-es run: $out"
grep -q "8 cases, 8 run now, 0 already done, 0 failed (8 cases of frames other than ED and ES left out)" <<<"$out" ||
  fail "ed-es summary miscounts: $out"
[ "$(wc -l < "$d/edes/results.jsonl")" -eq 8 ] || fail "expected 8 ED/ES cases"
# Kill part-way, rerun: every case exactly once, same numbers.
"$bin" study run "$d/small.json" --out "$d/k" --jobs 1 --quiet >/dev/null &
pid=$!
for i in $(seq 1 100); do
  n=$(ls "$d/k/cases" 2>/dev/null | grep -c '^[^.].*json$' || true)
  [ "${n:-0}" -ge 2 ] && break
  sleep 0.1
done
kill -9 "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
done_before=$(ls "$d/k/cases" | grep -c '^[^.].*json$')
[ "$done_before" -lt 8 ] || echo "note: the run finished before it was killed"
"$bin" study run "$d/small.json" --out "$d/k" --jobs 2 --quiet >/dev/null || fail "resume"
cmp "$d/j1/results.jsonl" "$d/k/results.jsonl" || fail "resumed run differs from an uninterrupted one"
# Shards and merge.
"$bin" study run "$d/small.json" --out "$d/s0" --shard 0/2 --quiet >/dev/null || fail "shard 0"
"$bin" study run "$d/small.json" --out "$d/s1" --shard 1/2 --quiet >/dev/null || fail "shard 1"
"$bin" study merge "$d/s0" "$d/s1" --out "$d/m" >/dev/null || fail "merge"
cmp "$d/j1/results.jsonl" "$d/m/results.jsonl" || fail "merged shards differ"
echo '{"build_id": "0.0.0-someotherbuild"}' > "$d/s1/build.json"
out=$("$bin" study merge "$d/s0" "$d/s1" --out "$d/m2" 2>&1) && fail "merged shards of two builds"
grep -q "another rvbench build" <<<"$out" || fail "unclear merge message: $out"
# Clear errors before any case runs.
check_error() {
  local file="$1" text="$2"
  out=$("$bin" study run "$file" --out "$d/bad" 2>&1); rc=$?
  [ $rc -ne 0 ] || fail "accepted: $file"
  grep -q "$text" <<<"$out" || fail "unclear message for $file: $out"
  [ ! -d "$d/bad/cases" ] || fail "cases ran despite the error"
}
echo '{"format": "rvbench-study", "version": 1, "name": "x", "methods": [{"name": "m", "kind": "magic"}]}' > "$d/b1.json"
check_error "$d/b1.json" "unknown method kind 'magic'"
echo '{"format": "rvbench-study", "version": 1, "name": "x", "inputs": ["/no/such/folder"], "methods": [{"name": "m", "kind": "disc-summation"}], "reference": "m"}' > "$d/b2.json"
check_error "$d/b2.json" "does not exist"
# A label map as a study input: with its mapping it runs; without, the
# study is rejected before any case.
"$bin" phantom --out "$d/lm" --shape ellipsoid --frames 2 --format nifti --no-meshes >/dev/null || fail "phantom --format nifti"
echo '{"format": "rvbench-study", "version": 1, "name": "lm", "inputs": [{"path": "lm/labels.nii.gz", "labels": "RV=1"}], "methods": [{"name": "gc", "kind": "graph-cut"}, {"name": "disc", "kind": "disc-summation"}], "reference": "disc", "surface_frames": "none"}' > "$d/lm.json"
"$bin" study run "$d/lm.json" --out "$d/lm-run" --quiet >/dev/null 2>&1 || fail "label-map study"
[ "$(grep -c '"status":"ok"' "$d/lm-run/results.jsonl")" -eq 4 ] || fail "label-map study: expected 4 ok cases: $(head -c 300 "$d/lm-run/results.jsonl")"
echo '{"format": "rvbench-study", "version": 1, "name": "x", "inputs": ["lm/labels.nii.gz"], "methods": [{"name": "m", "kind": "disc-summation"}], "reference": "m"}' > "$d/b6.json"
check_error "$d/b6.json" "is a label map"
echo '{"format": "rvbench-study", "version": 1, "name": "x", "inputs": [{"path": "lm/labels.nii.gz", "labels": "RV=x"}], "methods": [{"name": "m", "kind": "disc-summation"}], "reference": "m"}' > "$d/b7.json"
check_error "$d/b7.json" "not an integer"
# The voxel-contours peer beside the graph cut: measured alike, its bad
# parameters rejected before any case.
echo '{"format": "rvbench-study", "version": 1, "name": "peer", "cohort": {"kind": "draw", "n": 1}, "phantom": {"family": "ellipsoid", "motion": {"frames": 2}}, "methods": [{"name": "gc", "kind": "graph-cut"}, {"name": "voxel", "kind": "voxel-contours", "params": {"resolution_mm": 0.75}}], "reference": "truth", "surface_frames": "all"}' > "$d/peer.json"
"$bin" study run "$d/peer.json" --out "$d/peer-run" --quiet >/dev/null 2>&1 || fail "voxel-contours study"
python3 - "$d/peer-run/results.csv" <<'PY' || fail "voxel-contours rows"
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["method"] == "voxel"]
assert len(rows) == 2 and all(r["status"] == "ok" and r["valid"] == "1" and r["mean_distance_mm"] for r in rows), rows
PY
echo '{"format": "rvbench-study", "version": 1, "name": "x", "methods": [{"name": "v", "kind": "voxel-contours", "params": {"resolution": 1}}]}' > "$d/b9.json"
check_error "$d/b9.json" "resolution"
echo '{"format": "rvbench-study", "version": 1, "name": "x", "methods": [{"name": "v", "kind": "voxel-contours", "params": {"resolution_mm": -1}}]}' > "$d/b10.json"
check_error "$d/b10.json" "resolution_mm must lie in"
# An RT structure set with its images as a study input.
"$bin" phantom --out "$d/rs" --shape ellipsoid --frames 2 --format rtstruct --no-meshes >/dev/null || fail "phantom --format rtstruct"
echo '{"format": "rvbench-study", "version": 1, "name": "rs", "inputs": [{"path": "rs/rtstruct.dcm", "rois": "RV=RV", "images": "rs/images"}], "methods": [{"name": "gc", "kind": "graph-cut"}, {"name": "disc", "kind": "disc-summation"}], "reference": "disc", "surface_frames": "none"}' > "$d/rs.json"
"$bin" study run "$d/rs.json" --out "$d/rs-run" --quiet >/dev/null 2>&1 || fail "rtstruct study"
[ "$(grep -c '"status":"ok"' "$d/rs-run/results.jsonl")" -eq 4 ] || fail "rtstruct study: expected 4 ok cases"
echo '{"format": "rvbench-study", "version": 1, "name": "x", "inputs": ["rs/rtstruct.dcm"], "methods": [{"name": "m", "kind": "disc-summation"}], "reference": "m"}' > "$d/b8.json"
check_error "$d/b8.json" "is an RT structure set"
echo '{"format": "rvbench-study", "version": 1, "name": "x", "methods": [{"name": "m", "kind": "disc-summation"}], "metrics": ["fun"]}' > "$d/b3.json"
check_error "$d/b3.json" "unknown key 'metrics'"
echo '{"format": "rvbench-study", "version": 1, "name": "x", "phantom": {"family": "ellipsoid", "shape_params": {"semi_axes_mm": [-1, 2, 3]}}, "methods": [{"name": "m", "kind": "disc-summation"}]}' > "$d/b4.json"
check_error "$d/b4.json" "semi-axes"
echo '{"format": "rvbench-study", "version": 1, "name": "x", "methods": [{"name": "m"' > "$d/b5.json"
check_error "$d/b5.json" "not valid JSON"
# Shipped studies all parse and validate (shapes built, inputs found).
for s in "$src"/studies/*.json; do
  "$bin" study check "$s" > "$d/check.txt" 2>&1 || fail "shipped study $s: $(cat "$d/check.txt")"
done
# and check says why a bad one is not.
"$bin" study check "$d/b4.json" > "$d/check.txt" 2>&1 && fail "study check passed a bad study"
grep -q "semi-axes" "$d/check.txt" || fail "study check: $(cat "$d/check.txt")"
echo "studies: ok"
