#!/usr/bin/env bash
# Hostile-input battery for the unshake CLI (issue #16): every case must end in exit 0 or in
# exit 2 with ONE printable error line, within 60 s and 4 GB, without touching an input and,
# when it fails, without leaving any of its outputs.
#   tests/hostile/battery.sh build/src/unshake/exe/unshake [-v]
# Prints one line per case (OK/FAIL, class, case) and a summary; exits 1 if any case failed.
set -u
unshake=$(realpath "$1")
verbose=${2:-}
here=$(cd "$(dirname "$0")" && pwd)
data=${UNSHAKE_DATA:-$here/../../../shared/data}
t=$(mktemp -d /tmp/unshake_battery.XXXXXX)
trap 'rm -rf "$t"' EXIT
limit_kb=4500000   # address-space cap so the machine stays usable; RSS over 4 GB is a failure
budget_kb=4194304
refusal_budget_kb=1048576  # a refusal needs no image-sized work: over 1 GB means unbounded reading
pass=0
fail=0

# --- the valid set-up: a 64x48 photo, a 200 Hz log over 1 s, a camera -----------------------
python3 "$here/make_inputs.py" "$t"
{
  echo "t,gx,gy,gz"
  for i in $(seq 0 200); do printf '%.3f,0.1,0.2,0.05\n' "$(echo "10 + $i*0.005" | bc -l)"; done
} >"$t/imu.csv"
scaled_log() {  # scaled_log FACTOR FILE: the log with every rate times FACTOR
  awk -F, -v f="$1" 'NR==1{print;next}{printf "%s,%.17g,%.17g,%.17g\n",$1,$2*f,$3*f,$4*f}' \
    "$t/imu.csv" >"$2"
}
scaled_log 100 "$t/imu_x100.csv"
scaled_log 1e6 "$t/imu_x1e6.csv"
scaled_log 50 "$t/imu_x50.csv"
scaled_log 1e200 "$t/imu_1e200.csv"
scaled_log 1e308 "$t/imu_1e308.csv"
printf 't,gx,gy,gz\n10.0,\001\033[2J\033]0;owned\007,0,0\n10.5,0,0,0\n' >"$t/imu_ctrl.csv"
{ echo "t,gx,gy,gz"; head -c 5000000 /dev/zero | tr '\0' 'A'; echo; } >"$t/imu_longline.csv"
echo '{"width": 64, "height": 48, "fx": 60}' >"$t/camera.json"
cam() { echo "{\"width\": ${3:-64}, \"height\": ${4:-48}, \"fx\": $1 ${2:+, $2}}" >"$t/$5"; }
cam 1e308 "" "" "" cam_fx1e308.json
cam 1e12 "" "" "" cam_fx1e12.json
cam 1e-3 "" "" "" cam_fx1e-3.json
cam 60 '"cx": 1e308' "" "" cam_cx1e308.json
cam 60 '"cx": 1e12' "" "" cam_cx1e12.json
cam 60 "" 1000000 1000000 cam_huge.json
cam 30000 "" 40000 30000 cam_40k.json
{ printf 'P2 64 48 255\n'; for i in $(seq 0 3071); do printf '%d ' $((i * 37 % 256)); done; } >"$t/sharp.pgm"
motion="--imu $t/imu.csv --camera $t/camera.json --exposure-start 10.2 --exposure 0.05"
"$unshake" simulate "$t/sharp.pgm" -o "$t/photo.png" $motion >/dev/null 2>&1 ||
  { echo "battery: the valid set-up failed"; exit 1; }
"$unshake" simulate "$t/sharp.pgm" -o "$t/photo2.png" --imu "$t/imu.csv" --camera "$t/camera.json" \
  --exposure-start 10.4 --exposure 0.05 >/dev/null 2>&1 || { echo "battery: the set-up failed"; exit 1; }
# Frames large and textured enough for `sequence`'s template matching.
{ printf 'P2 256 192 255\n'; awk 'BEGIN{srand(3); for(i=0;i<256*192;i++) printf "%d ", int(rand()*256)}'; } >"$t/s2.pgm"
echo '{"width": 256, "height": 192, "fx": 240}' >"$t/c2.json"
for f in 0 1; do
  "$unshake" simulate "$t/s2.pgm" -o "$t/q$f.png" --imu "$t/imu.csv" --camera "$t/c2.json" \
    --exposure-start 10.$((2 + 2 * f)) --exposure 0.05 >/dev/null 2>&1
done
printf 'frame,exposure_start_s,exposure_s\n0,10.2,0.05\n1,10.4,0.05\n' >"$t/frames.csv"
printf '1,2,1\n2,4,2\n1,2,1\n' >"$t/kernel.csv"
printf '1e-310,1e-310,1e-310\n1e-310,1e-310,1e-310\n1e-310,1e-310,1e-310\n' >"$t/kernel_denormal.csv"
printf '0.5,0.5\n0.5,0.5\n' >"$t/depth.csv"
mkdir -p "$t/adir" "$t/seqout"

