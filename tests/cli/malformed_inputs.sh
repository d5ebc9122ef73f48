#!/usr/bin/env bash
# Every file of the malformed-input corpus (tests/malformed/cases.tsv) is
# rejected with a clear message and the documented exit code: no crash
# (signal), no hang (60 s limit), no unbounded memory (4 GiB address-space
# limit), and nothing written to the output folder as if it had worked.
set -uo pipefail
bin="$1"; corpus="$2"; sanitized="${3:-OFF}"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
failures=0; n=0
# ASan reserves a large shadow address space: the memory limit applies to the plain build only.
if [ "$sanitized" != ON ]; then ulimit -v $((4 * 1024 * 1024)); fi
while IFS=$'\t' read -r kind rel rc want; do
  [[ -z "$kind" || "$kind" == \#* ]] && continue
  n=$((n + 1))
  out="$work/out-$n"
  case "$kind" in
    recon) cmd=("$bin" recon "$corpus/$rel" --out "$out" --jobs 1) ;;
    recon-labels) cmd=("$bin" recon "$corpus/$rel" --labels RV=1 --out "$out" --jobs 1) ;;
    recon-rois) cmd=("$bin" recon "$corpus/$rel" --roi RV=RV --out "$out" --jobs 1) ;;
    recon-rois-images) cmd=("$bin" recon "$corpus/$rel" --roi RV=RV --images "$(dirname "$corpus/$rel")/images" --out "$out" --jobs 1) ;;
    study) cmd=("$bin" study run "$corpus/$rel" --out "$out" --jobs 1) ;;
    measure) cmd=("$bin" measure "$corpus/$rel" --out "$out/measure.json") ;;
    *) echo "FAIL: unknown kind '$kind' in cases.tsv"; failures=$((failures + 1)); continue ;;
  esac
  msg="$(timeout 60 "${cmd[@]}" 2>&1 >/dev/null)"; got=$?
  if [ "$got" -eq 124 ]; then
    echo "FAIL: $rel: hangs (killed after 60 s)"; failures=$((failures + 1)); continue
  fi
  if [ "$got" -ge 128 ] || grep -q "AddressSanitizer\|runtime error:\|terminate called" <<<"$msg"; then
    echo "FAIL: $rel: crashed (exit $got): $(echo "$msg" | head -3)"; failures=$((failures + 1)); continue
  fi
  if [ "$got" -ne "$rc" ]; then
    echo "FAIL: $rel: exit $got, expected $rc: $(echo "$msg" | head -3)"; failures=$((failures + 1)); continue
  fi
  if ! grep -qiF -- "$want" <<<"$msg"; then
    echo "FAIL: $rel: message lacks '$want': $(echo "$msg" | head -3)"; failures=$((failures + 1)); continue
  fi
  if [ "$rc" -ne 0 ]; then
    # The message names the input it rejects.
    name="$(basename "$rel")"
    if ! grep -qF -- "$name" <<<"$msg"; then
      echo "FAIL: $rel: message does not name the input: $(echo "$msg" | head -3)"; failures=$((failures + 1)); continue
    fi
    # Nothing is written as if it had worked: no mesh of a rejected recon
    # (its summary.json may list the failed frames), no file at all of a
    # rejected study (it is checked before any case runs).
    if [[ "$kind" == recon* ]]; then written="$(find "$out" -type f -name 'frame_*' 2>/dev/null | head -3)"
    else written="$(find "$out" -type f 2>/dev/null | head -3)"; fi
    if [ -n "$written" ]; then
      echo "FAIL: $rel: rejected, but files were written: $written"; failures=$((failures + 1)); continue
    fi
  fi
  echo "ok   $rel (exit $got): $(echo "$msg" | head -1)"
done < "$corpus/cases.tsv"
echo "malformed inputs: $n cases, $failures failures"
[ "$n" -gt 0 ] && [ "$failures" -eq 0 ]
