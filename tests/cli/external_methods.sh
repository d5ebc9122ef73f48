#!/usr/bin/env bash
# The external-method plug-in (studies/docs/external-methods.md): the
# wrapper of `rvbench recon` reproduces the built-in graph cut's rows to the
# last digit; curated failing commands each end as a failed case with the
# right reason within the timeout plus 5 s, leave no process behind and
# change nothing else in the study; volume-only methods; --retry-failed.
set -uo pipefail
bin="$1"; src="$2"
fail() { echo "FAIL: $*"; exit 1; }
d="$(mktemp -d)"; trap 'pkill -f "sleep 4321" 2>/dev/null; rm -rf "$d"' EXIT

# 1. The shipped example: the external wrapper equals the built-in rows.
"$bin" study run "$src/studies/examples/external-methods.json" --out "$d/ex" --jobs 2 --quiet >/dev/null \
  || fail "example study"
python3 - "$d/ex/results.csv" <<'PY' || fail "wrapper rows differ from the built-in graph cut"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
by = {}
for r in rows:
    unit = r["key"].rsplit("/", 1)[0]
    by.setdefault(unit, {})[r["method"]] = r
assert len(by) == 4, len(by)
for unit, m in by.items():
    a, b = m["graph-cut"], m["graph-cut-external"]
    assert a["status"] == b["status"] == "ok", unit
    for col in a:
        # The command reports no slice count and no stage volumes: everything
        # else is measured.
        if col in ("key", "method", "contoured_slices", "volume_cut_ml", "volume_smoothed_ml"):
            continue
        assert a[col] == b[col], (unit, col, a[col], b[col])
    assert a["mean_distance_mm"] != "" and a["volume_ml"] != ""
    t = m["tiling"]
    assert t["status"] in ("ok", "failed"), t
    if t["status"] == "failed":
        assert "self-intersect" in t["error"] or "closed" in t["error"], t["error"]
print("wrapper rows equal the built-in ones in", len(by), "frames")
PY

# 1b. The same study given as a bare file name from its own folder (the
# study's folder is then the working directory, not an empty path).
(cd "$src/studies/examples" && "$bin" study run external-methods.json --out "$d/bare" --jobs 2 --quiet >/dev/null) \
  || fail "example study by a bare file name"
python3 - "$d/bare/results.csv" <<'PY' || fail "a bare study file name fails the external cases"
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["method"] == "graph-cut-external"]
assert rows and all(r["status"] == "ok" for r in rows), [(r["key"], r["error"]) for r in rows]
PY

# The report's method comparison: the wrapper's row equals the built-in
# one except for the time; the ranking sentence and the failed cases are there.
"$bin" report "$d/ex" > /dev/null 2>&1 || fail "report of the example study"
python3 - "$d/ex/report/report.md" <<'PY' || fail "method comparison section"
import sys
md = open(sys.argv[1]).read()
assert "## Method comparison" in md
section = md[md.index("## Method comparison"):]
rows = [l.split("|")[1:-1] for l in section.splitlines() if l.startswith("| graph-cut")]
rows = [r for r in rows if len(r) == 16]  # the comparison table, not the stage timings
builtin = [r for r in rows if r[0].strip() == "graph-cut"]
wrapped = [r for r in rows if r[0].strip() == "graph-cut-external"]
assert len(builtin) == 1 and len(wrapped) == 1, rows
assert builtin[0][1:-1] == wrapped[0][1:-1], (builtin, wrapped)
assert "Mean surface distance to truth over all cases with distances: " in section
assert "Closest to the true surface (lowest mean distance) in " in section
if "## Failed cases" in md:
    assert "self-intersecting" in md[md.index("## Failed cases"):]
print("method comparison rows and ranking present")
PY

