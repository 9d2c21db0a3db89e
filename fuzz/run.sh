#!/usr/bin/env bash
# Runs every fuzz target of BUILD (configured with -DUNSHAKE_FUZZ=ON) for SECONDS each, one after
# another, on its seed corpus (fuzz/seeds.py) and the corpus earlier runs grew. Prints one line per
# target (executions, coverage, corpus size) and exits 1 if any target found a crash, a leak, a
# sanitizer report, a timeout or an allocation over the limit; the input that did it is kept in
# BUILD/fuzz/artifacts/<target>/ and the log in BUILD/fuzz/logs/<target>.log.
#
# usage: fuzz/run.sh BUILD [SECONDS] [TARGET...]    (SECONDS defaults to 60; no TARGET: all)
# Environment: UNSHAKE_DATA (default ../shared/data) for the real-data seeds; FUZZ_JOBS=n runs n
# targets at once.
set -uo pipefail
build=${1:?usage: fuzz/run.sh BUILD [SECONDS] [TARGET...]}
seconds=${2:-60}
shift $(($# >= 2 ? 2 : 1))
here=$(cd "$(dirname "$0")" && pwd)
data=${UNSHAKE_DATA:-$here/../../shared/data}
jobs=${FUZZ_JOBS:-1}
work=$build/fuzz

targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for binary in "$work"/fuzz_*; do [ -x "$binary" ] && targets+=("${binary##*/fuzz_}"); done
fi
[ ${#targets[@]} -gt 0 ] || { echo "no fuzz targets in $work (build the 'fuzzers' target)" >&2; exit 2; }

python3 "$here/seeds.py" --data "$data" --out "$work/seeds" || exit 2
mkdir -p "$work/corpus" "$work/artifacts" "$work/logs"

# Images and logs stay under 256 kB (a longer input is only slower to mutate, not a new shape);
# 10 s for one input is a hang; 2 GB is over what a refusal may take (docs/reliability.md).
run_one() {
  local target=$1
  mkdir -p "$work/corpus/$target" "$work/artifacts/$target"
  "$work/fuzz_$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len=262144 -print_final_stats=1 -artifact_prefix="$work/artifacts/$target/" \
    "$work/corpus/$target" "$work/seeds/$target" >"$work/logs/$target.log" 2>&1
  local status=$?
  local runs cov corpus
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$work/logs/$target.log" | grep -o '[0-9]*$')
  cov=$(grep -o 'cov: [0-9]*' "$work/logs/$target.log" | tail -1 | grep -o '[0-9]*')
  corpus=$(find "$work/corpus/$target" -type f | wc -l)
  if [ $status -eq 0 ]; then
    printf 'OK    %-16s %9s runs  cov %6s  corpus %5s\n' "$target" "${runs:-?}" "${cov:-?}" "$corpus"
  else
    local what
    what=$(grep -m1 -E '^(==[0-9]+==ERROR|SUMMARY|.*runtime error|unchecked allocation|ALARM|==[0-9]+== ERROR)' \
      "$work/logs/$target.log" | cut -c1-160)
    printf 'FAIL  %-16s %s (log: %s)\n' "$target" "${what:-exit $status}" "$work/logs/$target.log"
    return 1
  fi
}

failed=0
running=0
for target in "${targets[@]}"; do
  if [ ! -x "$work/fuzz_$target" ]; then echo "FAIL  $target: no $work/fuzz_$target"; failed=1; continue; fi
  run_one "$target" &
  running=$((running + 1))
  if [ $running -ge "$jobs" ]; then wait -n || failed=1; running=$((running - 1)); fi
done
while [ $running -gt 0 ]; do wait -n || failed=1; running=$((running - 1)); done
exit $failed
