#!/usr/bin/env bash
# What the back end costs tracking (issue 19: pose graph + global BA must not raise tracking's median frame time by
# more than 5 %): threaded runs, as users run them, with loop closing off (--no-loop) and on, alternated (off, on,
# off, ...) so that slow phases of the machine hit both alike; real YOLOv8n-320 detector. Per run the medians of
# tracking's time per frame and of the whole frame; per sequence the median over the runs, the ratio on / off, and
# the loops closed and global BAs run (from stats.json).
# Usage: bash bench/backend_time.sh [RUNS] [SEQUENCE_DIR...]   (default: 5 runs of the kidnap suite's 40 s loops)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${ILSLAM_BIN:-build/bin/ilslam}  # ILSLAM_BIN: a copy, to rebuild while it runs
DATA=${ILSLAM_BENCH_DATA:-$HOME/.cache/ilslam/bench}
RUNS=${1:-5}
shift || true
SEQS=("$@")
if [ ${#SEQS[@]} -eq 0 ]; then
  for p in loop_static loop_walking; do
    seq="$DATA/${p}_seed1_40s"
    [ -f "$seq/meta.json" ] || "$BIN" sim --preset "$p" --seconds 40 --out "$seq" > /dev/null
    SEQS+=("$seq")
  done
fi
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
field() {  # stats.json -> "tracking_median frame_median loops global_ba_runs global_ba_ms ate_mm"
  python3 -c "
import json, sys
d = json.load(open(sys.argv[1]))
t = d['time_ms']; l = d.get('loop') or {}
print('%.3f %.3f %d %d %.0f %.1f' % (t['tracking']['median'], t['frame']['median'], l.get('loops_closed', 0),
      l.get('global_ba_runs', 0), l.get('global_ba_ms', 0), 1000 * d['ate']['rmse']))" "$1"
}
median() { printf '%s\n' $1 | sort -n | awk '{v[NR]=$1} END {printf "%s", v[int((NR+1)/2)]}'; }
printf '| sequence | tracking ms, off: median [runs] | on | on / off | whole frame ms, off / on | loops closed, global BAs (on, per run) | global BA ms (on, median) | ATE mm off / on (median) |\n'
printf '|---|---|---|---|---|---|---|---|\n'
for seq in "${SEQS[@]}"; do
  declare -A trk=() frm=() ate=()
  backend="" gba_ms=""
  for k in $(seq "$RUNS"); do
    for mode in off on; do
      flag=--no-loop
      [ "$mode" = on ] && flag=--loop
      "$BIN" run --dataset "$seq" --out "$OUT/r" "$flag" > "$OUT/log" 2>&1
      read -r t f loops gbas gms a < <(field "$OUT/r/stats.json")
      trk[$mode]="${trk[$mode]:-} $t"
      frm[$mode]="${frm[$mode]:-} $f"
      ate[$mode]="${ate[$mode]:-} $a"
      if [ "$mode" = on ]; then
        backend="$backend $loops/$gbas"
        gba_ms="$gba_ms $gms"
      fi
    done
  done
  off=$(median "${trk[off]}"); on=$(median "${trk[on]}")
  printf '| %s | %s [%s] | %s [%s] | %.3f | %s / %s | %s | %s | %s / %s |\n' "$(basename "$seq")" "$off" "${trk[off]# }" \
    "$on" "${trk[on]# }" "$(python3 -c "print($on / $off)")" "$(median "${frm[off]}")" "$(median "${frm[on]}")" \
    "${backend# }" "$(median "$gba_ms")" "$(median "${ate[off]}")" "$(median "${ate[on]}")"
  unset trk frm ate
done
