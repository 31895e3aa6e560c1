#!/usr/bin/env bash
# Thesis chapter 5 on realistic studio recordings of the CMU walk 07_03 (thesis-low3 rig, 3
# cameras, colour video segmented by umbra): the same clip plain, with a table hiding the legs,
# with a carried box, with an opening door (tracked with --layers), and with two people
# crossing (tracked together). True initial pose and shape; umbra's own segmentation.
# Usage: scripts/experiments/scenes.sh UMBRA DATA_DIR OUT_DIR [FRAMES]
set -euo pipefail
umbra=$1 data=$2 out=$3 frames=${4:-40}
mkdir -p "$out"
clip="$data/mocap/cmu/07_03.bvh"
csv="$out/scenes.csv"
echo "scene,subject,mean_mm,max_mm,s_per_frame" >"$csv"
row() {  # scene subject truth estimate stats
  local j
  j=$("$umbra" eval --truth "$3" --estimate "$4" --json -q)
  python3 - "$j" "$5" "$1" "$2" >>"$csv" <<'PY'
import csv, json, sys
ev = json.loads(sys.argv[1]); st = list(csv.DictReader(open(sys.argv[2])))
print(f"{sys.argv[3]},{sys.argv[4]},{ev['mean_mm']:.1f},{ev['max_mm']:.1f},"
      f"{sum(float(r['seconds']) for r in st) / len(st):.2f}")
PY
  tail -1 "$csv"
}
for scene in plain table box door; do
  cap="$out/cap_$scene" run="$out/run_$scene"
  rm -rf "$cap" "$run"
  opts=()
  [ "$scene" = table ] && opts=(--occluder table)
  [ "$scene" = box ] && opts=(--dynamic box)
  [ "$scene" = door ] && opts=(--dynamic door)
  "$umbra" simulate --motion "$clip" --rig thesis-low3 --realism realistic --seed 1 \
    --frames "$frames" --out "$cap" "${opts[@]}" -q
  layers=()
  [ "$scene" != plain ] && layers=(--layers)
  "$umbra" track "$cap" --out "$run" --seed 1 "${layers[@]}" -q
  row "$scene" 1 "$cap/groundtruth/joints.csv" "$run/joints.csv" "$run/stats.csv"
done
for people in 2 3; do
  cap="$out/cap_people$people" run="$out/run_people$people"
  rm -rf "$cap" "$run"
  "$umbra" simulate --motion "$clip" --rig thesis-low3 --realism realistic --seed 1 \
    --frames "$frames" --people "$people" --out "$cap" -q
  "$umbra" track "$cap" --out "$run" --seed 1 -q
  for sub in "$run"/*/; do
    s=$(basename "$sub")
    [ -f "$sub/joints.csv" ] || continue
    row "people$people" "$s" "$cap/groundtruth/$s/joints.csv" "$sub/joints.csv" "$sub/stats.csv"
  done
done