# --- one case ----------------------------------------------------------------------------------
# run_case NAME "OUTPUTS" "INPUTS" ARGS...: OUTPUTS must all be absent after a refusal,
# INPUTS must keep their bytes.
run_case() {
  local name=$1 outputs=$2 inputs=$3
  shift 3
  local sums_before sums_after rc rss err class=""
  for o in $outputs; do [ -d "$o" ] || rm -f "$o"; done
  sums_before=$(cd "$t" && md5sum $inputs 2>/dev/null)
  (ulimit -v $limit_kb; timeout -s KILL 60 /usr/bin/time -v -o "$t/time.txt" "$unshake" "$@" \
     >"$t/out.txt" 2>"$t/err.txt")
  rc=$?
  rss=$(awk -F: '/Maximum resident set size/{gsub(/ /,"",$2);print $2}' "$t/time.txt" 2>/dev/null)
  sums_after=$(cd "$t" && md5sum $inputs 2>/dev/null)
  err=$(cat "$t/err.txt")
  if grep -q "terminated by signal" "$t/time.txt" 2>/dev/null; then class="SIGNAL($(grep -o 'signal [0-9]*' "$t/time.txt"))"
  elif [ $rc -eq 137 ] || [ $rc -eq 124 ]; then class="HANG(60s)"
  elif [ "${rss:-0}" -gt $budget_kb ]; then class="MEMORY(${rss}kB)"
  elif [ "$sums_before" != "$sums_after" ]; then class="INPUT-CHANGED"
  elif [ $rc -eq 1 ] && [ "$1" = batch ]; then class=""  # batch: a row failed (docs/batch.md)
  elif [ $rc -ne 0 ] && [ $rc -ne 2 ]; then class="EXIT($rc)"
  elif [ $rc -eq 0 ] && [ -n "$must_refuse" ]; then class="ACCEPTED"
  elif [ $rc -eq 2 ]; then
    if [ "$(grep -c '' "$t/err.txt")" -ne 1 ]; then class="MULTILINE"
    elif [ "${rss:-0}" -gt $refusal_budget_kb ]; then class="MEMORY-BEFORE-REFUSAL(${rss}kB)"
    elif LC_ALL=C grep -q '[^[:print:]]' "$t/err.txt"; then class="UNPRINTABLE"
    elif [ ${#err} -gt 300 ]; then class="LONG(${#err})"
    elif echo "$err" | grep -q 'bad_alloc\|std::'; then class="UNCHECKED-ALLOC"
    else
      for o in $outputs; do
        if [ -f "$o" ]; then class="PARTIAL-OUTPUT($(basename "$o"))"; fi
      done
      if ls -a "$t" "$t/adir" "$t/seqout" | grep -q '\.tmp'; then class="TEMP-LEFT"; fi
    fi
  fi
  rm -f "$t"/.*.tmp* "$t/seqout"/* 2>/dev/null
  if [ -z "$class" ]; then
    pass=$((pass + 1)); echo "OK    rc=$rc ${rss}kB $name"
  else
    fail=$((fail + 1)); echo "FAIL  $class $name: $(echo "$err" | head -c 160 | tr -c '[:print:]\n' '?' | head -1)"
  fi
  [ -n "$verbose" ] && echo "      $(head -c 300 "$t/err.txt" | tr -c '[:print:]' '?')"
  for o in $outputs; do [ -d "$o" ] || rm -f "$o"; done
  must_refuse=""
}
must_refuse=""
refuse() { must_refuse=1; "$@"; }  # the case must end in a refusal, exit 0 is a failure

O=$t/out.png
photo() { run_case "$1" "$O ${3:-}" "photo.png imu.csv camera.json ${4:-}" photo "$t/photo.png" -o "$O" $2; }
m() { echo "--imu $t/${1:-imu.csv} --camera $t/${2:-camera.json} --exposure-start ${3:-10.2} --exposure ${4:-0.05}"; }

# Images.
run_case "photo: NaN float TIFF" "$O" "nan.tif" photo "$t/nan.tif" -o "$O" $(m)
run_case "photo: Inf float TIFF" "$O" "inf.tif" photo "$t/inf.tif" -o "$O" $(m)
run_case "deconvolve: NaN float TIFF" "$O" "nan.tif kernel.csv" deconvolve "$t/nan.tif" --kernel "$t/kernel.csv" -o "$O"
refuse run_case "photo: 1-bit TIFF bomb" "$O" "bomb1bit.tif" photo "$t/bomb1bit.tif" -o "$O" $(m)
refuse run_case "deconvolve: 1-bit TIFF bomb" "$O" "bomb1bit.tif" deconvolve "$t/bomb1bit.tif" --kernel "$t/kernel.csv" -o "$O"
refuse run_case "eval: 1-bit TIFF bomb" "" "bomb1bit.tif photo.png" eval "$t/photo.png" "$t/bomb1bit.tif"
refuse run_case "photo: 30k x 30k PNG header" "$O" "huge.png" photo "$t/huge.png" -o "$O" $(m)
refuse run_case "deconvolve: 30k x 30k PNG header" "$O" "huge.png" deconvolve "$t/huge.png" --kernel "$t/kernel.csv" -o "$O"
refuse run_case "photo: 30k x 30k JPEG header" "$O" "huge.jpg" photo "$t/huge.jpg" -o "$O" $(m)
refuse run_case "eval: 30k x 30k JPEG header" "" "huge.jpg" eval "$t/photo.png" "$t/huge.jpg"
run_case "simulate: 1 x 2e9 PNG header" "$O" "huge_narrow.png" simulate "$t/huge_narrow.png" -o "$O" $(m)
run_case "photo: truncated PNG" "$O" "truncated.png" photo "$t/truncated.png" -o "$O" $(m)
# Logs.
refuse photo "photo: gyro rates 1e200" "$(m imu_1e200.csv)"
refuse photo "photo: gyro rates 1e308" "$(m imu_1e308.csv)"
photo "photo: gyro x100" "$(m imu_x100.csv)"
refuse photo "photo: gyro x1e6" "$(m imu_x1e6.csv)"
photo "photo: gyro x50" "$(m imu_x50.csv)"
refuse run_case "kernels: gyro x1e6" "$t/k.png" "imu_x1e6.csv" kernels $(m imu_x1e6.csv) -o "$t/k.png"
run_case "simulate: gyro x1e6" "$O" "imu_x1e6.csv" simulate "$t/sharp.pgm" -o "$O" $(m imu_x1e6.csv)
run_case "photo: /dev/zero as the log" "$O" "photo.png" photo "$t/photo.png" -o "$O" --imu /dev/zero --camera "$t/camera.json" --exposure-start 10.2 --exposure 0.05
refuse photo "photo: control characters in a log line" "$(m imu_ctrl.csv)"
refuse photo "photo: a 5 MB log line" "$(m imu_longline.csv)"
run_case "photo: control characters in a path" "$O" "" photo "$t/no$(printf '\033[2J\n')such.png" -o "$O" $(m)
# Camera.
refuse photo "photo: fx 1e308" "$(m imu.csv cam_fx1e308.json)"
photo "photo: fx 1e12" "$(m imu.csv cam_fx1e12.json)"
photo "photo: fx 1e-3" "$(m imu.csv cam_fx1e-3.json)"
refuse photo "photo: cx 1e308" "$(m imu.csv cam_cx1e308.json)"
photo "photo: cx 1e12" "$(m imu.csv cam_cx1e12.json)"
photo "photo: camera 1e6 x 1e6" "$(m imu.csv cam_huge.json)"
run_case "kernels: camera 1e6 x 1e6" "$t/k.png" "cam_huge.json" kernels $(m imu.csv cam_huge.json) -o "$t/k.png"
refuse run_case "kernels: camera 40000 x 30000, fx 30000" "$t/k.png" "cam_40k.json" kernels $(m imu.csv cam_40k.json) -o "$t/k.png"
# Flags.
refuse photo "photo: --gyro-bias 1e308" "$(m) --gyro-bias 1e308,0,0"
photo "photo: --gyro-bias 1e3" "$(m) --gyro-bias 1e3,0,0"
refuse photo "photo: --exposure-start 1e300" "$(m imu.csv camera.json 1e300)"
refuse photo "photo: --exposure-start -1e300" "$(m imu.csv camera.json -1e300)"
photo "photo: --exposure-start 9.3e9" "$(m imu.csv camera.json 9.3e9)"
run_case "kernels: --exposure-start 9.3e9" "$t/k.png" "imu.csv" kernels $(m imu.csv camera.json 9.3e9) -o "$t/k.png"
photo "photo: --depth 1e-9" "$(m) --depth 1e-9 --rotation-centre 0,0.05,-0.25"
photo "photo: --rotation-centre 1e6,0,0" "$(m) --depth 1 --rotation-centre 1e6,0,0"
photo "photo: --exposure 1e-300" "$(m imu.csv camera.json 10.2 1e-300)"
run_case "deconvolve: kernel of denormals" "$O" "photo.png kernel_denormal.csv" deconvolve "$t/photo.png" --kernel "$t/kernel_denormal.csv" -o "$O"
refuse run_case "deconvolve: --regularization inf" "$O" "photo.png kernel.csv" deconvolve "$t/photo.png" --kernel "$t/kernel.csv" -o "$O" --regularization inf
run_case "deconvolve: --regularization nan" "$O" "photo.png kernel.csv" deconvolve "$t/photo.png" --kernel "$t/kernel.csv" -o "$O" --regularization nan
run_case "deconvolve: --iterations 1e9" "$O" "photo.png kernel.csv" deconvolve "$t/photo.png" --kernel "$t/kernel.csv" -o "$O" --method rl --iterations 1000000000
run_case "deconvolve: --polish 1e9" "$O" "photo.png kernel.csv" deconvolve "$t/photo.png" --kernel "$t/kernel.csv" -o "$O" --polish 1000000000
run_case "simulate: --noise inf" "$O" "sharp.pgm" simulate "$t/sharp.pgm" -o "$O" $(m) --noise inf
run_case "sequence: --exposure >> frame interval" "$t/seqout/q0.png $t/seqout/q1.png" "q0.png q1.png" sequence "$t/q0.png" "$t/q1.png" -o "$t/seqout" --frame-interval 0.01 --exposure 100
run_case "sequence: --exposure 1e4 x frame interval" "$t/seqout/q0.png $t/seqout/q1.png" "q0.png q1.png" sequence "$t/q0.png" "$t/q1.png" -o "$t/seqout" --frame-interval 0.001 --exposure 10
# Outputs.
refuse photo "photo: --report equal to the log" "$(m) --report $t/imu.csv"
refuse photo "photo: --report equal to the depth grid" "$(m) --depth-grid $t/depth.csv --rotation-centre 0,0.05,-0.25 --report $t/depth.csv" "" "depth.csv"
refuse photo "photo: -o equal to the log" "$(m) -o $t/imu.csv"
refuse photo "photo: --report equal to -o" "$(m) --report $O"
refuse photo "photo: --kernels equal to -o" "$(m) --kernels $O"
refuse photo "photo: --report into a missing folder" "$(m) --report $t/missing/r.json"
refuse photo "photo: --report onto a folder" "$(m) --report $t/adir"
refuse photo "photo: --kernels into a missing folder" "$(m) --kernels $t/missing/k.png"
refuse photo "photo: --kernels onto a folder" "$(m) --kernels $t/adir"
refuse photo "photo: --kernels x.bmp" "$(m) --kernels $t/k.bmp" "$t/k.bmp"
refuse photo "photo: --compare x.gif" "$(m) --compare $t/c.gif" "$t/c.gif"
refuse photo "photo: --compare into a missing folder" "$(m) --compare $t/missing/c.png"
refuse photo "photo: --compare onto a folder" "$(m) --compare $t/adir"
refuse run_case "photo: -o onto a folder" "" "photo.png" photo "$t/photo.png" -o "$t/adir" $(m)
refuse run_case "deconvolve: -o equal to the kernel" "" "photo.png kernel.csv" deconvolve "$t/photo.png" --kernel "$t/kernel.csv" -o "$t/kernel.csv"
refuse run_case "simulate: -o x.gif" "$t/x.gif" "sharp.pgm" simulate "$t/sharp.pgm" -o "$t/x.gif" $(m)
refuse run_case "kernels: -o equal to the camera" "" "camera.json" kernels $(m) -o "$t/camera.json"
refuse run_case "sequence: --report into a missing folder" "$t/seqout/q0.png $t/seqout/q1.png" "q0.png q1.png" sequence "$t/q0.png" "$t/q1.png" -o "$t/seqout" --frame-interval 0.2 --exposure 0.05 --report "$t/missing/r.json"
refuse run_case "sequence: --report onto a folder" "$t/seqout/q0.png $t/seqout/q1.png" "q0.png q1.png" sequence "$t/q0.png" "$t/q1.png" -o "$t/seqout" --frame-interval 0.2 --exposure 0.05 --report "$t/adir"
refuse run_case "sequence: --report equal to a frame" "$t/seqout/q0.png $t/seqout/q1.png" "q0.png q1.png" sequence "$t/q0.png" "$t/q1.png" -o "$t/seqout" --frame-interval 0.2 --exposure 0.05 --report "$t/q0.png"
refuse run_case "sequence: --report equal to an output frame" "$t/seqout/q1.png" "q0.png q1.png" sequence "$t/q0.png" "$t/q1.png" -o "$t/seqout" --frame-interval 0.2 --exposure 0.05 --report "$t/seqout/q0.png"
refuse run_case "sequence: -o holding an input" "" "q0.png q1.png" sequence "$t/q0.png" "$t/q1.png" -o "$t" --frame-interval 0.2 --exposure 0.05
refuse run_case "kernels: --report equal to the log" "$t/k.png" "imu.csv" kernels $(m) -o "$t/k.png" --report "$t/imu.csv"
refuse run_case "kernels: --report into a missing folder" "$t/k.png" "imu.csv" kernels $(m) -o "$t/k.png" --report "$t/missing/r.json"
refuse run_case "kernels: --report onto a folder" "$t/k.png" "imu.csv" kernels $(m) -o "$t/k.png" --report "$t/adir"
refuse run_case "kernels: --report equal to -o" "" "imu.csv" kernels $(m) -o "$t/k.png" --report "$t/k.png"
refuse run_case "deconvolve: -o onto a folder" "" "photo.png kernel.csv" deconvolve "$t/photo.png" --kernel "$t/kernel.csv" -o "$t/adir"
refuse run_case "simulate: -o equal to the log" "" "imu.csv sharp.pgm" simulate "$t/sharp.pgm" -o "$t/imu.csv" $(m)
ln -sf "$t/imu.csv" "$t/link.png"
refuse run_case "simulate: -o a symlink to the log" "" "imu.csv sharp.pgm" simulate "$t/sharp.pgm" -o "$t/link.png" $(m)
run_case "deconvolve: /dev/zero as the kernel" "$O" "photo.png" deconvolve "$t/photo.png" --kernel /dev/zero -o "$O"
head -c 3000000 /dev/zero | tr '\0' '1' >"$t/kernel_longline.csv"
run_case "deconvolve: a 3 MB kernel line" "$O" "photo.png kernel_longline.csv" deconvolve "$t/photo.png" --kernel "$t/kernel_longline.csv" -o "$O"
photo "photo: /dev/zero as the depth grid" "$(m) --depth-grid /dev/zero --rotation-centre 0,0.05,-0.25"
# Other commands.
run_case "eval: NaN float TIFF" "" "nan.tif photo.png" eval "$t/photo.png" "$t/nan.tif"
run_case "eval: truncated PNG" "" "truncated.png photo.png" eval "$t/photo.png" "$t/truncated.png"
run_case "deconvolve: 30k x 30k JPEG kernel" "$O" "huge.jpg photo.png" deconvolve "$t/photo.png" --kernel "$t/huge.jpg" -o "$O"
run_case "deconvolve: 1-bit TIFF bomb kernel" "$O" "bomb1bit.tif photo.png" deconvolve "$t/photo.png" --kernel "$t/bomb1bit.tif" -o "$O"
cp "$t/photo.png" "$t/f000.png"; cp "$t/photo2.png" "$t/f001.png"
refuse run_case "video: gyro rates 1e308" "$t/v000.png $t/v001.png" "imu_1e308.csv f000.png" video "$t/f%03d.png" -o "$t/v%03d.png" --imu "$t/imu_1e308.csv" --camera "$t/camera.json" --frame-times "$t/frames.csv"
refuse run_case "video: --report equal to the log" "$t/v000.png $t/v001.png" "imu.csv f000.png" video "$t/f%03d.png" -o "$t/v%03d.png" --imu "$t/imu.csv" --camera "$t/camera.json" --frame-times "$t/frames.csv" --report "$t/imu.csv"
refuse run_case "video: --report into a missing folder" "$t/v000.png $t/v001.png" "imu.csv f000.png" video "$t/f%03d.png" -o "$t/v%03d.png" --imu "$t/imu.csv" --camera "$t/camera.json" --frame-times "$t/frames.csv" --report "$t/missing/r.json"
refuse run_case "calibrate: /dev/zero as timestamps" "$t/cal.json" "imu.csv photo.png" calibrate "$t/photo.png" "$t/photo2.png" --imu "$t/imu.csv" --timestamps /dev/zero -o "$t/cal.json"
refuse run_case "calibrate: -o equal to the log" "" "imu.csv photo.png" calibrate "$t/photo.png" "$t/photo2.png" --imu "$t/imu.csv" --timestamps "$t/imu.csv" -o "$t/imu.csv"
refuse run_case "sequence: --frame-interval 1e-300" "$t/seqout/q0.png $t/seqout/q1.png" "q0.png q1.png" sequence "$t/q0.png" "$t/q1.png" -o "$t/seqout" --frame-interval 1e-300 --exposure 0.05
refuse run_case "sequence: --frame-interval inf" "$t/seqout/q0.png $t/seqout/q1.png" "q0.png q1.png" sequence "$t/q0.png" "$t/q1.png" -o "$t/seqout" --frame-interval inf --exposure 0.05
run_case "sequence: --code of 10^5 chops" "$t/seqout/q0.png $t/seqout/q1.png" "q0.png q1.png" sequence "$t/q0.png" "$t/q1.png" -o "$t/seqout" --frame-interval 0.2 --code "$(head -c 100000 /dev/zero | tr '\0' '1')" --chop 1e-6
# Gyroflow .gcsv with an absurd gyro scale.
{
  printf 'GYROFLOW IMU LOG\ntscale,1\ngscale,1e300\nt,gx,gy,gz\n'
  for i in $(seq 0 200); do printf '%.3f,1,2,1\n' "$(echo "10 + $i*0.005" | bc -l)"; done
} >"$t/huge_gscale.gcsv"
refuse photo "photo: .gcsv gscale 1e300" "$(m huge_gscale.gcsv)"
# Real data, when there: DeepGyro's Shield tablet with a nanosecond time typed as seconds.
dg=$data/deepgyro/raw_shield_tablet
if [ -f "$dg/images/0003.jpg" ]; then
  echo '{"width": 1920, "height": 1080, "fx": 1500, "readout_s": 0.03, "time_offset_s": 0.0176}' \
    >"$t/shield.json"
  refuse run_case "photo: DeepGyro, --exposure-start 767767659000 (ns as s)" "$O" "shield.json" \
    photo "$dg/images/0003.jpg" -o "$O" --imu "$dg/imu/imu.txt" --camera "$t/shield.json" \
    --exposure-start 767767659000 --exposure 0.02
  refuse run_case "photo: DeepGyro, --report equal to the log" "$O" "shield.json" \
    photo "$dg/images/0003.jpg" -o "$O" --imu "$dg/imu/imu.txt" --camera "$t/shield.json" \
    --exposure-start 767.767659 --exposure 0.02 --report "$dg/imu/imu.txt"
fi


# === The second battery: every reader, every command, every numeric flag ======================
# Forged images through every command that reads one.
for f in png_badcrc.png png_zero.png png_noplte.png png_idat_cut.png png_bitdepth3.png \
         png_bomb400mp.png png_chunk_huge.png empty.png text.png random.jpg jpeg_nosos.jpg \
         jpeg_zero.jpg jpeg_65500.jpg jpeg_cut.jpg tiff_loop.tif tiff_strip_beyond.tif \
         tiff_count_huge.tif tiff_zero.tif tiff_bps64.tif tiff_spp1000.tif tiff_lzw_junk.tif \
         tiff_tiled_bomb.tif tiff_jpeg_junk.tif tiff_noifd.tif pnm_huge.pgm pnm_maxval0.pgm \
         pnm_negative.pgm pnm_cut.ppm pnm_maxval_huge.pgm pnm_p4_huge.pbm; do
  run_case "photo: $f" "$O" "$f" photo "$t/$f" -o "$O" $(m)
  run_case "deconvolve: $f" "$O" "$f kernel.csv" deconvolve "$t/$f" --kernel "$t/kernel.csv" -o "$O"
  run_case "deconvolve: $f as the kernel" "$O" "$f photo.png" deconvolve "$t/photo.png" --kernel "$t/$f" -o "$O"
  run_case "eval: $f" "" "$f photo.png" eval "$t/photo.png" "$t/$f"
done
for f in png_rgba16.png png_adam7.png jpeg_cmyk.jpg pnm_16.pgm png_bomb4mp.png; do
  run_case "simulate: $f" "$O" "$f" simulate "$t/$f" -o "$O" $(m)
  run_case "kernels --photo: $f" "$t/k.png" "$f" kernels $(m) --photo "$t/$f" -o "$t/k.png"
done
for f in png_bomb400mp.png tiff_tiled_bomb.tif jpeg_65500.jpg pnm_huge.pgm; do
  refuse run_case "simulate: $f" "$O" "$f" simulate "$t/$f" -o "$O" $(m)
  refuse run_case "kernels --photo: $f" "$t/k.png" "$f" kernels $(m) --photo "$t/$f" -o "$t/k.png"
  refuse run_case "sequence: $f as a frame" "$t/seqout/q0.png" "$f q0.png" sequence "$t/q0.png" "$t/$f" -o "$t/seqout" --frame-interval 0.2 --exposure 0.05
  refuse run_case "calibrate: $f as a photo" "$t/cal.json" "$f imu.csv" calibrate "$t/photo.png" "$t/$f" --imu "$t/imu.csv" --timestamps "$t/ts.csv" -o "$t/cal.json"
done
printf '10.225\n10.425\n' >"$t/ts.csv"
refuse run_case "photo: --memory-budget 0.3 on a 16 MP photo" "$O" "png_bomb16mp.png" photo "$t/png_bomb16mp.png" -o "$O" $(m) --memory-budget 0.3
refuse run_case "deconvolve: --memory-budget 0.3 on a 16 MP photo" "$O" "png_bomb16mp.png" deconvolve "$t/png_bomb16mp.png" --kernel "$t/kernel.csv" -o "$O" --memory-budget 0.3
for v in 0 -1 nan inf 1e300 abc; do
  refuse run_case "photo: --memory-budget $v" "$O" "photo.png" photo "$t/photo.png" -o "$O" $(m) --memory-budget "$v"
done

# Logs: broken in every way a text log breaks.
mklog() { printf "$2" >"$t/$1"; }
mklog log_empty.csv ''
mklog log_header.csv 't,gx,gy,gz\n'
mklog log_one.csv 't,gx,gy,gz\n10.2,0,0,0\n'
mklog log_dup.csv 't,gx,gy,gz\n10,0,0,0\n10,0,0,0\n10,0,0,0\n'
mklog log_nan_time.csv 't,gx,gy,gz\nnan,0,0,0\n10.5,0,0,0\n'
mklog log_inf_time.csv 't,gx,gy,gz\n10,0,0,0\ninf,0,0,0\n'
mklog log_1e300_time.csv 't,gx,gy,gz\n10,0,0,0\n1e300,0,0,0\n'
mklog log_neg_time.csv 't,gx,gy,gz\n-1e300,0,0,0\n10.5,0,0,0\n'
mklog log_ns_huge.csv 't_ns,gx,gy,gz\n9223372036854775807,0,0,0\n9223372036854775806,0,0,0\n'
mklog log_semicolon.csv 't;gx;gy;gz\n10;0;0;0\n10.5;0;0;0\n'
mklog log_cols.csv 't,gx,gy,gz\n10,0,0,0\n10.5,0,0\n'
mklog log_units.csv 'time [s],gyro_x [deg/s],gyro_y [deg/s],gyro_z [deg/s]\n10,1e9,0,0\n10.5,1e9,0,0\n'
mklog log_android.txt '4 10000000000\n4 10005000000 0 0 0\n99 1 2 3 4\n'
mklog log_android_accel.txt '1 10000000000 0 9.8 0\n1 10005000000 0 9.8 0\n'
mklog log_lai.txt '0 0 0 0 0 0\n'
mklog log_tsv.tsv '10000000000\t0\t0\n'
mklog log_binary.csv '\x00\x01\x02\xff\xfe'
head -c 2000 /dev/urandom >"$t/log_random.bin"
awk 'BEGIN{printf "t"; for(i=0;i<100000;i++) printf ",c%d", i; print ""}' >"$t/log_wide.csv"
awk 'BEGIN{print "t,gx,gy,gz"; for(i=0;i<2000000;i++) printf "%.6f,0.1,0.2,0.05\n", 10+i*1e-6}' >"$t/log_2m.csv"
mkfifo "$t/log_fifo.csv"
for f in log_empty.csv log_header.csv log_one.csv log_dup.csv log_nan_time.csv log_inf_time.csv \
         log_1e300_time.csv log_neg_time.csv log_ns_huge.csv log_semicolon.csv log_cols.csv \
         log_units.csv log_android.txt log_android_accel.txt log_lai.txt log_tsv.tsv \
         log_binary.csv log_random.bin log_wide.csv; do
  refuse photo "photo: log $f" "$(m $f)" "" "$f"
done
photo "photo: a 2-million-line log" "$(m log_2m.csv)" "" "log_2m.csv"
refuse photo "photo: a FIFO as the log" "$(m log_fifo.csv)"
refuse photo "photo: a folder as the log" "--imu $t/adir --camera $t/camera.json --exposure-start 10.2 --exposure 0.05"
for fmt in android tsv lai gcsv gpmf orientation; do
  refuse photo "photo: the CSV log read as --imu-format $fmt" "$(m) --imu-format $fmt"
done
refuse photo "photo: --imu-format bogus" "$(m) --imu-format bogus"
# Gyroflow .gcsv headers with absurd values.
gcsv() {
  { printf 'GYROFLOW IMU LOG\nversion,1.3\n%b' "$2"; printf 't,gx,gy,gz\n';
    for i in $(seq 0 200); do printf '%d,1,2,1\n' $((10000 + i * 5)); done; } >"$t/$1"
}
gcsv g_tscale0.gcsv 'tscale,0\n'
gcsv g_tscaleneg.gcsv 'tscale,-0.001\n'
gcsv g_tscalenan.gcsv 'tscale,nan\n'
gcsv g_tscale_tiny.gcsv 'tscale,1e-300\n'
gcsv g_tscale_huge.gcsv 'tscale,1e300\n'
gcsv g_gscale_neg.gcsv 'tscale,0.001\ngscale,-1e300\n'
gcsv g_orient.gcsv 'tscale,0.001\norientation,ABC\n'
gcsv g_orient2.gcsv 'tscale,0.001\norientation,XXZ\n'
gcsv g_readout.gcsv 'tscale,0.001\nframe_readout_time,1e300\n'
gcsv g_direction.gcsv 'tscale,0.001\nframe_readout_time,10\nframe_readout_direction,3\n'
for f in g_tscale0.gcsv g_tscaleneg.gcsv g_tscalenan.gcsv g_tscale_tiny.gcsv g_tscale_huge.gcsv \
         g_gscale_neg.gcsv g_orient.gcsv g_orient2.gcsv g_readout.gcsv g_direction.gcsv; do
  refuse photo "photo: .gcsv $f" "$(m $f)" "" "$f"
done
# GoPro GPMF payloads and MP4 boxes (tests/hostile/make_inputs.py).
for f in gpmf_scal1.raw gpmf_scal0.raw gpmf_scalneg.raw gpmf_repeat_huge.raw gpmf_cut.raw \
         gpmf_deep.raw mp4_stsz_huge.mp4 mp4_timescale0.mp4 mp4_offset_beyond.mp4 \
         mp4_moov_huge.mp4 mp4_scal1.mp4 mp4_box0.mp4 mp4_largesize.mp4; do
  refuse run_case "simulate: GPMF $f" "$O" "$f sharp.pgm" simulate "$t/sharp.pgm" -o "$O" --imu "$t/$f" --camera "$t/camera.json" --exposure-start 0.5 --exposure 0.05
  refuse run_case "kernels: GPMF $f" "$t/k.png" "$f" kernels --imu "$t/$f" --camera "$t/camera.json" --exposure-start 0.5 --exposure 0.05 -o "$t/k.png"
done
# An stts entry of 2^32 samples for one payload: the samples it has are read.
run_case "simulate: GPMF mp4_stts_huge.mp4" "$O" "mp4_stts_huge.mp4" simulate "$t/sharp.pgm" -o "$O" --imu "$t/mp4_stts_huge.mp4" --camera "$t/camera.json" --exposure-start 0.5 --exposure 0.05
run_case "simulate: GPMF payload with a huge STMP" "$O" "gpmf_stmp_huge.raw" simulate "$t/sharp.pgm" -o "$O" --imu "$t/gpmf_stmp_huge.raw" --camera "$t/camera.json" --exposure-start 0.5 --exposure 0.05
run_case "simulate: a valid GPMF payload" "$O" "gpmf_ok.raw" simulate "$t/sharp.pgm" -o "$O" --imu "$t/gpmf_ok.raw" --camera "$t/camera.json" --exposure-start 0.5 --exposure 0.05
run_case "simulate: a valid GPMF MP4" "$O" "mp4_ok.mp4" simulate "$t/sharp.pgm" -o "$O" --imu "$t/mp4_ok.mp4" --camera "$t/camera.json" --exposure-start 0.5 --exposure 0.05

# Camera files: every field out of its range, and files that are no camera.
camj() { echo "$2" >"$t/$1"; }
camj c_w0.json '{"width": 0, "height": 48, "fx": 60}'
camj c_wneg.json '{"width": -64, "height": 48, "fx": 60}'
camj c_w1e300.json '{"width": 1e300, "height": 48, "fx": 60}'
camj c_wfrac.json '{"width": 64.5, "height": 48, "fx": 60}'
camj c_wstr.json '{"width": "64", "height": 48, "fx": 60}'
camj c_h1e300.json '{"width": 64, "height": 1e300, "fx": 60}'
camj c_fy.json '{"width": 64, "height": 48, "fx": 60, "fy": 1e300}'
camj c_fyneg.json '{"width": 64, "height": 48, "fx": 60, "fy": -60}'
camj c_cy.json '{"width": 64, "height": 48, "fx": 60, "cy": -1e300}'
camj c_readout.json '{"width": 64, "height": 48, "fx": 60, "readout_s": 1e300}'
camj c_readoutneg.json '{"width": 64, "height": 48, "fx": 60, "readout_s": -0.01}'
camj c_offset.json '{"width": 64, "height": 48, "fx": 60, "time_offset_s": 1e300}'
camj c_offset_neg.json '{"width": 64, "height": 48, "fx": 60, "time_offset_s": -9.3e9}'
camj c_rot.json '{"width": 64, "height": 48, "fx": 60, "imu_to_camera": [[1,0,0],[0,1,0],[0,0,-1]]}'
camj c_rot_nan.json '{"width": 64, "height": 48, "fx": 60, "imu_to_camera": [[1e308,0,0],[0,1e308,0],[0,0,1e308]]}'
camj c_rot_shape.json '{"width": 64, "height": 48, "fx": 60, "imu_to_camera": [1,0,0]}'
camj c_lens.json '{"width": 64, "height": 48, "fx": 60, "distortion_model": "fisheye", "distortion_coeffs": [1e300, 0, 0, 0]}'
camj c_lens_fold.json '{"width": 64, "height": 48, "fx": 60, "distortion_model": "brown-conrady", "distortion_coeffs": [-50, 0, 0, 0, 0]}'
camj c_lens_model.json '{"width": 64, "height": 48, "fx": 60, "distortion_model": "bogus"}'
camj c_lens_count.json '{"width": 64, "height": 48, "fx": 60, "distortion_model": "fisheye", "distortion_coeffs": [0, 0]}'
camj c_unknown.json '{"width": 64, "height": 48, "fx": 60, "readout": 0.01}'
camj c_array.json '[64, 48, 60]'
camj c_trunc.json '{"width": 64, "height": 48, "fx": '
camj c_gyroflow.json '{"calib_dimension": {"w": 0, "h": 48}, "fisheye_params": {"camera_matrix": [[60,0,32],[0,60,24],[0,0,1]], "distortion_coeffs": [0,0,0,0]}}'
camj c_gyroflow_k.json '{"calib_dimension": {"w": 64, "h": 48}, "fisheye_params": {"camera_matrix": [[1e300,0,32],[0,60,24],[0,0,1]], "distortion_coeffs": [0,0,0,0]}}'
camj c_gyroflow_shape.json '{"calib_dimension": {"w": 64, "h": 48}, "fisheye_params": {"camera_matrix": [60, 0, 32], "distortion_coeffs": [0]}}'
camj c_gyroflow_readout.json '{"calib_dimension": {"w": 64, "h": 48}, "fisheye_params": {"camera_matrix": [[60,0,32],[0,60,24],[0,0,1]], "distortion_coeffs": [0,0,0,0]}, "frame_readout_time": -5}'
python3 -c "print('[' * 200000 + ']' * 200000)" >"$t/c_deep.json"
python3 -c "print('{\"width\": 64, \"height\": 48, \"fx\": 60, \"calibration\": \"' + 'x' * 70000000 + '\"}')" >"$t/c_70mb.json"
for f in c_w0.json c_wneg.json c_w1e300.json c_wfrac.json c_wstr.json c_h1e300.json c_fy.json \
         c_fyneg.json c_cy.json c_readout.json c_readoutneg.json c_offset.json c_offset_neg.json \
         c_rot.json c_rot_nan.json c_rot_shape.json c_lens.json c_lens_fold.json c_lens_model.json \
         c_lens_count.json c_unknown.json c_array.json c_trunc.json c_gyroflow.json \
         c_gyroflow_k.json c_gyroflow_shape.json c_gyroflow_readout.json c_deep.json c_70mb.json; do
  refuse photo "photo: camera $f" "$(m imu.csv $f)" "" "$f"
  refuse run_case "kernels: camera $f" "$t/k.png" "$f" kernels $(m imu.csv $f) -o "$t/k.png"
done
refuse photo "photo: /dev/zero as the camera" "--imu $t/imu.csv --camera /dev/zero --exposure-start 10.2 --exposure 0.05"
refuse photo "photo: a FIFO as the camera" "--imu $t/imu.csv --camera $t/log_fifo.csv --exposure-start 10.2 --exposure 0.05"

# Every numeric flag of every command with absurd values.
for v in 1e308 -1e308 nan inf -inf 0 -1 1e-320; do
  photo "photo: --exposure $v" "$(m imu.csv camera.json 10.2 $v)"
  photo "photo: --exposure-start $v" "$(m imu.csv camera.json $v)"
  photo "photo: --readout $v" "$(m) --readout $v"
  photo "photo: --time-offset $v" "$(m) --time-offset $v"
  photo "photo: --depth $v" "$(m) --depth $v --rotation-centre 0,0.05,-0.25"
  photo "photo: --rotation-centre $v,0,0" "$(m) --depth 1 --rotation-centre $v,0,0"
  photo "photo: --noise $v" "$(m) --noise $v"
  photo "photo: --gyro-bias $v,$v,$v" "$(m) --gyro-bias $v,$v,$v"
  run_case "simulate: --noise $v" "$O" "sharp.pgm" simulate "$t/sharp.pgm" -o "$O" $(m) --noise "$v"
  run_case "simulate: --readout $v" "$O" "sharp.pgm" simulate "$t/sharp.pgm" -o "$O" $(m) --readout "$v"
  run_case "kernels: --time-offset $v" "$t/k.png" "imu.csv" kernels $(m) --time-offset "$v" -o "$t/k.png"
  run_case "deconvolve: --alpha $v" "$O" "photo.png kernel.csv" deconvolve "$t/photo.png" --kernel "$t/kernel.csv" -o "$O" --alpha "$v"
  run_case "deconvolve: --noise $v" "$O" "photo.png kernel.csv" deconvolve "$t/photo.png" --kernel "$t/kernel.csv" -o "$O" --noise "$v"
  run_case "deconvolve: --regularization $v" "$O" "photo.png kernel.csv" deconvolve "$t/photo.png" --kernel "$t/kernel.csv" -o "$O" --regularization "$v"
  run_case "sequence: --frame-interval $v" "$t/seqout/q0.png $t/seqout/q1.png" "q0.png q1.png" sequence "$t/q0.png" "$t/q1.png" -o "$t/seqout" --frame-interval "$v" --exposure 0.05
  run_case "sequence: --exposure $v" "$t/seqout/q0.png $t/seqout/q1.png" "q0.png q1.png" sequence "$t/q0.png" "$t/q1.png" -o "$t/seqout" --frame-interval 0.2 --exposure "$v"
  run_case "sequence: --chop $v" "$t/seqout/q0.png $t/seqout/q1.png" "q0.png q1.png" sequence "$t/q0.png" "$t/q1.png" -o "$t/seqout" --frame-interval 0.2 --code raskar --chop "$v"
  run_case "sequence: --focal $v" "$t/seqout/q0.png $t/seqout/q1.png" "q0.png q1.png" sequence "$t/q0.png" "$t/q1.png" -o "$t/seqout" --frame-interval 0.2 --exposure 0.05 --focal "$v"
  run_case "sequence: --noise $v" "$t/seqout/q0.png $t/seqout/q1.png" "q0.png q1.png" sequence "$t/q0.png" "$t/q1.png" -o "$t/seqout" --frame-interval 0.2 --exposure 0.05 --noise "$v"
  run_case "calibrate: --fit-time-offset $v" "$t/cal.json" "imu.csv" calibrate "$t/photo.png" "$t/photo2.png" --imu "$t/imu.csv" --timestamps "$t/ts.csv" -o "$t/cal.json" --fit-time-offset "$v"
  run_case "calibrate: --min-rotation $v" "$t/cal.json" "imu.csv" calibrate "$t/photo.png" "$t/photo2.png" --imu "$t/imu.csv" --timestamps "$t/ts.csv" -o "$t/cal.json" --min-rotation "$v"
  run_case "video: --exposure $v" "$t/v000.png $t/v001.png" "imu.csv f000.png" video "$t/f%03d.png" -o "$t/v%03d.png" --imu "$t/imu.csv" --camera "$t/camera.json" --frame-times "$t/frames.csv" --exposure "$v"
  run_case "video: --readout $v" "$t/v000.png $t/v001.png" "imu.csv f000.png" video "$t/f%03d.png" -o "$t/v%03d.png" --imu "$t/imu.csv" --camera "$t/camera.json" --frame-times "$t/frames.csv" --readout "$v"
done
for v in -1 0 1000000000 99999999999999999999 abc; do
  run_case "deconvolve: --iterations $v" "$O" "photo.png kernel.csv" deconvolve "$t/photo.png" --kernel "$t/kernel.csv" -o "$O" --method rl --iterations "$v"
  run_case "deconvolve: --cg-iterations $v" "$O" "photo.png kernel.csv" deconvolve "$t/photo.png" --kernel "$t/kernel.csv" -o "$O" --cg-iterations "$v"
  run_case "sequence: --iterations $v" "$t/seqout/q0.png $t/seqout/q1.png" "q0.png q1.png" sequence "$t/q0.png" "$t/q1.png" -o "$t/seqout" --frame-interval 0.2 --exposure 0.05 --iterations "$v"
  run_case "eval: --border $v" "" "photo.png photo2.png" eval "$t/photo.png" "$t/photo2.png" --border "$v"
  run_case "photo: --frame $v" "$O" "photo.png frames.csv" photo "$t/photo.png" -o "$O" --imu "$t/imu.csv" --camera "$t/camera.json" --frame-times "$t/frames.csv" --frame "$v"
  run_case "video: --crf $v" "$t/v.mp4" "imu.csv f000.png" video "$t/f%03d.png" -o "$t/v.mp4" --imu "$t/imu.csv" --camera "$t/camera.json" --frame-times "$t/frames.csv" --crf "$v"
  run_case "simulate: --seed $v" "$O" "sharp.pgm" simulate "$t/sharp.pgm" -o "$O" $(m) --seed "$v"
done
refuse run_case "kernels: --field equal to the log" "$t/k.png" "imu.csv" kernels $(m) -o "$t/k.png" --field "$t/imu.csv"
refuse run_case "kernels: --field equal to -o" "" "imu.csv" kernels $(m) -o "$t/k.png" --field "$t/k.png"
refuse run_case "kernels: --field onto a folder" "$t/k.png" "imu.csv" kernels $(m) -o "$t/k.png" --field "$t/adir"
refuse run_case "kernels: --field into a missing folder" "$t/k.png" "imu.csv" kernels $(m) -o "$t/k.png" --field "$t/missing/f.kf"
for v in 0/0 5/2 -1/3 abc 1/99999999999; do
  run_case "batch: --shard $v" "" "jobs.csv" batch "$t/jobs.csv" --shard "$v"
done
for v in 0 -1 1000000000; do
  run_case "batch: --jobs $v" "" "jobs.csv" batch "$t/jobs.csv" --jobs "$v"
done
for v in "" 2 1e300:2e300 5:3 abc 0:99999999999 -1:1; do
  run_case "video: --frames '$v'" "$t/v000.png $t/v001.png" "imu.csv f000.png" video "$t/f%03d.png" -o "$t/v%03d.png" --imu "$t/imu.csv" --camera "$t/camera.json" --frame-times "$t/frames.csv" --frames "$v"
done
run_case "sequence: --code empty" "$t/seqout/q0.png $t/seqout/q1.png" "q0.png q1.png" sequence "$t/q0.png" "$t/q1.png" -o "$t/seqout" --frame-interval 0.2 --code "" --chop 0.001
run_case "sequence: --yaw 1e300" "$t/seqout/q0.png $t/seqout/q1.png" "q0.png q1.png" sequence "$t/q0.png" "$t/q1.png" -o "$t/seqout" --frame-interval 0.2 --exposure 0.05 --yaw 1e300
refuse run_case "sequence: --exposure 1000 frame intervals" "$t/seqout/q0.png $t/seqout/q1.png" "q0.png q1.png" sequence "$t/q0.png" "$t/q1.png" -o "$t/seqout" --frame-interval 0.001 --exposure 1
refuse run_case "sequence: a code of 1000 frame intervals" "$t/seqout/q0.png $t/seqout/q1.png" "q0.png q1.png" sequence "$t/q0.png" "$t/q1.png" -o "$t/seqout" --frame-interval 0.001 --code raskar --chop 0.02

# Other files: frame times, depth grids, kernels, kernel fields, timestamps, batch lists.
mklog ft_zero.csv 'frame,exposure_start_s,exposure_s\n0,10.2,0\n1,10.4,0\n'
mklog ft_huge.csv 'frame,exposure_start_s,exposure_s\n0,10.2,1e300\n1,10.4,1e300\n'
mklog ft_nan.csv 'frame,exposure_start_s,exposure_s\n0,nan,0.05\n1,10.4,0.05\n'
mklog ft_order.csv 'frame,exposure_start_s,exposure_s\n1,10.4,0.05\n0,10.2,0.05\n'
mklog ft_repeat.csv 'frame,exposure_start_s,exposure_s\n0,10.2,0.05\n0,10.4,0.05\n'
mklog ft_gap.csv 'frame,exposure_start_s,exposure_s\n0,10.2,0.05\n999999999,10.4,0.05\n'
mklog ft_ns.txt '9223372036854775807 20000000\n9223372036854775806 20000000\n'
for f in ft_zero.csv ft_huge.csv ft_nan.csv ft_order.csv ft_repeat.csv ft_gap.csv ft_ns.txt; do
  refuse run_case "photo: frame times $f" "$O" "$f photo.png" photo "$t/photo.png" -o "$O" --imu "$t/imu.csv" --camera "$t/camera.json" --frame-times "$t/$f" --frame 0
  refuse run_case "video: frame times $f" "$t/v000.png $t/v001.png" "$f f000.png" video "$t/f%03d.png" -o "$t/v%03d.png" --imu "$t/imu.csv" --camera "$t/camera.json" --frame-times "$t/$f"
done
mklog d_zero.csv '0,0\n0,0\n'
mklog d_neg.csv '-1,-1\n-1,-1\n'
mklog d_nan.csv 'nan,1\n1,1\n'
mklog d_huge.csv '1e300,1e300\n1e300,1e300\n'
mklog d_tiny.csv '1e-300,1e-300\n1e-300,1e-300\n'
mklog d_ragged.csv '1,1,1\n1\n'
mklog d_empty.csv ''
awk 'BEGIN{for(y=0;y<2000;y++){for(x=0;x<2000;x++) printf "%s1", (x?",":""); print ""}}' >"$t/d_big.csv"
for f in d_zero.csv d_neg.csv d_nan.csv d_huge.csv d_tiny.csv d_ragged.csv d_empty.csv; do
  refuse photo "photo: depth grid $f" "$(m) --depth-grid $t/$f --rotation-centre 0,0.05,-0.25" "" "$f"
done
photo "photo: a 2000x2000 depth grid" "$(m) --depth-grid $t/d_big.csv --rotation-centre 0,0.05,-0.25" "" "d_big.csv"
mklog k_zero.csv '0,0,0\n0,0,0\n0,0,0\n'
mklog k_neg.csv '1,-1,1\n1,1,1\n1,1,1\n'
mklog k_even.csv '1,1\n1,1\n'
mklog k_ragged.csv '1,1,1\n1\n1,1,1\n'
mklog k_huge.csv '1e308,1e308,1e308\n1e308,1e308,1e308\n1e308,1e308,1e308\n'
mklog k_nan.csv '1,nan,1\n1,1,1\n1,1,1\n'
mklog k_empty.csv ''
mklog k_text.csv 'a,b,c\n1,1,1\n'
awk 'BEGIN{for(y=0;y<1001;y++){for(x=0;x<1001;x++) printf "%s1", (x?",":""); print ""}}' >"$t/k_1001.csv"
awk 'BEGIN{for(x=0;x<200001;x++) printf "%s1", (x?",":""); print ""}' >"$t/k_wide.csv"
for f in k_zero.csv k_neg.csv k_even.csv k_ragged.csv k_huge.csv k_nan.csv k_empty.csv k_text.csv; do
  refuse run_case "deconvolve: kernel $f" "$O" "photo.png $f" deconvolve "$t/photo.png" --kernel "$t/$f" -o "$O"
done
run_case "deconvolve: a 1001x1001 kernel on a 64x48 photo" "$O" "photo.png k_1001.csv" deconvolve "$t/photo.png" --kernel "$t/k_1001.csv" -o "$O"
run_case "deconvolve: a 200001x1 kernel" "$O" "photo.png k_wide.csv" deconvolve "$t/photo.png" --kernel "$t/k_wide.csv" -o "$O"
kf() { { echo "$2"; head -c "${3:-36}" /dev/zero; } >"$t/$1"; }
kf kf_tiles.kf '{"format": "unshake-kernel-field", "version": 1, "width": 64, "height": 48, "tiles_x": 16777216, "tiles_y": 16777216, "kernel_width": 3, "kernel_height": 3}'
kf kf_kernel.kf '{"format": "unshake-kernel-field", "version": 1, "width": 64, "height": 48, "tiles_x": 1, "tiles_y": 1, "kernel_width": 16777215, "kernel_height": 16777215}'
kf kf_short.kf '{"format": "unshake-kernel-field", "version": 1, "width": 64, "height": 48, "tiles_x": 1, "tiles_y": 1, "kernel_width": 3, "kernel_height": 3}' 12
kf kf_zero.kf '{"format": "unshake-kernel-field", "version": 1, "width": 64, "height": 48, "tiles_x": 1, "tiles_y": 1, "kernel_width": 3, "kernel_height": 3}' 36
kf kf_json.kf '{"format": "unshake-kernel-field", "version": 1, "width": [64], "height": {}}'
kf kf_text.kf 'not json'
for f in kf_tiles.kf kf_kernel.kf kf_short.kf kf_zero.kf kf_json.kf kf_text.kf; do
  refuse run_case "deconvolve: kernel field $f" "$O" "photo.png $f" deconvolve "$t/photo.png" --kernel-field "$t/$f" -o "$O"
done
refuse run_case "deconvolve: /dev/zero as the kernel field" "$O" "photo.png" deconvolve "$t/photo.png" --kernel-field /dev/zero -o "$O"
mklog ts_nan.csv 'nan\nnan\n'
mklog ts_huge.csv '1e300\n1e300\n'
mklog ts_short.csv '10.2\n'
mklog ts_names.csv 'nosuch.png,10.2\nphoto.png,10.4\n'
for f in ts_nan.csv ts_huge.csv ts_short.csv ts_names.csv; do
  refuse run_case "calibrate: timestamps $f" "$t/cal.json" "imu.csv $f" calibrate "$t/photo.png" "$t/photo2.png" --imu "$t/imu.csv" --timestamps "$t/$f" -o "$t/cal.json"
done
echo "input,output,imu,camera,exposure_start,exposure" >"$t/jobs.csv"
echo "$t/photo.png,$t/bo.png,$t/imu.csv,$t/camera.json,10.2,0.05" >>"$t/jobs.csv"
mklog jobs_bad.csv 'input,output\n/nonexistent.png,/tmp\n'
mklog jobs_empty.csv ''
printf 'input,output,imu,camera,exposure_start,exposure\n%s,%s,%s,%s,10.2,0.05\n' "$t/photo.png" "$t/photo.png" "$t/imu.csv" "$t/camera.json" >"$t/jobs_self.csv"
printf 'input,output,imu,camera,exposure_start,exposure\n%s,%s,%s,%s,1e300,nan\n' "$t/photo.png" "$t/bo.png" "$t/imu_1e308.csv" "$t/cam_fx1e308.json" >"$t/jobs_absurd.csv"
{ printf 'input,output\n'; head -c 3000000 /dev/zero | tr '\0' 'x'; echo; } >"$t/jobs_longline.csv"
for f in jobs_bad.csv jobs_empty.csv jobs_self.csv jobs_absurd.csv jobs_longline.csv; do
  run_case "batch: $f" "" "$f photo.png" batch "$t/$f"
done
run_case "batch: /dev/zero as the job list" "" "" batch /dev/zero

# Outputs pointing at inputs, folders, links, devices and a full disk.
ln -f "$t/photo.png" "$t/hard.png"
ln -sf "$t/photo.png" "$t/soft.png"
ln -sf "$t/kernel.csv" "$t/kernel_link.png"
refuse run_case "photo: -o a hard link to the photo" "" "photo.png" photo "$t/photo.png" -o "$t/hard.png" $(m)
refuse run_case "photo: -o a symlink to the photo" "" "photo.png" photo "$t/photo.png" -o "$t/soft.png" $(m)
refuse run_case "deconvolve: -o a hard link to the photo" "" "photo.png" deconvolve "$t/photo.png" --kernel "$t/kernel.csv" -o "$t/hard.png"
refuse run_case "deconvolve: -o a symlink to the kernel" "" "kernel.csv" deconvolve "$t/photo.png" --kernel "$t/kernel.csv" -o "$t/kernel_link.png"
refuse run_case "simulate: -o the input" "" "sharp.pgm" simulate "$t/photo.png" -o "$t/photo.png" $(m)
refuse run_case "simulate: -o a hard link to the input" "" "photo.png" simulate "$t/photo.png" -o "$t/hard.png" $(m)
refuse run_case "kernels: -o the log" "" "imu.csv" kernels $(m) -o "$t/imu.csv"
refuse run_case "kernels: --report the camera" "$t/k.png" "camera.json" kernels $(m) -o "$t/k.png" --report "$t/camera.json"
refuse run_case "kernels: -o the --photo" "" "photo.png" kernels $(m) --photo "$t/photo.png" -o "$t/photo.png"
refuse run_case "calibrate: -o the camera" "" "camera.json" calibrate "$t/photo.png" "$t/photo2.png" --imu "$t/imu.csv" --timestamps "$t/ts.csv" --camera "$t/camera.json" -o "$t/camera.json"
refuse run_case "calibrate: -o a photo" "" "photo.png" calibrate "$t/photo.png" "$t/photo2.png" --imu "$t/imu.csv" --timestamps "$t/ts.csv" -o "$t/photo.png"
refuse run_case "calibrate: -o the timestamps" "" "ts.csv" calibrate "$t/photo.png" "$t/photo2.png" --imu "$t/imu.csv" --timestamps "$t/ts.csv" -o "$t/ts.csv"
refuse run_case "calibrate: -o onto a folder" "" "" calibrate "$t/photo.png" "$t/photo2.png" --imu "$t/imu.csv" --timestamps "$t/ts.csv" -o "$t/adir"
refuse run_case "video: -o the frames' pattern" "" "f000.png f001.png" video "$t/f%03d.png" -o "$t/f%03d.png" --imu "$t/imu.csv" --camera "$t/camera.json" --frame-times "$t/frames.csv"
refuse run_case "video: -o the log" "" "imu.csv" video "$t/f%03d.png" -o "$t/imu.csv" --imu "$t/imu.csv" --camera "$t/camera.json" --frame-times "$t/frames.csv"
refuse run_case "video: --report the frame times" "$t/v000.png $t/v001.png" "frames.csv" video "$t/f%03d.png" -o "$t/v%03d.png" --imu "$t/imu.csv" --camera "$t/camera.json" --frame-times "$t/frames.csv" --report "$t/frames.csv"
refuse run_case "sequence: -o a file" "" "q0.png q1.png" sequence "$t/q0.png" "$t/q1.png" -o "$t/photo.png" --frame-interval 0.2 --exposure 0.05
ln -f "$t/imu.csv" "$t/hard_log.json"
refuse photo "photo: --report a hard link to the log (made)" "$(m) --report $t/hard_log.json"
refuse photo "photo: --kernels equal to --compare" "$(m) --kernels $t/kc.png --compare $t/kc.png" "$t/kc.png"
refuse photo "photo: a 300-byte output name" "$(m) -o $t/$(head -c 300 /dev/zero | tr '\0' 'a').png"
# Device nodes of our own (never the system's /dev/null: as root a rename would replace it).
if mknod "$t/fake_null" c 1 3 2>/dev/null && mknod "$t/fake_full.png" c 1 7 2>/dev/null; then
  refuse run_case "photo: -o a device (full)" "" "photo.png" photo "$t/photo.png" -o "$t/fake_full.png" $(m)
  refuse photo "photo: --report a device" "$(m) --report $t/fake_null"
  refuse run_case "deconvolve: -o a device" "" "photo.png" deconvolve "$t/photo.png" --kernel "$t/kernel.csv" -o "$t/fake_full.png"
  refuse run_case "simulate: -o a device" "" "sharp.pgm" simulate "$t/sharp.pgm" -o "$t/fake_full.png" $(m)
  refuse run_case "kernels: -o a device" "" "imu.csv" kernels $(m) -o "$t/fake_full.png"
  refuse run_case "calibrate: -o a device" "" "imu.csv" calibrate "$t/photo.png" "$t/photo2.png" --imu "$t/imu.csv" --timestamps "$t/ts.csv" -o "$t/fake_null"
  [ -c "$t/fake_null" ] && [ -c "$t/fake_full.png" ] || { fail=$((fail + 1)); echo "FAIL  DEVICE-REPLACED a device node was replaced"; }
fi
refuse run_case "photo: -o a FIFO" "" "photo.png" photo "$t/photo.png" -o "$t/log_fifo.csv" $(m)
# A full disk: a 64 kB tmpfs, filled (needs root and mount; skipped otherwise).
mkdir -p "$t/full"
if mount -t tmpfs -o size=64k none "$t/full" 2>/dev/null; then
  head -c 1000000 /dev/zero >"$t/full/fill" 2>/dev/null
  refuse run_case "photo: disk full" "$t/full/o.png" "photo.png" photo "$t/photo.png" -o "$t/full/o.png" $(m)
  refuse photo "photo: --report on a full disk" "$(m) --report $t/full/r.json"
  refuse run_case "deconvolve: disk full" "$t/full/o.png" "photo.png" deconvolve "$t/photo.png" --kernel "$t/kernel.csv" -o "$t/full/o.png"
  refuse run_case "simulate: disk full" "$t/full/o.png" "sharp.pgm" simulate "$t/sharp.pgm" -o "$t/full/o.png" $(m)
  refuse run_case "kernels: disk full" "$t/full/k.png" "imu.csv" kernels $(m) -o "$t/full/k.png"
  refuse run_case "sequence: disk full" "" "q0.png q1.png" sequence "$t/q0.png" "$t/q1.png" -o "$t/full" --frame-interval 0.2 --exposure 0.05
  refuse run_case "calibrate: disk full" "$t/full/c.json" "imu.csv" calibrate "$t/photo.png" "$t/photo2.png" --imu "$t/imu.csv" --timestamps "$t/ts.csv" -o "$t/full/c.json"
  refuse run_case "video: disk full" "$t/full/v000.png $t/full/v001.png" "f000.png" video "$t/f%03d.png" -o "$t/full/v%03d.png" --imu "$t/imu.csv" --camera "$t/camera.json" --frame-times "$t/frames.csv"
  if ls -a "$t/full" | grep -q -v -E '^(\.|\.\.|fill)$'; then fail=$((fail + 1)); echo "FAIL  TEMP-LEFT on the full disk: $(ls -a "$t/full" | tr '\n' ' ')"; fi
  umount "$t/full"
fi

echo "battery: $pass OK, $fail FAIL of $((pass + fail))"
[ $fail -eq 0 ]
