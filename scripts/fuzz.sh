#!/usr/bin/env bash
# make fuzz: runs every libFuzzer target of fuzz/ for a number of inputs.
# Usage: scripts/fuzz.sh BIN_DIR RUNS [--smoke]. Each target starts from its seed corpus in
# fuzz/corpus/ (the first byte of a seed picks the format where a target reads several), the
# shipped strategies and shape spaces of data/, and, when ../shared/data is present, its CMU BVH
# files, the real recording's calibrations and the head of the ANSUR II tables. A normal run keeps
# what it finds in build/fuzz/corpus/<target>/, so that the next run goes on from there. --smoke
# starts every target from the seeds alone with random seed 1 (FUZZ_SEED overrides it), so that
# two smoke runs of one commit try the same inputs: the short run of CI. A crash, leak or
# sanitizer report stops with the input saved as build/fuzz/crash-<target>-* and a non-zero exit.
# FUZZ_SEED=N fixes libFuzzer's random seed (unset or 0 in a normal run: a new seed every run).
# FUZZ_TARGETS="bvh shape" runs only those targets (two such runs can go side by side).
set -euo pipefail
bin=$1 runs=$2 smoke=${3:-}
root="$(cd "$(dirname "$0")/.." && pwd)"
shared="$root/../shared/data"
work="$root/build/fuzz"
seed=${FUZZ_SEED:-0}
tracing=()
if [ "$smoke" = --smoke ]; then
  seed=${FUZZ_SEED:-1}
  # libFuzzer traces comparisons, pointer comparisons too, and turns the values into dictionary
  # entries. Heap addresses differ from run to run (even without address randomisation: the
  # fuzzer's own timed messages allocate), so with tracing two runs with one seed would try
  # different inputs. The smoke run does without it.
  tracing=(-use_cmp=0 -use_memmem=0)
fi

# Copies FILE into DIR with the format byte PREFIX in front (the targets that read several formats
# take it from the first byte). At most MAX_LINES lines when given.
prefixed() {
  local prefix=$1 file=$2 dir=$3 max_lines=${4:-}
  mkdir -p "$dir"
  { printf '%s' "$prefix"; if [ -n "$max_lines" ]; then head -n "$max_lines" "$file"; else cat "$file"; fi; } \
    >"$dir/$prefix-$(basename "$(dirname "$file")")-$(basename "$file")"
}

for target in ${FUZZ_TARGETS:-bvh strategy joint_csv motion capture_toml calibration shape}; do
  if [ "$smoke" = --smoke ]; then
    corpus="$work/smoke/$target"
    rm -rf "$corpus"
  else
    corpus="$work/corpus/$target"
  fi
  mkdir -p "$corpus"
  extra="$work/seeds/$target"  # seeds made from data files, rebuilt every run
  rm -rf "$extra"
  mkdir -p "$extra"
  seeds=("$extra")
  [ -d "$root/fuzz/corpus/$target" ] && seeds+=("$root/fuzz/corpus/$target")
  max_len=65536
  case $target in
    strategy) seeds+=("$root/data/schedules") ;;
    bvh) [ -d "$shared/mocap/cmu" ] && seeds+=("$shared/mocap/cmu") ;;
    calibration)
      for f in "$shared"/real/*/cam*/config*.xml; do [ -f "$f" ] && prefixed 0 "$f" "$extra"; done ;;
    shape)
      max_len=262144  # a shape space is about 150 kB
      for f in "$root"/data/shape/*.json; do prefixed 1 "$f" "$extra"; done
      for f in "$shared"/anthropometry/*.csv; do [ -f "$f" ] && prefixed 2 "$f" "$extra" 40; done ;;
  esac
  # The inputs go to memory when it can: writing each to disk halves the rate.
  scratch_root=${TMPDIR:-/tmp}
  [ -d /dev/shm ] && [ -w /dev/shm ] && scratch_root=/dev/shm
  export UMBRA_FUZZ_SCRATCH="$scratch_root"
  start=$(date +%s)
  "$bin/fuzz_$target" -runs="$runs" -seed="$seed" -max_len=$max_len -timeout=20 \
    -rss_limit_mb=4096 "${tracing[@]}" \
    -artifact_prefix="$work/crash-$target-" -print_final_stats=1 "$corpus" "${seeds[@]}" \
    2>"$work/fuzz_$target.log" || { tail -40 "$work/fuzz_$target.log"; exit 1; }
  cov=$(grep -o 'cov: [0-9]*' "$work/fuzz_$target.log" | tail -1)
  echo "fuzz_$target: $runs inputs in $(($(date +%s) - start)) s (seed $seed, $cov), no crash"
done
