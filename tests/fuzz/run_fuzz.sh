#!/usr/bin/env bash
# Runs one libFuzzer target for a bounded time from its seed corpus.
#   run_fuzz.sh FUZZER TARGET SOURCE_DIR SECONDS
# Seeds: tests/fuzz/seeds/TARGET plus, for the readers, the valid examples and
# the malformed-input corpus. New inputs go to a scratch copy; a crash leaves
# its reproducer in tests/fuzz/ of the build folder (crash-*), named in the log.
set -euo pipefail
fuzzer="$1"; target="$2"; src="$3"; seconds="$4"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
mkdir -p "$work/corpus"
cp -r "$src/tests/fuzz/seeds/$target/." "$work/corpus/" 2>/dev/null || true
case "$target" in
  contours_json) cp "$src"/recon/examples/*.json "$src"/tests/malformed/contours/*.json "$work/corpus/" ;;
  nifti)
    cp "$src"/tests/malformed/nifti/* "$work/corpus/"
    # The same maps gzip-compressed: the .nii.gz path of the reader.
    for f in "$src"/tests/fuzz/seeds/nifti/* "$src"/tests/malformed/nifti/*; do
      gzip -n -c "$f" > "$work/corpus/$(basename "$f").gz"
    done ;;
  mesh) cp "$src"/tests/malformed/meshes/* "$work/corpus/" ;;
  rtstruct) cp "$src"/tests/malformed/rtstruct/* "$src"/tests/malformed/rtstruct-images/*.dcm "$work/corpus/" ;;
  study) cp "$src"/studies/*.json "$src"/tests/malformed/studies/*.json "$work/corpus/" ;;
  bivme)
    # One seed per malformed biv-me folder: SliceInfo, form feed, GPFile.
    for d in "$src"/tests/malformed/bivme/*/; do
      n="$(basename "$d")"
      { cat "$d/SliceInfoFile.txt" 2>/dev/null || true; printf '\f'; cat "$d/GPFile_000.txt" 2>/dev/null || true; } > "$work/corpus/$n"
    done
    # The real cases (../shared/data): SliceInfo and frame 0, cut to the
    # fuzzer's 64 KiB input length at a line end.
    for d in "$src"/../shared/data/bivme-*/; do
      [ -f "$d/SliceInfoFile.txt" ] || continue
      { cat "$d/SliceInfoFile.txt"; printf '\f'; cat "$d/GPFile_000.txt"; } > "$work/whole"
      head -c 65000 "$work/whole" | sed '$d' > "$work/corpus/real-$(basename "$d")"
    done ;;
esac
echo "fuzz_$target: $(ls "$work/corpus" | wc -l) seeds, ${seconds} s"
# -rss_limit_mb bounds memory, -timeout flags a hang of a single input.
# -seed=1: the same exploration on every CI run, so a finding reproduces.
# The mesh readers' target: VTK's own leaks on malformed files are
# suppressed (lsan-vtk-readers.supp names them); every other leak counts.
if [ "$target" = mesh ]; then
  export LSAN_OPTIONS="${LSAN_OPTIONS:+$LSAN_OPTIONS:}suppressions=$src/tests/fuzz/lsan-vtk-readers.supp"
fi
"$fuzzer" -seed=1 -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -max_len=65536 \
  -print_final_stats=1 -artifact_prefix="$PWD/fuzz-$target-" "$work/corpus"
