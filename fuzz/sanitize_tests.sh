#!/usr/bin/env bash
# The reader stages' unit tests (image, sensor, kernel) as BUILD (-DUNSHAKE_FUZZ=ON) built them,
# under ASan + UBSan: any sanitizer report fails the test binary. Exits 1 if one failed.
set -uo pipefail
build=${1:?usage: fuzz/sanitize_tests.sh BUILD}
here=$(cd "$(dirname "$0")" && pwd)
export UNSHAKE_DATA_DEFAULT=${UNSHAKE_DATA:-$here/../../shared/data}
# Leaks are reported by the fuzzers; here a test's cached OpenMP or FFTW state is not one.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0}
failed=0
for stage in image sensor kernel; do
  binary=$build/src/unshake/$stage/unshake_${stage}_test
  start=$(date +%s)
  if "$binary" --gtest_brief=1 >"$build/$stage-sanitize.log" 2>&1; then
    echo "OK    unshake_${stage}_test ($(($(date +%s) - start)) s)"
  else
    echo "FAIL  unshake_${stage}_test (log: $build/$stage-sanitize.log)"
    failed=1
  fi
done
exit $failed
