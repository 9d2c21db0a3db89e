#!/usr/bin/env bash
# The unit tests of the sanitized stages as BUILD (-DUNSHAKE_FUZZ=ON) built them, under ASan,
# UBSan and LeakSanitizer: any sanitizer report fails the test binary. SANITIZE_JOBS binaries
# (default 2) run at once, longest first, each in a temporary folder of its own (TMPDIR), so
# that they share no files with each other or with a normal ctest run. One line per binary; a
# failing binary's log is BUILD/<stage>-sanitize.log and its last lines are printed. Exits 1 if
# one failed.
#
# usage: fuzz/sanitize_tests.sh BUILD [STAGE...]   (default: restore kernel motion sensor image util)
set -uo pipefail
build=${1:?usage: fuzz/sanitize_tests.sh BUILD [STAGE...]}
shift
stages=("$@")
[ ${#stages[@]} -gt 0 ] || stages=(restore kernel motion sensor image util)
here=$(cd "$(dirname "$0")" && pwd)
export UNSHAKE_DATA_DEFAULT=${UNSHAKE_DATA:-$here/../../shared/data}
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}
jobs=${SANITIZE_JOBS:-2}
# Restore's quality floors on Levin's and Lai's sets (~80% of its tests' time, and 6x that under
# ASan) repeat the code its other tests run: they stay in the normal ctest only.
declare -A filters=(
  [restore]=-DeconvolveTest.LevinPsnrFloors:DeconvolveTest.LaiTextPsnrFloors:DeconvolveTest.RichardsonLucyPolishRaisesHyperLaplacianPsnr
)
temp=$(mktemp -d)
trap 'rm -rf "$temp"' EXIT

run_stage() {
  local stage=$1 binary=$build/src/unshake/$1/unshake_$1_test log=$build/$1-sanitize.log
  local start=$SECONDS
  mkdir -p "$temp/$stage"
  if TMPDIR=$temp/$stage "$binary" --gtest_brief=1 --gtest_filter="${filters[$stage]:-*}" >"$log" 2>&1; then
    echo "OK    unshake_${stage}_test ($((SECONDS - start)) s)"
  else
    printf 'FAIL  unshake_%s_test (log: %s)\n%s\n' "$stage" "$log" "$(tail -n 30 "$log")"
    return 1
  fi
}

failed=0
running=0
for stage in "${stages[@]}"; do
  run_stage "$stage" &
  running=$((running + 1))
  if [ $running -ge "$jobs" ]; then wait -n || failed=1; running=$((running - 1)); fi
done
while [ $running -gt 0 ]; do wait -n || failed=1; running=$((running - 1)); done
exit $failed
