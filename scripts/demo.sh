#!/usr/bin/env bash
# make demo: the main job on built-in data (no ../shared needed). Writes results to out/demo/.
set -euo pipefail
umbra="${1:-build/release/bin/umbra}"
out=out/demo
mkdir -p "$out"

echo "== The human model"
"$umbra" model info
"$umbra" model info --json > "$out/model.json"

if "$umbra" --help | grep -q simulate; then
  echo "== Simulating a 3-camera recording of a built-in motion"
  "$umbra" simulate --motion builtin:walk-circle --rig thesis-low3 --frames 25 --realism clean \
    --seed 1 --out "$out/capture" --quiet
  if "$umbra" --help | grep -q " track "; then
    echo "== Tracking it with BIHS"
    "$umbra" track "$out/capture" --out "$out/track" --seed 1
    "$umbra" eval --truth "$out/capture/groundtruth/joints.csv" \
      --estimate "$out/track/joints.csv" --out "$out/eval"
  fi
fi
echo "Results are in $out/"
