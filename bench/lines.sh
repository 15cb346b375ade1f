#!/usr/bin/env bash
# Feature-aware lines (paper Tables I and II): each sim dynamic preset plus lowtex_walking and the static/sitting
# ones, with --lines never / always / aware (the real YOLOv8n-320 detector), --no-dynamic (ORB-SLAM3-like) and
# --no-dynamic --lines always ("o3l": ORB-SLAM3 with lines and no dynamic removal, the paper's O3L column).
# Sequences are rendered once into $ILSLAM_BENCH_DATA. Runs one at a time, --deterministic (local mapping inline,
# so that a mode differing from another only in a few frames is compared without thread-timing chaos; the time
# column is extraction + tracking, which excludes that inline mapping). Times are comparable within one run.
# Usage: bash bench/lines.sh [SECONDS] [FRAMES] [PRESET...]   (FRAMES: use the first N frames, 0 = all)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${ILSLAM_BIN:-build/bin/ilslam}  # ILSLAM_BIN: a copy, to rebuild while it runs
DATA=${ILSLAM_BENCH_DATA:-$HOME/.cache/ilslam/bench}
LEN=${1:-30}
FRAMES=${2:-0}
shift 2 || shift $# || true
PRESETS=("$@")
[ ${#PRESETS[@]} -gt 0 ] || PRESETS=(walking_xyz walking_rpy walking_halfsphere walking_static sitting_xyz sitting_rpy sitting_halfsphere
                                     lowtex_walking sitting_static static_xyz)
EXTRA=${ILSLAM_BENCH_EXTRA:-}   # e.g. "--detections" to use the sim's boxes instead of the detector
MODES=${ILSLAM_BENCH_MODES:-no-dynamic o3l never always aware}  # e.g. "always aware" after a change to lines only
json() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))" "$@"; }

printf '| sequence | mode | tracked | ATE RMSE (m) | ATE S.D. | RPE trans RMSE (m) | RPE S.D. | Point-Line frames | ms per frame (mean / median) | of which lines (mean) |\n'
printf '|---|---|---|---|---|---|---|---|---|---|\n'
for p in "${PRESETS[@]}"; do
  seq="$DATA/${p}_${LEN}s"
  [ -f "$seq/meta.json" ] || "$BIN" sim --preset "$p" --seconds "$LEN" --out "$seq" > /dev/null
  det=()
  [ "$EXTRA" = "--detections" ] && det=(--detections "$seq/detections.txt")
  for mode in $MODES; do
    case $mode in
      no-dynamic) args=(--no-dynamic --lines never) ;;
      o3l) args=(--no-dynamic --lines always) ;;
      *) args=(--lines "$mode" "${det[@]}") ;;
    esac
    out="$seq/lines_$mode${EXTRA:+_oracle}"
    "$BIN" run --dataset "$seq" --out "$out" --deterministic --max-frames "$FRAMES" "${args[@]}" > "$out.log" 2>&1
    s="$out/stats.json"
    json "$s" "'| $p | $mode | %.1f %% | %.4f | %.4f | %.4f | %.4f | %.1f %% | %.1f / %.1f | %.2f |' % (100*d['frames_tracked']/d['frames'], d['ate']['rmse'], d['ate']['std'], d['rpe']['trans_rmse'], d['rpe']['trans_std'], 100*d['lines']['point_line_share'], d['time_ms']['extraction_plus_tracking']['mean'], d['time_ms']['extraction_plus_tracking']['median'], d['lines']['time_ms_per_frame'])"
  done
done
