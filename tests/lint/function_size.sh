#!/usr/bin/env bash
# Fails when a function in a *.cpp outside tests/ is longer than the limit
# (lines from its signature to its closing brace, as Universal Ctags reads
# them; lambdas count inside the function that holds them and on their own).
# Usage: function_size.sh SOURCE_DIR [MAX_LINES]
set -euo pipefail
src="$1"; max="${2:-100}"
cd "$src"
command -v ctags >/dev/null || { echo "function_size: universal-ctags is not installed" >&2; exit 1; }
files=$(git ls-files '*.cpp' | grep -v '^tests/' || true)
[ -n "$files" ] || { echo "function_size: no sources found under $src" >&2; exit 1; }
# shellcheck disable=SC2086
long=$(ctags -x --c++-kinds=f --fields=+ne --_xformat="%{end} %n %F %N" $files |
  awk -v max="$max" '$1 != "" && $1 - $2 + 1 > max { printf "%s:%s %s (%d lines)\n", $3, $2, $4, $1 - $2 + 1 }' |
  sort)
if [ -n "$long" ]; then
  echo "functions longer than $max lines (split them along their steps):" >&2
  echo "$long" >&2
  exit 1
fi
echo "function size: every function in $(echo "$files" | wc -l) sources has at most $max lines"
