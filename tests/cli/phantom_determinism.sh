#!/usr/bin/env bash
# The same seed gives byte-identical phantom files; another seed does not.
set -euo pipefail
bin="$1"
d="$(mktemp -d)"
trap 'rm -rf "$d"' EXIT
args=(--shape crescent-rv --frames 5 --noise-radial-mm 1 --noise-shift-mm 1 --basal-drop 0.3 --mesh-edge 2)
"$bin" phantom "${args[@]}" --seed 4 --out "$d/a" >/dev/null
"$bin" phantom "${args[@]}" --seed 4 --out "$d/b" >/dev/null
"$bin" phantom "${args[@]}" --seed 5 --out "$d/c" >/dev/null
for f in contours.json truth.json reference/frame_000.vtp; do
  cmp "$d/a/$f" "$d/b/$f" || { echo "FAIL: $f differs between identical runs"; exit 1; }
done
if cmp -s "$d/a/contours.json" "$d/c/contours.json"; then echo "FAIL: seed has no effect"; exit 1; fi
ls "$d"/a/.*tmp* 2>/dev/null && { echo "FAIL: temporary files left behind"; exit 1; }
echo "phantom determinism: ok"
