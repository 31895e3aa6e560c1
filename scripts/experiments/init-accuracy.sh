#!/usr/bin/env bash
# umbra init alone on 20 realistic studio recordings (varied CMU clips, random subjects, 3 and 4
# cameras): the first pose's mean joint error, the stature against the simulated subject's, and
# the time. Usage: scripts/experiments/init-accuracy.sh UMBRA DATA_DIR OUT_DIR
# Prints one row per recording and a summary; writes OUT_DIR/init-accuracy.csv.
set -euo pipefail
umbra=$1 data=$2 out=$3
mkdir -p "$out"
clips=(07_03 10_02 02_01_mb 09_01 12_01 13_32 14_07 16_01 02_02 05_06_mb)
rigs=(thesis-low3 humaneva4)
csv="$out/init-accuracy.csv"
echo "run,clip,rig,start,mean_mm,max_mm,stature_true_mm,stature_mm,stature_error,seconds,key_pose" >"$csv"
for i in $(seq 1 20); do
  clip=${clips[$(((i - 1) % 10))]} rig=${rigs[$(((i - 1) / 10))]} start=$((3 * i % 10))
  cap="$out/cap$i"
  rm -rf "$cap" "$out/init$i".*
  sim=$("$umbra" simulate --motion "$data/mocap/cmu/$clip.bvh" --rig "$rig" --out "$cap" \
    --realism realistic --subject random --seed "$i" --start "$start" --frames 20 --json -q)
  "$umbra" init "$cap" --force --dry-run --motion "$out/init$i.json" --seed "$i" --json -q \
    >"$out/init$i.out.json"
  "$umbra" export "$out/init$i.json" --format csv --out "$out/init$i.csv" -q
  "$umbra" eval --truth "$cap/groundtruth/joints.csv" --estimate "$out/init$i.csv" \
    --out "$out/eval$i" --json -q >"$out/eval$i.json"
  python3 - "$sim" "$out/init$i.out.json" "$out/eval$i.json" "$i" "$clip" "$rig" "$start" >>"$csv" <<'PY'
import json, sys
sim = json.loads(sys.argv[1]); init = json.load(open(sys.argv[2])); ev = json.load(open(sys.argv[3]))
true = sim["stature_mm"]; est = init["stature_mm"]
print(f"{sys.argv[4]},{sys.argv[5]},{sys.argv[6]},{sys.argv[7]},{ev['mean_mm']:.1f},{ev['max_mm']:.1f},"
      f"{true:.0f},{est:.0f},{(est - true) / true:+.4f},{init['seconds']:.1f},{init['key_pose']}")
PY
  tail -1 "$csv"
done
python3 - "$csv" <<'PY'
import csv, sys, statistics as st
rows = list(csv.DictReader(open(sys.argv[1])))
m = [float(r["mean_mm"]) for r in rows]; s = [abs(float(r["stature_error"])) for r in rows]
t = [float(r["seconds"]) for r in rows]
print(f"{len(rows)} recordings: first-pose mean joint error {st.mean(m):.1f} mm (median {st.median(m):.1f}, "
      f"worst {max(m):.1f}); |stature error| mean {100*st.mean(s):.2f} %, worst {100*max(s):.2f} %; "
      f"time mean {st.mean(t):.1f} s, worst {max(t):.1f} s")
PY
