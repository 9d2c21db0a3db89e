#!/usr/bin/env bash
# The demo: a real photo blurred by a real GoPro gyro recording, then deblurred from that log.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
unshake="${1:-$here/../build/src/unshake/exe/unshake}"
out="$here/out"
mkdir -p "$out"
motion=(--imu "$here/hero6.raw" --camera "$here/camera.json" --exposure-start 0.2 --exposure 0.1)

"$unshake" simulate "$here/coffee.png" -o "$out/blurred.png" "${motion[@]}" --noise 0.002 --seed 1
"$unshake" photo "$out/blurred.png" -o "$out/deblurred.png" "${motion[@]}" \
  --report "$out/report.json" --kernels "$out/kernels.png" --compare "$out/before_after.png"

psnr() { grep '"psnr_db"' | sed 's/.*: *\([0-9.]*\).*/\1/' | cut -c1-5; }
before=$("$unshake" eval "$here/coffee.png" "$out/blurred.png" | psnr)
after=$("$unshake" eval "$here/coffee.png" "$out/deblurred.png" | psnr)
blur=$(grep -m1 '"max_extent_px"' "$out/report.json" | sed 's/[^0-9.]//g')
echo "blur up to ${blur} px; PSNR blurred ${before} dB -> deblurred ${after} dB"
echo "wrote $out/before_after.png (blurred | deblurred | kernel field) and $out/report.json"
