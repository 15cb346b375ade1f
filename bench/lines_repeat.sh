#!/usr/bin/env bash
# never / always / aware compared by the median ATE of repeated runs as users run them (local mapping on its own
# thread, so each run differs a little): the deterministic bench/lines.sh compares one trajectory per mode, whose
# differences are often of the size of the map's run-to-run chaos. Real YOLOv8n-320 detector.
# Usage: bash bench/lines_repeat.sh [RUNS] [FRAMES] [PRESET...]   (30 s sequences in $ILSLAM_BENCH_DATA)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=build/bin/ilslam
DATA=${ILSLAM_BENCH_DATA:-$HOME/.cache/ilslam/bench}
RUNS=${1:-3}
FRAMES=${2:-450}
shift 2 || shift $# || true
PRESETS=("$@")
[ ${#PRESETS[@]} -gt 0 ] || PRESETS=(walking_xyz walking_rpy walking_halfsphere walking_static sitting_xyz lowtex_walking)
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
printf '| sequence | never ATE (mm): median [runs] | always | aware |\n|---|---|---|---|\n'
for p in "${PRESETS[@]}"; do
  seq="$DATA/${p}_30s"
  [ -f "$seq/meta.json" ] || "$BIN" sim --preset "$p" --seconds 30 --out "$seq" > /dev/null
  row="| $p |"
  for mode in never always aware; do
    vals=()
    for k in $(seq "$RUNS"); do
      "$BIN" run --dataset "$seq" --out "$OUT/r" --max-frames "$FRAMES" --lines "$mode" > "$OUT/log" 2>&1
      vals+=("$(python3 -c "import json,sys; print('%.1f' % (1000*json.load(open(sys.argv[1]))['ate']['rmse']))" "$OUT/r/stats.json")")
    done
    row="$row $(printf '%s\n' "${vals[@]}" | sort -n | awk '{v[NR]=$1} END {printf "%s", v[int((NR+1)/2)]}') [${vals[*]}] |"
  done
  echo "$row"
done
