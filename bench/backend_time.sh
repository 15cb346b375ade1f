#!/usr/bin/env bash
# What the back end costs tracking (issue 19: pose graph + global BA must not raise tracking's median frame time by
# more than 5 %): threaded runs, as users run them, with loop closing off (--no-loop) and on, alternated (off, on,
# off, ...) so that slow phases of the machine hit both alike; real YOLOv8n-320 detector. Per sequence, medians over
# the runs of: tracking's median time per frame over the whole run, and over the frames before the first loop
# closure (the same stamp cuts the off run of each pair: there the two runs track the same map and differ only by
# the back end's threads and locks); the whole frame; the largest tracking time (a stall while a correction holds
# the map); loops closed and global BAs per run, their time, ATE.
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
for seq in "${SEQS[@]}"; do
  name=$(basename "$seq")
  for k in $(seq "$RUNS"); do
    for mode in off on; do
      flag=--no-loop
      [ "$mode" = on ] && flag=--loop
      r="$OUT/$name/$k/$mode"
      mkdir -p "$r"
      "$BIN" run --dataset "$seq" --out "$r" "$flag" > "$r/log" 2>&1
    done
  done
done
python3 - "$OUT" "$RUNS" "${SEQS[@]}" <<'PY'
import csv, json, os, statistics as st, sys
out, runs, seqs = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
print('| sequence | tracking ms, off / on: whole run | on / off | before the first loop: off / on | on / off | largest tracking ms off / on | whole frame ms off / on | loops, global BAs (per on run) | global BA ms | ATE mm off / on |')
print('|---|---|---|---|---|---|---|---|---|---|')
med = st.median
for seq in seqs:
    name = os.path.basename(seq)
    v = {k: [] for k in ('t_off', 't_on', 'b_off', 'b_on', 'x_off', 'x_on', 'f_off', 'f_on', 'a_off', 'a_on', 'g')}
    backend = []
    for k in range(1, runs + 1):
        d = {m: json.load(open(f'{out}/{name}/{k}/{m}/stats.json')) for m in ('off', 'on')}
        fr = {m: list(csv.DictReader(open(f'{out}/{name}/{k}/{m}/frames.csv'))) for m in ('off', 'on')}
        loops = d['on']['loop'].get('loop_keyframe_stamps') or []
        cut = loops[0][0] if loops else float('inf')
        for m in ('off', 'on'):
            t = [float(r['tracking_ms']) for r in fr[m] if r['state'] != 'not_initialized']
            b = [float(r['tracking_ms']) for r in fr[m] if r['state'] != 'not_initialized' and float(r['timestamp']) < cut]
            v['t_' + m].append(med(t)); v['b_' + m].append(med(b)); v['x_' + m].append(max(t))
            v['f_' + m].append(d[m]['time_ms']['frame']['median']); v['a_' + m].append(1000 * d[m]['ate']['rmse'])
        l = d['on']['loop']
        backend.append(f"{l.get('loops_closed', 0)}/{l.get('global_ba_runs', 0)}")
        v['g'].append(l.get('global_ba_ms', 0))
    m = {k: med(x) for k, x in v.items()}
    print(f"| {name} | {m['t_off']:.2f} / {m['t_on']:.2f} | {m['t_on'] / m['t_off']:.3f} | {m['b_off']:.2f} / {m['b_on']:.2f} | "
          f"{m['b_on'] / m['b_off']:.3f} | {m['x_off']:.0f} / {m['x_on']:.0f} | {m['f_off']:.1f} / {m['f_on']:.1f} | "
          f"{' '.join(backend)} | {m['g']:.0f} | {m['a_off']:.1f} / {m['a_on']:.1f} |")
PY
