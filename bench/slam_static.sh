#!/usr/bin/env bash
# SLAM core on static synthetic sequences (no people): accuracy, tracking, speed and memory, against OpenCV's
# frame-to-frame RGB-D odometry on the same data. Sequences are rendered once into $ILSLAM_BENCH_DATA.
# Usage: bash bench/slam_static.sh [SECONDS] [PRESET...]
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${ILSLAM_BIN:-build/bin/ilslam}  # ILSLAM_BIN: a copy, to rebuild while it runs
DATA=${ILSLAM_BENCH_DATA:-$HOME/.cache/ilslam/bench}
LEN=${1:-30}
shift || true
PRESETS=("$@")
[ ${#PRESETS[@]} -gt 0 ] || PRESETS=(static_xyz static_rpy static_halfsphere)
json() { sed -n "s/.*\"$2\": *\([-0-9.e]*\).*/\1/p" "$1" | head -1; }
jsonk() { tr -d '\n ' < "$1" | sed -n "s/.*\"$2\":{\"median\":\([-0-9.e]*\),\"mean\":\([-0-9.e]*\)}.*/\1/p"; }

printf '| sequence | frames | tracked | lost events | keyframes | ATE RMSE (m) | RPE trans (m) | extraction+tracking median (ms) | frame median (ms) | x real time | peak MB | odometry ATE (m) | odometry / SLAM ATE |\n'
printf '|---|---|---|---|---|---|---|---|---|---|---|---|---|\n'
for p in "${PRESETS[@]}"; do
  seq="$DATA/${p}_${LEN}s"
  [ -f "$seq/meta.json" ] || "$BIN" sim --preset "$p" --seconds "$LEN" --out "$seq" > /dev/null
  # The SLAM core alone: no dynamic-object removal (there is nothing dynamic in these sequences).
  "$BIN" run --dataset "$seq" --out "$seq/slam" --no-dynamic --lines never > "$seq/slam.log" 2>&1
  "$BIN" odometry --dataset "$seq" --out "$seq/odometry.txt" > "$seq/odometry.log" 2>&1
  s="$seq/slam/stats.json"
  flat=$(tr -d '\n ' < "$s")
  frames=$(echo "$flat" | sed -n 's/.*"frames":\([0-9]*\),.*/\1/p')
  tracked=$(echo "$flat" | sed -n 's/.*"frames_tracked":\([0-9]*\),.*/\1/p')
  lost=$(echo "$flat" | sed -n 's/.*"lost_events":\([0-9]*\),.*/\1/p')
  kfs=$(echo "$flat" | sed -n 's/.*"keyframes":\([0-9]*\),.*/\1/p')
  ate=$(echo "$flat" | sed -n 's/.*"ate":{"pairs":[0-9]*,"rmse":\([-0-9.e]*\).*/\1/p')
  rpe=$(echo "$flat" | sed -n 's/.*"rpe":{"pairs":[0-9]*,"trans_rmse":\([-0-9.e]*\).*/\1/p')
  et=$(echo "$flat" | sed -n 's/.*"extraction_plus_tracking":{"median":\([-0-9.e]*\).*/\1/p')
  frm=$(echo "$flat" | sed -n 's/.*"frame":{"median":\([-0-9.e]*\).*/\1/p')
  wall=$(echo "$flat" | sed -n 's/.*"wall_s":\([-0-9.e]*\).*/\1/p')
  len=$(echo "$flat" | sed -n 's/.*"sequence_s":\([-0-9.e]*\).*/\1/p')
  mem=$(echo "$flat" | sed -n 's/.*"peak_memory_mb":\([-0-9.e]*\).*/\1/p')
  odo=$("$BIN" eval ate "$seq/groundtruth.txt" "$seq/odometry.txt" --json 2>/dev/null | sed -n 's/.*"rmse":\([-0-9.e]*\).*/\1/p')
  awk -v p="$p" -v f="$frames" -v t="$tracked" -v l="$lost" -v k="$kfs" -v a="$ate" -v r="$rpe" -v e="$et" \
      -v fr="$frm" -v w="$wall" -v n="$len" -v m="$mem" -v o="$odo" 'BEGIN {
    printf "| %s | %d | %.1f %% | %d | %d | %.4f | %.4f | %.1f | %.1f | %.2f | %.0f | %.4f | %.1f |\n",
           p, f, 100 * t / f, l, k, a, r, e, fr, n / w, m, o, o / a }'
done
