#!/usr/bin/env bash
# Realistic studio recordings (colour video, random subjects) of a CMU walk and kick on 3 and 4
# cameras, tracked with nothing true given: `umbra init --force` replaces the simulated initial
# pose and shape, `umbra track` segments the colour images itself (codebook).
# Usage: scripts/experiments/track-from-init.sh UMBRA DATA_DIR OUT_DIR [FRAMES]
set -euo pipefail
umbra=$1 data=$2 out=$3 frames=${4:-80}
mkdir -p "$out"
csv="$out/track-from-init.csv"
echo "clip,rig,mean_mm,worst_frame_mean_mm,frames_mean_above_80mm,init_mean_mm,stature_error,s_per_frame" >"$csv"
for clip in 07_03 10_02; do
  for rig in thesis-low3 humaneva4; do
    cap="$out/cap_${clip}_$rig" run="$out/run_${clip}_$rig"
    rm -rf "$cap" "$run"
    sim=$("$umbra" simulate --motion "$data/mocap/cmu/$clip.bvh" --rig "$rig" --out "$cap" \
      --realism realistic --subject random --seed 1 --frames "$frames" --json -q)
    "$umbra" init "$cap" --force --json -q >"$out/init_${clip}_$rig.json"
    "$umbra" track "$cap" --out "$run" --seed 1 -q
    "$umbra" eval --truth "$cap/groundtruth/joints.csv" --estimate "$run/joints.csv" --json -q \
      >"$out/eval_${clip}_$rig.json"
    python3 - "$sim" "$out/init_${clip}_$rig.json" "$out/eval_${clip}_$rig.json" \
      "$run/stats.csv" "$cap/groundtruth/joints.csv" "$run/joints.csv" "$clip" "$rig" >>"$csv" <<'PY'
import csv, json, sys
sim = json.loads(sys.argv[1]); init = json.load(open(sys.argv[2])); ev = json.load(open(sys.argv[3]))
stats = list(csv.DictReader(open(sys.argv[4])))
# Frames whose mean joint error exceeds 80 mm, from the per-frame errors of umbra eval.
rows = list(csv.DictReader(open(ev["csv"])))
means = [float(r["mean_mm"]) for r in rows]
above = sum(1 for m in means if m > 80)
first = float(rows[0]["mean_mm"])
st = (init["stature_mm"] - sim["stature_mm"]) / sim["stature_mm"]
spf = sum(float(r["seconds"]) for r in stats) / len(stats)
print(f"{sys.argv[7]},{sys.argv[8]},{ev['mean_mm']:.1f},{max(means):.1f},{above},{first:.1f},{st:+.4f},{spf:.2f}")
PY
    tail -1 "$csv"
  done
done
