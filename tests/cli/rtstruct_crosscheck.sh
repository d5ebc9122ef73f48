#!/usr/bin/env bash
# RT structure sets against pydicom (tests/cli/rtstruct_crosscheck.py), run by
# Debian's interpreter, for which python3-pydicom is installed.
set -euo pipefail
bin="$1"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
/usr/bin/python3 "$(dirname "$0")/rtstruct_crosscheck.py" "$bin" "$work"
