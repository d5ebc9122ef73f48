#!/usr/bin/env bash
# Reports: every referenced image exists and is a non-empty PNG; the tables
# hold the numbers of the results files; rebuilding gives the same tables;
# empty and foreign folders get a clear message.
set -uo pipefail
bin="$1"
fail() { echo "FAIL: $*"; exit 1; }
d="$(mktemp -d)"; trap 'rm -rf "$d"' EXIT
cat > "$d/s.json" <<'JSON'
{"format": "rvbench-study", "version": 1, "name": "report-check", "seed": 5,
 "cohort": {"kind": "draw", "n": 4},
 "phantom": {"family": "ellipsoid", "motion": {"frames": 4}, "noise": {"radial_sd_mm": 0.5}},
 "methods": [{"name": "graph-cut", "kind": "graph-cut", "params": {"remesh": {"enabled": false}}},
             {"name": "disc-summation", "kind": "disc-summation"}],
 "reference": "disc-summation", "surface_frames": "none"}
JSON
"$bin" study run "$d/s.json" --out "$d/run" --jobs 2 --quiet >/dev/null || fail "study run"
render=(env)
rendering=0
command -v xvfb-run >/dev/null 2>&1 && render=(xvfb-run -a) && rendering=1
# Under the sanitizers, LeakSanitizer's stop-the-world tracer crashes now
# and then at exit while Mesa's rendering threads are alive ("Tracer caught
# signal 11", google/sanitizers#1353): leak checking is off for rendered
# reports only; address and UB checks stay on, and every other command
# keeps its leak check.
if [ "${2:-OFF}" = "ON" ] && [ "$rendering" = 1 ]; then
  render=(env "ASAN_OPTIONS=${ASAN_OPTIONS:-}:detect_leaks=0" xvfb-run -a)
fi
"${render[@]}" "$bin" report "$d/run" > "$d/out.txt" || fail "report"
html="$d/run/report/report.html"; md="$d/run/report/report.md"
[ -s "$html" ] && [ -s "$md" ] || fail "report files missing"
grep -o '!\[[^]]*\]([^)]*\.png)' "$md" | sed 's/.*(\(.*\))/\1/' > "$d/images.txt"
if [ "$rendering" = 1 ]; then
  [ -s "$d/images.txt" ] || fail "no figures in the Markdown report"
  while read -r img; do
    f="$d/run/report/$img"
    [ -s "$f" ] || fail "missing image $img"
    head -c 8 "$f" | od -An -tx1 | tr -d ' \n' | grep -q '^89504e470d0a1a0a$' || fail "$img is not a PNG"
  done < "$d/images.txt"
  n_html=$(grep -o 'data:image/png;base64' "$html" | wc -l)
  [ "$n_html" -eq "$(wc -l < "$d/images.txt")" ] || fail "HTML and Markdown hold different figure counts"
else
  grep -q "no display available" "$md" || fail "no note about the missing display"
fi
# The ED/ES table holds the numbers of the results: EDV of graph-cut by subject from subjects.json.
python3 - "$d/run" <<'PY' || fail "table does not match the results"
import json, sys, statistics, re
run = sys.argv[1]
subs = json.load(open(f"{run}/subjects.json"))
ed = [s["edv_ml"] for s in subs if s["method"] == "graph-cut"]
mean = statistics.mean(ed)
md = open(f"{run}/report/report.md").read()
row = [l for l in md.splitlines() if l.startswith("| ED | graph-cut | disc-summation |")]
assert row, "no ED row"
assert f"{mean:.1f}" in row[0], (mean, row[0])
PY
# The warnings section counts what results.jsonl holds (and is absent without warnings).
python3 - "$d/run" <<'PY' || fail "warnings section does not match the results"
import json, sys
run = sys.argv[1]
rows = [json.loads(l) for l in open(f"{run}/results.jsonl") if l.strip()]
warned = [r for r in rows if "warnings" in r.get("values", {})]
n = sum(len(r["values"]["warnings"]) for r in warned)
md = open(f"{run}/report/report.md").read()
if warned:
    assert "## Reconstruction warnings" in md
    assert f"{n} warnings in {len(warned)} cases" in md, (n, len(warned))
else:
    assert "## Reconstruction warnings" not in md
