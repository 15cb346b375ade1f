#!/usr/bin/env bash
# The cost of the modes where points suffice: extraction + tracking per frame of never / always / aware, runs
# alternated (never, always, aware, never, ...) so that slow phases of the machine hit every mode alike; real
# YOLOv8n-320 detector, --deterministic. Ratios of the medians of the runs' means, and of their minima: the noise of
# a shared 2-core machine only adds time and comes in phases of several seconds (a run 15 % slower than the one
# before on identical work is common), so the fastest run of each mode is its least disturbed one. Check: on
# sitting_static aware has no Point-Line frame and does exactly never's work, so its ratios should read 1.
# (Not the sim's boxes: they also box the seated people that YOLOv8n never finds in the sim, and the thresholds
# calibrated with the detector then put every frame in Point-Line mode.)
# Usage: bash bench/lines_time.sh [RUNS] [FRAMES] [PRESET...]   (30 s sequences in $ILSLAM_BENCH_DATA)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${ILSLAM_BIN:-build/bin/ilslam}  # ILSLAM_BIN: a copy, to rebuild while it runs
DATA=${ILSLAM_BENCH_DATA:-$HOME/.cache/ilslam/bench}
RUNS=${1:-3}
FRAMES=${2:-450}
shift 2 || shift $# || true
PRESETS=("$@")
[ ${#PRESETS[@]} -gt 0 ] || PRESETS=(sitting_static sitting_xyz sitting_rpy sitting_halfsphere static_xyz)
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
printf '| sequence | never ms: median [runs] | always | aware | always / never: median, min | aware / never: median, min | aware Point-Line |\n'
printf '|---|---|---|---|---|---|---|\n'
for p in "${PRESETS[@]}"; do
  seq="$DATA/${p}_30s"
  [ -f "$seq/meta.json" ] || "$BIN" sim --preset "$p" --seconds 30 --out "$seq" > /dev/null
  declare -A ms=()
  share=0
  for k in $(seq "$RUNS"); do
    for mode in never always aware; do
      "$BIN" run --dataset "$seq" --out "$OUT/r" --deterministic --max-frames "$FRAMES" --lines "$mode" > "$OUT/log" 2>&1
      read -r t s < <(python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print('%.2f %.1f' % (d['time_ms']['extraction_plus_tracking']['mean'], 100*d['lines']['point_line_share']))" "$OUT/r/stats.json")
      ms[$mode]="${ms[$mode]:-} $t"
      [ "$mode" = aware ] && share=$s
    done
  done
  median() { printf '%s\n' $1 | sort -n | awk '{v[NR]=$1} END {printf "%s", v[int((NR+1)/2)]}'; }
  minimum() { printf '%s\n' $1 | sort -n | head -1; }
  n=$(median "${ms[never]}"); a=$(median "${ms[always]}"); w=$(median "${ms[aware]}")
  n0=$(minimum "${ms[never]}"); a0=$(minimum "${ms[always]}"); w0=$(minimum "${ms[aware]}")
  printf '| %s | %s [%s] | %s [%s] | %s [%s] | %.2f, %.2f | %.2f, %.2f | %s %% |\n' "$p" "$n" "${ms[never]# }" "$a" \
    "${ms[always]# }" "$w" "${ms[aware]# }" "$(python3 -c "print($a / $n)")" "$(python3 -c "print($a0 / $n0)")" \
    "$(python3 -c "print($w / $n)")" "$(python3 -c "print($w0 / $n0)")" "$share"
  unset ms
done