# 2. Curated failures beside the graph cut.
m="$d/methods"; mkdir -p "$m" "$d/flaky"
cat > "$m/crash.sh" <<'SH'
echo "about to crash" >&2; kill -SEGV $$
SH
cat > "$m/hang.sh" <<'SH'
sleep 4321 & echo "hanging" >&2; wait
SH
cat > "$m/garbage.sh" <<'SH'
head -c 20000 /dev/urandom > "$1"
SH
cat > "$m/nothing.sh" <<'SH'
echo "wrote nothing" >&2; exit 0
SH
cat > "$m/exit3.sh" <<'SH'
echo "bad input, giving up" >&2; exit 3
SH
cat > "$m/chatty.sh" <<'SH'
yes "a line of chatter on stderr" | head -c 3000000 >&2; echo "the last line" >&2; exit 1
SH
# A tetrahedron with one face missing, and one oriented inward.
cat > "$m/open.sh" <<'SH'
printf 'v 0 0 0\nv 10 0 0\nv 0 10 0\nv 0 0 10\nf 1 3 2\nf 1 2 4\nf 2 3 4\n' > "$1"
SH
cat > "$m/inward.sh" <<'SH'
printf 'v 0 0 0\nv 10 0 0\nv 0 10 0\nv 0 0 10\nf 1 2 3\nf 1 4 2\nf 2 4 3\nf 1 3 4\n' > "$1"
SH
cat > "$m/volume.sh" <<'SH'
echo '{"volume_ml": 123.5}' > "$1"
SH
cat > "$m/badvolume.sh" <<'SH'
echo '{"volume_ml": "lots"}' > "$1"
SH
# Fails the first time it runs for a frame, succeeds after.
cat > "$m/flaky.sh" <<'SH'
marker="$FLAKY_DIR/$2"
if [ ! -e "$marker" ]; then touch "$marker"; echo "first attempt fails" >&2; exit 1; fi
echo '{"volume_ml": 42}' > "$1"
SH
ext() {  # name script output [returns]
  printf '{"name": "%s", "kind": "external", "command": ["bash", "%s", "{output}", "{frame}"], "output": "%s", "returns": "%s", "timeout_s": 2, "env": {"FLAKY_DIR": "%s"}}' \
    "$1" "$m/$2" "$3" "${4:-mesh}" "$d/flaky"
}
gc='{"name": "graph-cut", "kind": "graph-cut", "params": {"remesh": {"enabled": false}}}'
head='"format": "rvbench-study", "version": 1, "seed": 3, "cohort": {"kind": "draw", "n": 1},
 "phantom": {"family": "ellipsoid", "motion": {"frames": 4}}, "reference": "truth",
 "frames": "ed-es", "surface_frames": "ed-es"'
