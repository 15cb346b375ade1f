#!/usr/bin/env bash
# The held-back validation set of the harder sim (docs/sim.md, "Validation split"): report on it, never tune on it.
# Each preset+seed is rendered once into $ILSLAM_VALIDATE_DATA; `ilslam run` then runs with the real detector
# (YOLOv8n-320) and with the sim's oracle boxes (--detections), once --deterministic and REPEATS times threaded
# (as users run it: median and min-max of the threaded runs). One table: ATE RMSE, lost events, frames tracked.
# Usage: bash bench/validate.sh [SECONDS] [REPEATS] [PRESET:SEED ...]
#   default: every held-back preset with seeds 11..15 (scene seed = seed + 10), 30 s, 5 threaded repeats.
#   smoke test: bash bench/validate.sh 3 1 walking_xyz_hard:11
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${ILSLAM_BIN:-build/bin/ilslam}
DATA=${ILSLAM_VALIDATE_DATA:-$HOME/.cache/ilslam/validate}
LEN=${1:-30}
REPEATS=${2:-5}
shift 2 || shift $# || true
ITEMS=("$@")
if [ ${#ITEMS[@]} -eq 0 ]; then
  for p in walking_xyz_hard walking_rpy_hard walking_halfsphere_hard walking_static_hard sitting_xyz_hard \
           close_walkers people_at_start lab_walking corridor_walking window_turn static_office_fr1; do
    for s in 11 12 13 14 15; do ITEMS+=("$p:$s"); done
  done
fi
field() { echo "$1" | sed -n "s/.*\"$2\":\([-0-9.e]*\).*/\1/p" | head -1; }
ate() { echo "$1" | sed -n 's/.*"ate":{"pairs":[0-9]*,"rmse":\([-0-9.e]*\).*/\1/p'; }
# One run: prints "ate lost tracked_share".
run_one() {
  local seq=$1 out=$2; shift 2
  "$BIN" run --dataset "$seq" --out "$out" "$@" > "$out.log" 2>&1 || { echo "nan nan nan"; return; }
  local flat; flat=$(tr -d '\n ' < "$out/stats.json")
  awk -v a="$(ate "$flat")" -v l="$(field "$flat" lost_events)" -v t="$(field "$flat" frames_tracked)" \
      -v f="$(field "$flat" frames)" 'BEGIN { printf "%s %s %.4f\n", a, l, t / f }'
}

printf '| sequence | boxes | ATE det. (m) | lost det. | tracked det. | ATE threaded median [min-max] (m) | lost threaded (max) | tracked threaded (min) |\n'
printf '|---|---|---|---|---|---|---|---|\n'
for item in "${ITEMS[@]}"; do
  preset=${item%%:*}; seed=${item##*:}
  seq="$DATA/${preset}_s${seed}_${LEN}s"
  [ -f "$seq/meta.json" ] || "$BIN" sim --preset "$preset" --seed "$seed" --scene-seed $((seed + 10)) \
      --seconds "$LEN" --out "$seq" > /dev/null
  for boxes in yolo oracle; do
    args=()
    [ "$boxes" = oracle ] && args=(--detections "$seq/detections.txt")
    read -r d_ate d_lost d_tr < <(run_one "$seq" "$seq/${boxes}_det" --deterministic "${args[@]}")
    t_ates=(); t_lost=0; t_tr=1
    for r in $(seq 1 "$REPEATS"); do
      read -r a l t < <(run_one "$seq" "$seq/${boxes}_thr$r" "${args[@]}")
      t_ates+=("$a")
      t_lost=$(awk -v x="$t_lost" -v y="$l" 'BEGIN { print (y > x ? y : x) }')
      t_tr=$(awk -v x="$t_tr" -v y="$t" 'BEGIN { print (y < x ? y : x) }')
    done
    stats=$(printf '%s\n' "${t_ates[@]}" | sort -g | awk '{ v[NR] = $1 } END {
      m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2; printf "%.4f [%.4f-%.4f]", m, v[1], v[NR] }')
    printf '| %s seed %s | %s | %.4f | %s | %.1f %% | %s | %s | %.1f %% |\n' "$preset" "$seed" "$boxes" "$d_ate" \
        "$d_lost" "$(awk -v t="$d_tr" 'BEGIN { print 100 * t }')" "$stats" "$t_lost" \
        "$(awk -v t="$t_tr" 'BEGIN { print 100 * t }')"
  done
done