PY
# The volume-bias row of the graph cut: the mean signed error of its cases.
python3 - "$d/run" <<'PY' || fail "volume-bias section does not match the results"
import json, sys
run = sys.argv[1]
rows = [json.loads(l) for l in open(f"{run}/results.jsonl") if l.strip()]
e = [r["values"]["error_percent"] for r in rows if r["method"] == "graph-cut" and r["status"] == "ok"]
md = open(f"{run}/report/report.md").read()
assert "## Volume bias" in md
row = [l for l in md.splitlines() if l.startswith("| graph-cut | ellipsoid |")]
assert row, "no graph-cut row in the volume-bias table"
m = sum(e) / len(e)
assert f"| {len(e)} | {'+' if m >= 0 else ''}{m:.2f} &plusmn;" in row[0], (m, len(e), row[0])
PY
cp "$md" "$d/first.md"
"$bin" report "$d/run" --no-model >/dev/null || fail "report rebuild"
diff <(grep '^|' "$d/first.md" | grep -v -e generated -e machine) <(grep '^|' "$md" | grep -v -e generated -e machine) >/dev/null || fail "rebuilt tables differ"
mkdir -p "$d/empty"
out=$("$bin" report "$d/empty" 2>&1); [ $? -ne 0 ] || fail "empty folder accepted"
grep -q "not a study run folder" <<<"$out" || fail "unclear message: $out"
# The validation page: one section per run folder, stamped with the build,
# its ED/ES row the report's, and its case counts those of results.jsonl.
"$bin" validation "$d/run" "$d/run" --out "$d/validation.md" >/dev/null || fail "validation page"
python3 - "$d" "$("$bin" --version)" <<'PY' || fail "validation page does not match the results"
import json, sys
d, version = sys.argv[1], sys.argv[2]
page = open(f"{d}/validation.md").read()
commit = version.split("(")[-1].rstrip(")\n ")
assert f"commit {commit}" in page, (commit, page[:300])
assert page.count("## report-check") == 2, "one section per folder"
report = open(f"{d}/run/report/report.md").read()
ed = [l for l in report.splitlines() if l.startswith("| ED | graph-cut | disc-summation |")]
assert ed and ed[0] in page, "ED row differs from the report's"
rows = [json.loads(l) for l in open(f"{d}/run/results.jsonl") if l.strip()]
n = sum(1 for r in rows if r["method"] == "graph-cut" and r["status"] == "ok")
assert any(l.startswith(f"| graph-cut | {n} | 0 |") for l in page.splitlines()), n
PY
out=$("$bin" validation "$d/empty" --out "$d/v2.md" 2>&1); [ $? -eq 2 ] || fail "validation of an empty folder: exit $?"
grep -q "not a study run folder" <<<"$out" || fail "unclear validation message: $out"
[ ! -e "$d/v2.md" ] || fail "validation page written for a failed run"
# A study with nothing to draw (one subject, volumes only, two frames) says
# nothing about a display, with or without one.
cat > "$d/v.json" <<'JSON'
{"format": "rvbench-study", "version": 1, "name": "volumes-only", "seed": 5,
 "phantom": {"family": "ellipsoid", "motion": {"frames": 2}},
 "methods": [{"name": "disc-summation", "kind": "disc-summation"}],
 "reference": "truth", "surface_frames": "none"}
JSON
out=$("$bin" study run "$d/v.json" --out "$d/vrun" --quiet 2>&1) || fail "volumes-only study run: $out"
# One subject: the pair's volumes and why no statistics, not only the reason.
grep -q "^ED  disc-summation  *truth  *1  *[0-9.]* .*1 pair: too few for r, p and limits" <<<"$out" || fail "one pair not shown: $out"
out=$(env -u DISPLAY "$bin" report "$d/vrun" 2>&1) || fail "volumes-only report: $out"
grep -q "(0 figures)" <<<"$out" || fail "volumes-only report drew figures: $out"
! grep -qi "display" <<<"$out" || fail "a display asked for with nothing to draw: $out"
vmd="$d/vrun/report/report.md"
# Table I shows what the subject holds: no age or BSA, the shape's own volumes.
grep -qF "| subject-01 | F | - | - | 800 | the shape's own | 45 % of EDV |" "$vmd" || fail "Table I: $(grep -A3 'Table I' "$vmd")"
# A volume-only method has no surface to be valid: '-' in every table.
grep -qF "| base | disc-summation | 2 | 0 |" "$vmd" || fail "no accuracy row: $(grep disc-summation "$vmd")"
grep "| base | disc-summation | 2 | 0 |" "$vmd" | grep -q "| - | - | - | - | - |$" || fail "disc summation given a validity: $(grep '| base | disc-summation' "$vmd")"
echo "report checks: ok"
