#!/usr/bin/env bash
# Dynamic-object removal on synthetic dynamic sequences: --no-dynamic (ORB-SLAM3-like), oracle detections (the
# sim's boxes) and the real YOLOv8n-320 detector, with the removal quality against the sim's people masks.
# Sequences are rendered once into $ILSLAM_BENCH_DATA. Usage: bash bench/dynamic.sh [SECONDS] [PRESET...]
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${ILSLAM_BIN:-build/bin/ilslam}  # ILSLAM_BIN: a copy, to rebuild while it runs
DATA=${ILSLAM_BENCH_DATA:-$HOME/.cache/ilslam/bench}
LEN=${1:-30}
shift || true
PRESETS=("$@")
[ ${#PRESETS[@]} -gt 0 ] || PRESETS=(walking_xyz walking_rpy walking_halfsphere walking_static sitting_xyz)
field() { echo "$1" | sed -n "s/.*\"$2\":\([-0-9.e]*\).*/\1/p" | head -1; }

printf '| sequence | mode | tracked | lost events | ATE RMSE (m) | ATE S.D. | RPE trans (m) | recall | false removals regions / geometric checks | detector ms | frame ms | fps |\n'
printf '|---|---|---|---|---|---|---|---|---|---|---|---|\n'
for p in "${PRESETS[@]}"; do
  seq="$DATA/${p}_${LEN}s"
  [ -f "$seq/meta.json" ] || "$BIN" sim --preset "$p" --seconds "$LEN" --out "$seq" > /dev/null
  for mode in no-dynamic oracle yolo; do
    case $mode in
      no-dynamic) args=(--no-dynamic) ;;
      oracle) args=(--detections "$seq/detections.txt") ;;
      yolo) args=() ;;
    esac
    # Points only (--lines never): this benchmark measures the removal of dynamic points; lines: bench/lines.sh.
    "$BIN" run --dataset "$seq" --out "$seq/$mode" --lines never "${args[@]}" > "$seq/$mode.log" 2>&1
    flat=$(tr -d '\n ' < "$seq/$mode/stats.json")
    frames=$(field "$flat" frames); tracked=$(field "$flat" frames_tracked); lost=$(field "$flat" lost_events)
    ate=$(echo "$flat" | sed -n 's/.*"ate":{"pairs":[0-9]*,"rmse":\([-0-9.e]*\),"std":\([-0-9.e]*\)}.*/\1 \2/p')
    rpe=$(echo "$flat" | sed -n 's/.*"rpe":{"pairs":[0-9]*,"trans_rmse":\([-0-9.e]*\).*/\1/p')
    recall=$(field "$flat" recall); f1=$(field "$flat" false_removal_share_regions); f2=$(field "$flat" false_removal_share_epipolar)
    det=$(echo "$flat" | sed -n 's/.*"detector_ms":{"median":\([-0-9.e]*\).*/\1/p')
    frm=$(echo "$flat" | sed -n 's/.*"frame":{"median":\([-0-9.e]*\).*/\1/p')
    wall=$(field "$flat" wall_s)
    awk -v p="$p" -v m="$mode" -v f="$frames" -v t="$tracked" -v l="$lost" -v a="$ate" -v r="$rpe" -v rc="${recall:-0}" \
        -v f1="${f1:-0}" -v f2="${f2:-0}" -v d="${det:-0}" -v fr="$frm" -v w="$wall" 'BEGIN {
      split(a, ar, " ");
      printf "| %s | %s | %.1f %% | %d | %.4f | %.4f | %.4f | %.1f %% | %.1f %% / %.1f %% | %.1f | %.1f | %.1f |\n",
             p, m, 100 * t / f, l, ar[1], ar[2], r, 100 * rc, 100 * f1, 100 * f2, d, fr, f / w }'
  done
done
