#!/usr/bin/env bash
# The gate study against tests/baselines/gate.json must pass; the same study
# with a deliberately degraded method (alpha far off, no smoothing, no
# remeshing) must fail.
set -uo pipefail
bin="$1"; src="$2"
fail() { echo "FAIL: $*"; exit 1; }
d="$(mktemp -d)"; trap 'rm -rf "$d"' EXIT
"$bin" study run "$src/studies/gate.json" --out "$d/now" --jobs 2 --quiet >/dev/null || fail "gate study"
"$bin" gate --baseline "$src/tests/baselines/gate.json" "$d/now" || fail "the gate fails on the current method"
python3 - "$src/studies/gate.json" "$d/degraded.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
for m in s["methods"]:
    if m["kind"] == "graph-cut":
        m["params"] = {"cut": {"alpha_mm": 50.0}, "smoothing": {"enabled": False}, "remesh": {"enabled": False}}
json.dump(s, open(sys.argv[2], "w"))
PY
"$bin" study run "$d/degraded.json" --out "$d/degraded" --jobs 2 --quiet >/dev/null || fail "degraded study"
"$bin" gate --baseline "$src/tests/baselines/gate.json" "$d/degraded" > "$d/table.txt"; rc=$?
cat "$d/table.txt"
[ $rc -eq 1 ] || fail "the gate passed a degraded method (exit $rc)"
grep -q "FAIL" "$d/table.txt" || fail "no failing line in the table"
echo "gate: ok"
