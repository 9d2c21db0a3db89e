#!/bin/bash
# Robot side-camera evaluation (docs/robot.md): simulated 640x480 sequences of text walls at
# 900 px/s, 30 fps, plain 26 ms vs Raskar's 52-chop code at 1 ms chops; deblurred by
# `unshake sequence`; scored by PSNR (8-bit sRGB files), tesseract OCR against what tesseract
# reads on the sharp frames, and SIFT inliers between consecutive frames.
# usage: bench/robot_eval.sh [BUILD_DIR] [OUT_DIR] [options] [-- unshake sequence flags]
#   --walls=PATH:SCALE,...  the walls (default: the three lai2016 text walls, x2, x2.4, x2.4)
#   --shutters=plain,coded  which sequences to deblur and score (default both)
#   --tag=NAME              deblurred frames go to <shutter>_deblurred<NAME>
#   --reuse                 keep OUT_DIR's sequences and their OCR (compare decoders on them)
#   --no-sift               skip the SIFT inlier counts
# Needs tesseract and python3 with numpy and PIL (Debian: python3-numpy python3-pil).
set -euo pipefail
B=build
O=/tmp/unshake_robot_eval
WALLS="" SHUTTERS="plain coded" TAG="" REUSE=0 SIFT=1
positional=0
while [ $# -gt 0 ]; do
  case "$1" in
    --walls=*) WALLS=${1#--walls=} ;;
    --shutters=*) SHUTTERS=${1#--shutters=}; SHUTTERS=${SHUTTERS//,/ } ;;
    --tag=*) TAG=${1#--tag=} ;;
    --reuse) REUSE=1 ;;
    --no-sift) SIFT=0 ;;
    --) shift; break ;;
    -*) echo "robot_eval.sh: unknown option $1" >&2; exit 2 ;;
    *) if [ $positional = 0 ]; then B=$1; else O=$1; fi; positional=$((positional + 1)) ;;
  esac
  shift
done
PY=${PYTHON:-/usr/bin/python3}
if [ $REUSE = 0 ] || [ ! -d "$O" ]; then
  rm -rf "$O"
  if [ -n "$WALLS" ]; then
    "$B/bench/robot_bench" --write-sequences="$O" --walls="$WALLS"
  else
    "$B/bench/robot_bench" --write-sequences="$O"
  fi
fi
mapfile -t names < <(cd "$O" && ls -d */ | tr -d /)
for t in "${names[@]}"; do
  for m in $SHUTTERS; do
    if [ $m = plain ]; then shutter="--exposure 0.026"; else shutter="--code raskar --chop 0.001"; fi
    start=$(date +%s.%N)
    "$B/src/unshake/exe/unshake" sequence "$O/$t/$m"/frame_*.png -o "$O/$t/${m}_deblurred$TAG" \
      --frame-interval 0.0333333 $shutter "$@" >/dev/null
    echo "$t $m: $(echo "$(date +%s.%N) - $start" | bc) s"
  done
done
for t in "${names[@]}"; do
  for v in sharp $SHUTTERS; do
    for f in "$O/$t/$v"/frame_*.png; do
      [ -f "${f%.png}.txt" ] || tesseract "$f" "${f%.png}" >/dev/null 2>&1
    done
  done
  for m in $SHUTTERS; do
    for f in "$O/$t/${m}_deblurred$TAG"/frame_*.png; do tesseract "$f" "${f%.png}" >/dev/null 2>&1; done
  done
done
variants=""
for m in $SHUTTERS; do variants="$variants $m ${m}_deblurred$TAG"; done
"$PY" - "$O" "$B/bench/robot_bench" "$SIFT" "${names[*]}" "$variants sharp" <<'PYEOF'
import sys, glob, os, json, subprocess, difflib
import numpy as np
from PIL import Image
out, bench, sift, names, variants = sys.argv[1], sys.argv[2], sys.argv[3] == '1', sys.argv[4].split(), sys.argv[5].split()
def psnr(a, b):
    a = np.asarray(Image.open(a).convert('RGB'), float); b = np.asarray(Image.open(b).convert('RGB'), float)
    return 10 * np.log10(255.0**2 / ((a - b)**2).mean())
def words(p):
    return [w for w in open(p).read().split() if any(c.isalnum() for c in w)]
def ocr_match(ref, got):
    # Recall of the sharp frame's words (as a multiset) among the words read on the frame.
    pool = list(got); hit = 0
    for w in ref:
        if w in pool: pool.remove(w); hit += 1
    return hit / max(len(ref), 1)
def char_ratio(ref, got):
    return difflib.SequenceMatcher(None, ' '.join(ref), ' '.join(got)).ratio()
total = {v: {'psnr': [], 'ocr': [], 'chars': [], 'sift': [], 'ref_words': 0} for v in variants}
print('| wall | frames | %s |' % ' | '.join(variants))
for t in names:
    frames = sorted(glob.glob(f'{out}/{t}/sharp/frame_*.png'))
    row = {}
    for v in variants:
        ps, oc, ch, si = [], [], [], []
        for k, s in enumerate(frames):
            f = s.replace('/sharp/', f'/{v}/')
            ps.append(psnr(s, f))
            ref, got = words(s[:-4] + '.txt'), words(f[:-4] + '.txt')
            if ref:
                oc.append(ocr_match(ref, got)); ch.append(char_ratio(ref, got))
            total[v]['ref_words'] += len(ref)
            if sift and k + 1 < len(frames):
                g = frames[k + 1].replace('/sharp/', f'/{v}/')
                si.append(json.loads(subprocess.check_output([bench, '--sift', f, g]))['inliers'])
        for key, vals in [('psnr', ps), ('ocr', oc), ('chars', ch), ('sift', si)]:
            total[v][key] += vals
        row[v] = (np.mean(ps), np.mean(oc) if oc else float('nan'), np.mean(ch) if ch else float('nan'), np.mean(si) if si else float('nan'))
    print(f'| {t} | {len(frames)} | ' + ' | '.join('%.2f dB, OCR %.0f%% (chars %.0f%%), SIFT %.0f' % (p, 100*o, 100*c, s) for p, o, c, s in row.values()) + ' |')
print()
for v in variants:
    d = total[v]
    print('%-24s PSNR %.2f dB  OCR word match %.1f%%  char similarity %.1f%%  SIFT inliers %.0f' % (
        v, np.mean(d['psnr']), 100*np.mean(d['ocr']) if d['ocr'] else float('nan'),
        100*np.mean(d['chars']) if d['chars'] else float('nan'), np.mean(d['sift']) if d['sift'] else float('nan')))
PYEOF
