#!/usr/bin/env bash
# NIfTI label maps against nibabel (tests/cli/nifti_crosscheck.py), run by
# Debian's interpreter, for which python3-nibabel is installed.
set -euo pipefail
bin="$1"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
/usr/bin/python3 "$(dirname "$0")/nifti_crosscheck.py" "$bin" "$work"
