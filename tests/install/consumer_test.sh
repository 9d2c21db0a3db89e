#!/usr/bin/env bash
# Installs the build into a fresh prefix under the build folder, then builds docs/library.md's
# first C++ block with its first CMake block (find_package) and with pkg-config, and runs both
# on the demo. Usage: consumer_test.sh BUILD_DIR SOURCE_DIR UNSHAKE_BINARY
set -euo pipefail
build="$1" src="$2" unshake="$3"
work="$build/install-test"
rm -rf "$work"
mkdir -p "$work/consumer"
cmake --install "$build" --prefix "$work/prefix" >/dev/null

# The page's first ```cpp and first ```cmake blocks, as a reader would copy them.
block() { awk -v lang="$1" '$0 == "```" lang {on = 1; next} on && /^```/ {exit} on' "$src/docs/library.md"; }
block cpp >"$work/consumer/deblur.cc"
block cmake >"$work/consumer/CMakeLists.txt"
test -s "$work/consumer/deblur.cc" && test -s "$work/consumer/CMakeLists.txt"

"$unshake" simulate "$src/demo/coffee.png" -o "$work/blurred.png" --imu "$src/demo/hero6.raw" \
  --camera "$src/demo/camera.json" --exposure-start 0.2 --exposure 0.1 --noise 0.002 --seed 1
run() {  # the program, on the demo; it must deblur and write its output
  rm -f "$work/deblurred.png"
  out=$("$1" "$work/blurred.png" "$src/demo/hero6.raw" "$src/demo/camera.json" 0.2 0.1 \
    "$work/deblurred.png")
  echo "$1: $out"
  [[ "$out" == deblurred,* ]] && test -s "$work/deblurred.png"
}

# find_package(unshake): only the install prefix, not the build tree, on the search path.
cmake -S "$work/consumer" -B "$work/consumer/build" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Debug -DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON >/dev/null
cmake --build "$work/consumer/build" >/dev/null
run "$work/consumer/build/deblur"

# pkg-config unshake
pc=$(find "$work/prefix" -name unshake.pc)
export PKG_CONFIG_PATH="$(dirname "$pc")"
pkg-config --exists unshake
test "$(pkg-config --modversion unshake)" = "$(sed -n 's/^project(unshake VERSION \([0-9.]*\).*/\1/p' "$src/CMakeLists.txt")"
g++ "$work/consumer/deblur.cc" -o "$work/deblur_pc" $(pkg-config --cflags --libs unshake)
run "$work/deblur_pc"
