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

echo "battery: $pass OK, $fail FAIL of $((pass + fail))"
[ $fail -eq 0 ]
