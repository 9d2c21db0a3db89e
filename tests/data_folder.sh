#!/bin/sh
# ctest `data_folder`: is the shared data folder the tests read there? Without it about a third
# of the tests skip, and ctest would still say "100% tests passed"; this test makes that loud.
# Present: passes. Absent: skipped (exit 77, SKIP_RETURN_CODE), or failed when
# UNSHAKE_DATA_REQUIRED=1 (for a CI known to have the folder; docs/testing.md).
dir="${UNSHAKE_DATA:-$UNSHAKE_DATA_DEFAULT}"
if [ -n "$dir" ] && [ -f "$dir/SOURCES.md" ]; then
  echo "data folder: $dir"
  exit 0
fi
echo "DATA FOLDER MISSING: '$dir' has no SOURCES.md (set UNSHAKE_DATA to ../shared/data);" \
  "every test that needs it is skipped, not passed" >&2
[ "${UNSHAKE_DATA_REQUIRED:-0}" = 1 ] && exit 1
exit 77
