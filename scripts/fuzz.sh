#!/usr/bin/env bash
# make fuzz: runs every libFuzzer target of fuzz/ for a number of inputs.
# Usage: scripts/fuzz.sh BIN_DIR RUNS. Each target starts from its seed corpus in fuzz/corpus/
# (the strategies of data/schedules for the strategy reader, and the CMU BVH files of
# ../shared/data for the BVH reader when present) and keeps what it
# finds in build/fuzz/corpus/<target>/. A crash, leak or sanitizer report stops with the input
# saved as build/fuzz/crash-* and a non-zero exit. FUZZ_SEED=N fixes libFuzzer's random seed
# (unset or 0: a new seed every run).
set -euo pipefail
bin=$1 runs=$2
root="$(cd "$(dirname "$0")/.." && pwd)"
work="$root/build/fuzz"
for target in bvh strategy joint_csv motion capture_toml calibration; do
  corpus="$work/corpus/$target"
  mkdir -p "$corpus"
  seeds=()
  [ -d "$root/fuzz/corpus/$target" ] && seeds+=("$root/fuzz/corpus/$target")
  # The shipped strategies seed the strategy reader.
  [ "$target" = strategy ] && seeds+=("$root/data/schedules")
  if [ "$target" = bvh ] && [ -d "$root/../shared/data/mocap/cmu" ]; then
    seeds+=("$root/../shared/data/mocap/cmu")
  fi
  start=$(date +%s)
  "$bin/fuzz_$target" -runs="$runs" -seed="${FUZZ_SEED:-0}" -max_len=65536 -timeout=20 -rss_limit_mb=4096 \
    -artifact_prefix="$work/crash-$target-" -print_final_stats=0 "$corpus" "${seeds[@]}" \
    2>"$work/fuzz_$target.log" || { tail -40 "$work/fuzz_$target.log"; exit 1; }
  echo "fuzz_$target: $runs inputs in $(($(date +%s) - start)) s, no crash"
done
