#!/usr/bin/env bash
# The regression gate end to end: both gate studies against their committed
# baseline (tests/baselines/gate.json) must pass; copies of their runs
# degraded just past one rule each (gate_degrade: a -0.5 % bias, a lost case,
# a 0.05 mm surface offset, a non-manifold surface) must each make the gate
# exit 1 naming that rule; and a run of another study is refused.
set -uo pipefail
bin="$1"; src="$2"; degrade="$3"
base="$src/tests/baselines/gate.json"
fail() { echo "FAIL: $*"; exit 1; }
d="$(mktemp -d)"; trap 'rm -rf "$d"' EXIT
for s in gate gate-real; do
  "$bin" study run "$src/studies/$s.json" --out "$d/$s" --jobs 2 --quiet >/dev/null || fail "study $s"
done
# Any change of a gated number needs `rvbench gate --update` in the same
# change (studies/docs/gate.md): this is the check that it had one.
"$bin" gate --baseline "$base" "$d/gate" "$d/gate-real" > "$d/now.txt"; rc=$?
cat "$d/now.txt"
[ $rc -eq 0 ] || fail "the committed baseline does not match today's numbers (exit $rc): if the change is meant, run the gate studies and 'rvbench gate --update' (studies/docs/gate.md)"

# expect KIND STUDY METRIC: the degraded copy fails on METRIC.
expect() {
  local kind="$1" study="$2" metric="$3"
  "$degrade" "$kind" "$d/$study" "$d/$kind" || fail "gate_degrade $kind"
  local other=gate-real; [ "$study" = gate-real ] && other=gate
  "$bin" gate --baseline "$base" "$d/$kind" "$d/$other" > "$d/$kind.txt"; local rc=$?
  [ $rc -eq 1 ] || { cat "$d/$kind.txt"; fail "$kind: the gate exited $rc, not 1"; }
  grep -q "^FAIL $study .* $metric: " "$d/$kind.txt" || { cat "$d/$kind.txt"; fail "$kind: no failing $metric line"; }
  echo "degraded ($kind): $(grep -c '^FAIL' "$d/$kind.txt") failing lines, e.g. $(grep -m1 "^FAIL $study .* $metric: " "$d/$kind.txt")"
}
expect bias gate volume_bias_percent
expect lost gate failed_cases
expect offset gate-real mesh_distance_mm
expect nonmanifold gate-real mesh_valid

# A run of another study (or a study missing) is refused with exit 2.
"$bin" gate --baseline "$base" "$d/gate" > "$d/missing.txt" 2>&1; rc=$?
[ $rc -eq 2 ] || fail "a baseline study without a run: exit $rc, not 2"
grep -q "gate-real" "$d/missing.txt" || fail "the missing study is not named: $(cat "$d/missing.txt")"
echo "gate: ok"
