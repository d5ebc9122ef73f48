#!/bin/bash
# An external rvbench method that wraps `rvbench recon`: the built-in graph
# cut with the parameters given (JSON text or @file, as --params takes
# them), run as another program would be. With the same parameters its rows
# equal the built-in method's.
#
# Usage: rvbench_recon.sh RVBENCH INPUT FRAME OUTPUT [PARAMS]
#   RVBENCH  the rvbench executable ({rvbench})
#   INPUT    the case's contours ({input}: contour JSON or a biv-me folder)
#   FRAME    the frame index ({frame})
#   OUTPUT   where the mesh goes ({output}, .vtp)
set -euo pipefail
rvbench=$1 input=$2 frame=$3 output=$4 params=${5:-"{}"}
"$rvbench" recon "$input" --out recon --frames "$frame" --params "$params" --format vtp >recon.log
cp "recon/$(printf 'frame_%03d.vtp' "$frame")" "$output"
