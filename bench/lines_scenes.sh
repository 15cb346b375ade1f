#!/usr/bin/env bash
# never / always / aware over many scenes instead of one: each dynamic preset rendered with other seeds (other
# people, paths, textures and noise) and, for the fr3 presets, along the real TUM camera paths with their real
# clocks. One deterministic run per mode and scene, compared in pairs: a single scene's difference between modes is
# often of the size one frame's decision makes (docs/lines.md), so the verdict is taken over the scenes.
# Real YOLOv8n-320 detector. Prints one row per scene, then a summary per preset and over all scenes.
# Usage: bash bench/lines_scenes.sh [SEEDS] [SECONDS] [PRESET...]   (defaults: 3 seeds, 15 s, the dynamic presets)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${ILSLAM_BIN:-build/bin/ilslam}  # ILSLAM_BIN: a copy, to rebuild while it runs
DATA=${ILSLAM_BENCH_DATA:-$HOME/.cache/ilslam/bench}/scenes
SHARED=${ILSLAM_SHARED:-../shared}
SEEDS=${1:-3}
LEN=${2:-15}
shift 2 || shift $# || true
PRESETS=("$@")
[ ${#PRESETS[@]} -gt 0 ] || PRESETS=(walking_xyz walking_rpy walking_halfsphere walking_static sitting_xyz lowtex_walking)
mkdir -p "$DATA"
RESULTS=$(mktemp)
trap 'rm -f "$RESULTS"' EXIT

# scene list: "name preset sim-args..."
scenes=()
for p in "${PRESETS[@]}"; do
  for s in $(seq 2 $((SEEDS + 1))); do scenes+=("${p}_seed$s $p --seed $s --scene-seed $s"); done
  real="$SHARED/tum_reference/rgbd_dataset_freiburg3_$p/groundtruth.txt"
  clock="$SHARED/tum_reference/associations/fr3_$p.txt"
  [ -f "$real" ] && [ -f "$clock" ] && scenes+=("${p}_tumpath $p --seed 7 --scene-seed 7 --trajectory $real --clock $clock")
done

printf '| scene | never ATE (mm) | always | aware | aware Point-Line | tracked never / always / aware |\n|---|---|---|---|---|---|\n'
for entry in "${scenes[@]}"; do
  read -r name preset simargs <<< "$entry"
  seq="$DATA/${name}_${LEN}s"
  # shellcheck disable=SC2086  # simargs is a list of options
  [ -f "$seq/meta.json" ] || "$BIN" sim --preset "$preset" --seconds "$LEN" $simargs --out "$seq" > /dev/null
  row=("$name" "$preset")
  for mode in never always aware; do
    out="$seq/lines_$mode"
    "$BIN" run --dataset "$seq" --out "$out" --deterministic --lines "$mode" > "$out.log" 2>&1
    row+=("$(python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print('%.2f %.4f %.3f' % (1000*d['ate']['rmse'], d['lines']['point_line_share'], d['frames_tracked']/d['frames']))" "$out/stats.json")")
  done
  echo "${row[*]}" >> "$RESULTS"
  python3 - "${row[@]}" <<'EOF'
import sys
name, preset, *modes = sys.argv[1:]
(n, _, tn), (a, _, ta), (w, pl, tw) = [m.split() for m in modes]
print(f"| {name} | {float(n):.1f} | {float(a):.1f} | {float(w):.1f} | {100*float(pl):.1f} % | "
      f"{100*float(tn):.1f} / {100*float(ta):.1f} / {100*float(tw):.1f} % |")
EOF
done

python3 - "$RESULTS" <<'EOF'
import sys, statistics
rows = {}
for line in open(sys.argv[1]):
    f = line.split()
    name, preset = f[0], f[1]
    never, always, aware = float(f[2]), float(f[5]), float(f[8])
    rows.setdefault(preset, []).append((never, always, aware))
def summary(label, rs):
    d_never = [w - n for n, a, w in rs]
    d_always = [w - a for n, a, w in rs]
    rel = [w / n for n, a, w in rs]
    print(f"| {label} | {len(rs)} | {statistics.median(n for n, _, _ in rs):.1f} / {statistics.median(a for _, a, _ in rs):.1f}"
          f" / {statistics.median(w for _, _, w in rs):.1f} | {statistics.median(d_never):+.2f} | "
          f"{sum(d < 0 for d in d_never)} / {sum(d > 0 for d in d_never)} | {statistics.median(rel):.3f} | "
          f"{statistics.median(d_always):+.2f} | {sum(d < 0 for d in d_always)} / {sum(d > 0 for d in d_always)} |")
print()
print("| preset | scenes | median ATE never / always / aware (mm) | aware - never: median (mm) | aware better / worse than never |"
      " aware / never: median | aware - always: median (mm) | aware better / worse than always |")
print("|---|---|---|---|---|---|---|---|")
for p, rs in rows.items():
    summary(p, rs)
summary("all", [r for rs in rows.values() for r in rs])
EOF
