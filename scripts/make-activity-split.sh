#!/usr/bin/env bash
# Splits a folder of labelled BVH clips (the layout of cmu-labelled/: SUBJ_TRIAL.bvh, labels.csv,
# manifest.csv) by subject into a training and a test folder for `umbra experiment activities`.
# The BVH files are linked, labels.csv and manifest.csv filtered.
#
#   scripts/make-activity-split.sh SRC OUT TRAIN_SUBJECTS TEST_SUBJECTS
#   scripts/make-activity-split.sh ../shared/data/mocap/cmu-labelled split 02,06,10 07,09
set -euo pipefail
if [ $# -ne 4 ]; then
  echo "usage: $0 SRC OUT TRAIN_SUBJECTS TEST_SUBJECTS (comma-separated CMU subject numbers)" >&2
  exit 2
fi
src=$(cd "$1" && pwd)
out=$2
for part in train test; do
  subjects=$3
  [ "$part" = test ] && subjects=$4
  dir="$out/$part"
  rm -rf "$dir"
  mkdir -p "$dir"
  pattern="^($(echo "$subjects" | sed 's/,/|/g'))_"
  for f in "$src"/*.bvh; do
    name=$(basename "$f")
    if [[ "$name" =~ $pattern ]]; then ln -s "$f" "$dir/$name"; fi
  done
  for table in labels.csv manifest.csv; do
    [ -f "$src/$table" ] || continue
    { head -n 1 "$src/$table"; tail -n +2 "$src/$table" | grep -E "$pattern" || true; } > "$dir/$table"
  done
  echo "$dir: $(ls "$dir"/*.bvh 2>/dev/null | wc -l) clips"
done