echo "{$head, \"name\": \"failures\", \"methods\": [$gc]}" > "$d/alone.json"
methods="$gc, $(ext crash crash.sh mesh.vtp), $(ext hang hang.sh mesh.vtp), $(ext garbage garbage.sh mesh.vtp),
 $(ext nothing nothing.sh mesh.vtp), $(ext exit3 exit3.sh mesh.vtp), $(ext chatty chatty.sh mesh.vtp),
 $(ext open open.sh mesh.obj), $(ext inward inward.sh mesh.obj), $(ext volume volume.sh volume.json volume),
 $(ext badvolume badvolume.sh volume.json volume), $(ext flaky flaky.sh volume.json volume),
 {\"name\": \"missing\", \"kind\": \"external\", \"command\": [\"/nonexistent/method\", \"{input}\"]}"
echo "{$head, \"name\": \"failures\", \"methods\": [$methods]}" > "$d/failures.json"
"$bin" study run "$d/alone.json" --out "$d/alone" --quiet >/dev/null || fail "graph cut alone"
"$bin" study run "$d/failures.json" --out "$d/f" --jobs 2 --quiet > "$d/f.out" || fail "study with failing methods exited non-zero"
pgrep -f "sleep 4321" >/dev/null && fail "the hang's background child outlived the timeout"
grep -q "20 failed" "$d/f.out" || fail "expected 20 failed cases: $(head -1 "$d/f.out")"
python3 - "$d" <<'PY' || fail "failure records"
import csv, json, sys
d = sys.argv[1]
cases = [json.loads(l) for l in open(d + "/f/results.jsonl")]
times = {r["key"]: r for r in csv.DictReader(open(d + "/f/timings.csv"))}
want = {"crash": ("signal", "signal 11"), "hang": ("timeout", "within 2 s"),
        "garbage": ("not-a-mesh", "not a readable mesh"), "nothing": ("no-output", "wrote no"),
        "exit3": ("exit", "status 3"), "chatty": ("exit", "status 1"),
        "open": ("open-mesh", "boundary edges"), "badvolume": ("bad-volume", "volume_ml"),
        "flaky": ("exit", "status 1"), "missing": ("start", "cannot start")}
seen = 0
for c in cases:
    m, v = c["method"], c["values"]
    if m in want:
        reason, text = want[m]
        assert c["status"] == "failed", (m, c["status"])
        assert v.get("failure_reason") == reason, (m, v.get("failure_reason"), c["error"])
        assert text in c["error"], (m, c["error"])
        if m != "missing":
            ms = float(times[c["key"]]["command_ms"])
            assert ms < 2000 + 5000, (m, ms)
        seen += 1
    elif m == "inward":
        assert c["status"] == "ok" and v["valid"] and "turned outward" in v["warnings"][0], c
        assert abs(v["volume_ml"] - 1000 / 6 / 1000) < 1e-12, v["volume_ml"]
    elif m == "volume":
        assert c["status"] == "ok" and v["volume_ml"] == 123.5 and "valid" not in v, c
assert seen == 20, seen
chatty = [c for c in cases if c["method"] == "chatty"][0]["values"]["stderr_tail"]
assert len(chatty) <= 4000 and chatty.endswith("the last line\n"), (len(chatty), chatty[-40:])
crash = [c for c in cases if c["method"] == "crash"][0]["values"]["stderr_tail"]
assert crash == "about to crash\n", crash
print("every failure recorded with its reason")
PY
# The graph cut's rows are those of a run without the failing methods.
grep '"method":"graph-cut"' "$d/f/results.jsonl" > "$d/gc_with.jsonl"
grep '"method":"graph-cut"' "$d/alone/results.jsonl" > "$d/gc_alone.jsonl"
[ -s "$d/gc_alone.jsonl" ] || fail "no graph-cut rows"
cmp "$d/gc_with.jsonl" "$d/gc_alone.jsonl" || fail "the failing methods changed the graph cut's rows"

# 3. Resuming keeps failed cases; --retry-failed runs only them again.
cp "$d/f/results.jsonl" "$d/before.jsonl"
"$bin" study run "$d/failures.json" --out "$d/f" > "$d/again.out" 2> "$d/again.err" || fail "resume"
cmp "$d/f/results.jsonl" "$d/before.jsonl" || fail "a plain resume changed results"
# The resumed run still counts the failed cases, and its progress lines name them.
n_failed=$(grep -c '"status":"failed"' "$d/before.jsonl")
grep -q "0 run now, [0-9]* already done, $n_failed failed" "$d/again.out" || fail "resume summary: $(head -1 "$d/again.out")"
grep -q "skipped (done; .* failed)" "$d/again.err" || fail "resume progress does not name the failed methods: $(head -3 "$d/again.err")"
! grep -q ": ok$" <(grep -F "failed" "$d/again.err") || fail "a frame with failed methods shown as ok"
"$bin" study run "$d/failures.json" --out "$d/f" --retry-failed --quiet > "$d/retry.out" || fail "retry"
grep -q "18 failed (20 failed cases run again)" "$d/retry.out" || fail "retry summary: $(head -1 "$d/retry.out")"
python3 - "$d" <<'PY' || fail "retried results"
import json, sys
d = sys.argv[1]
before = {json.loads(l)["key"]: l for l in open(d + "/before.jsonl")}
after = {json.loads(l)["key"]: l for l in open(d + "/f/results.jsonl")}
assert before.keys() == after.keys()
for k in before:
    c = json.loads(after[k])
    if c["method"] == "flaky":
        assert c["status"] == "ok" and c["values"]["volume_ml"] == 42, c
    else:
        assert before[k] == after[k], k
print("only the failed cases ran again")
PY

# 4. The biv-me input format: the wrapper through a biv-me folder.
cat > "$d/bivme.json" <<JSON
{$head, "name": "bivme",
 "methods": [{"name": "graph-cut", "kind": "graph-cut"},
  {"name": "via-bivme", "kind": "external", "input_format": "bivme",
   "command": ["bash", "$src/studies/examples/rvbench_recon.sh", "{rvbench}", "{input}", "{frame}", "{output}"]}]}
JSON
"$bin" study run "$d/bivme.json" --out "$d/b" --quiet >/dev/null || fail "bivme study"
ls "$d"/b/work/*/via-bivme/bivme/SliceInfoFile.txt >/dev/null || fail "no biv-me folder written"
python3 - "$d/b/results.jsonl" <<'PY' || fail "biv-me round trip"
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
by = {}
for r in rows:
    by.setdefault((r["subject"], r["frame"]), {})[r["method"]] = r
for k, m in by.items():
    a, b = m["graph-cut"]["values"], m["via-bivme"]["values"]
    assert m["via-bivme"]["status"] == "ok", m["via-bivme"]["error"]
    # The points round-trip through 17 significant digits: the same surface.
    assert abs(a["volume_ml"] - b["volume_ml"]) < 1e-9 * a["volume_ml"], (k, a["volume_ml"], b["volume_ml"])
print("biv-me input gives the built-in volumes")
PY
echo "external methods: ok"
