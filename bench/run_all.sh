#!/usr/bin/env bash
# Runs every benchmark program of a build folder; results go to docs/benchmarks.md by hand.
set -euo pipefail
build="${1:-build}"
for b in "$build"/bench/*_bench; do
  echo "== $(basename "$b")"
  "$b" --benchmark_min_time=0.2 2>&1
done
