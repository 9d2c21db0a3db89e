#!/usr/bin/env bash
# Runs every fuzz target of BUILD (configured with -DUNSHAKE_FUZZ=ON) for SECONDS each, one after
# another, on its seed corpus (fuzz/seeds.py) and the corpus earlier runs grew. Prints one line per
# target (executions, coverage, corpus size) and exits 1 if any target found a crash, a leak, a
# sanitizer report, a timeout or an allocation over the limit; the input that did it is kept in
# BUILD/fuzz/artifacts/<target>/ and the log in BUILD/fuzz/logs/<target>.log.
#
# usage: fuzz/run.sh BUILD [SECONDS] [TARGET...]    (SECONDS defaults to 60; no TARGET: all)
# Environment: UNSHAKE_DATA (default ../shared/data) for the real-data seeds; FUZZ_JOBS=n runs n
# targets at once; FUZZ_RUNS="n [target=m ...]" makes it the CI pass (make ci-sanitize): each
# target runs n inputs (m for those named) with -seed=1 from its seeds alone (a fresh corpus in
# BUILD/fuzz/ci-corpus), so that every pass on the same seeds runs the same inputs, and SECONDS is
# only a cap for a slow machine.
set -uo pipefail
build=${1:?usage: fuzz/run.sh BUILD [SECONDS] [TARGET...]}
seconds=${2:-60}
shift $(($# >= 2 ? 2 : 1))
here=$(cd "$(dirname "$0")" && pwd)
data=${UNSHAKE_DATA:-$here/../../shared/data}
jobs=${FUZZ_JOBS:-1}
runs=${FUZZ_RUNS:-}
# One thread per target, and in the CI pass no address randomization (setarch -R): pointers
# reach libFuzzer's table of compared values, and with ASLR two runs with -seed=1 differed.
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}
fixed_addresses=()
if [ -n "$runs" ]; then
  if setarch "$(uname -m)" -R true 2>/dev/null; then
    fixed_addresses=(setarch "$(uname -m)" -R)
  else
    echo "note: setarch -R is not allowed here: with ASLR, runs may differ from pass to pass"
  fi
fi
work=$build/fuzz

targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for binary in "$work"/fuzz_*; do [ -x "$binary" ] && targets+=("${binary##*/fuzz_}"); done
fi
[ ${#targets[@]} -gt 0 ] || { echo "no fuzz targets in $work (build the 'fuzzers' target)" >&2; exit 2; }

rm -rf "$work/seeds"  # no seed of an earlier run (another data folder) stays
python3 "$here/seeds.py" --data "$data" --out "$work/seeds" || exit 2
mkdir -p "$work/corpus" "$work/artifacts" "$work/logs"

# The CI pass's input count for a target: its target=m in FUZZ_RUNS, else the plain number.
runs_for() {
  local word count=
  for word in $runs; do
    case $word in
      "$1"=*) echo "${word#*=}"; return ;;
      *=*) ;;
      *) count=$word ;;
    esac
  done
  echo "$count"
}

# Images and logs stay under 256 kB (a longer input is only slower to mutate, not a new shape);
# 10 s for one input is a hang; 2 GB is over what a refusal may take (docs/reliability.md).
run_one() {
  local target=$1 corpus=$work/corpus/$1 log=$work/logs/$1.log count=
  local flags=(-max_total_time="$seconds")
  if [ -n "$runs" ]; then
    count=$(runs_for "$target")
    corpus=$work/ci-corpus/$target
    rm -rf "$corpus"
    flags+=(-seed=1 -runs="$count" -reload=0)
  fi
  mkdir -p "$corpus" "$work/artifacts/$target"
  "${fixed_addresses[@]}" "$work/fuzz_$target" "${flags[@]}" -timeout=10 -rss_limit_mb=2048 \
    -max_len=262144 -print_final_stats=1 -artifact_prefix="$work/artifacts/$target/" \
    "$corpus" "$work/seeds/$target" >"$log" 2>&1
  local status=$?
  if [ $status -eq 0 ]; then
    report_ok "$target" "$corpus" "$log" "$count"
  else
    report_failure "$target" "$log" $status
  fi
}

# OK, executions (and, in the CI pass, whether SECONDS stopped it first), coverage, corpus size.
report_ok() {
  local target=$1 corpus=$2 log=$3 count=$4 executed cov size note=""
  executed=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$')
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*')
  size=$(find "$corpus" -type f | wc -l)
  if [ -n "$count" ] && [ "${executed:-0}" -lt "$count" ]; then
    note="  (of $count: stopped at the ${seconds} s cap)"
  fi
  printf 'OK    %-16s %9s runs  cov %6s  corpus %5s%s\n' "$target" "${executed:-?}" "${cov:-?}" "$size" "$note"
}

# FAIL, the first error line, the input that did it, and the log from that line (the stack).
report_failure() {
  local target=$1 log=$2 status=$3 what artifact error='^(==[0-9]+== ?ERROR|SUMMARY|.*runtime error|unchecked allocation|ALARM)'
  what=$(grep -m1 -E "$error" "$log" | cut -c1-160)
  artifact=$(grep -o 'Test unit written to .*' "$log" | tail -1 | sed 's/^Test unit written to //')
  printf 'FAIL  %-16s %s\n      input: %s\n      log: %s\n%s\n' "$target" "${what:-exit $status}" \
    "${artifact:-none written}" "$log" \
    "$(awk -v e="$error" '$0 ~ e { n = 20 } n-- > 0' "$log" | head -n 20 | sed 's/^/      | /')"
  return 1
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
