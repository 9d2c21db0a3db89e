#!/bin/bash
# Robot side-camera evaluation (docs/robot.md): simulated 640x480 sequences of the three
# lai2016 text walls at 900 px/s, 30 fps, plain 26 ms vs Raskar's 52-chop code at 1 ms chops;
# deblurred by `unshake sequence`; scored by PSNR (8-bit sRGB files), tesseract OCR against
# what tesseract reads on the sharp frames, and SIFT inliers between consecutive frames.
# usage: bench/robot_eval.sh [BUILD_DIR] [OUT_DIR]     (needs tesseract, python3 with numpy+PIL)
set -euo pipefail
B=${1:-build}
O=${2:-/tmp/unshake_robot_eval}
PY=${PYTHON:-/usr/bin/python3}
rm -rf "$O"
"$B/bench/robot_bench" --write-sequences="$O"
for t in text_01 text_02 text_03; do
  for m in plain coded; do
    if [ $m = plain ]; then shutter="--exposure 0.026"; else shutter="--code raskar --chop 0.001"; fi
    /usr/bin/time -f "$t $m: %e s" "$B/src/unshake/exe/unshake" sequence "$O/$t/$m"/frame_*.png \
      -o "$O/$t/${m}_deblurred" --frame-interval 0.0333333 $shutter >/dev/null
  done
done
for t in text_01 text_02 text_03; do
  for v in sharp plain coded plain_deblurred coded_deblurred; do
    for f in "$O/$t/$v"/frame_*.png; do tesseract "$f" "${f%.png}" >/dev/null 2>&1; done
  done
done
"$PY" - "$O" "$B/bench/robot_bench" <<'PYEOF'
import sys, glob, os, json, subprocess, difflib
import numpy as np
from PIL import Image
out, bench = sys.argv[1], sys.argv[2]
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
variants = ['plain', 'plain_deblurred', 'coded', 'coded_deblurred', 'sharp']
total = {v: {'psnr': [], 'ocr': [], 'chars': [], 'sift': [], 'ref_words': 0} for v in variants}
print('| wall | frames | %s |' % ' | '.join(variants))
for t in ['text_01', 'text_02', 'text_03']:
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
            if k + 1 < len(frames):
                g = frames[k + 1].replace('/sharp/', f'/{v}/')
                si.append(json.loads(subprocess.check_output([bench, '--sift', f, g]))['inliers'])
        for key, vals in [('psnr', ps), ('ocr', oc), ('chars', ch), ('sift', si)]:
            total[v][key] += vals
        row[v] = (np.mean(ps), np.mean(oc) if oc else float('nan'), np.mean(ch) if ch else float('nan'), np.mean(si))
    print(f'| {t} | {len(frames)} | ' + ' | '.join('%.2f dB, OCR %.0f%% (chars %.0f%%), SIFT %.0f' % (p, 100*o, 100*c, s) for p, o, c, s in row.values()) + ' |')
print()
for v in variants:
    d = total[v]
    print('%-16s PSNR %.2f dB  OCR word match %.0f%%  char similarity %.0f%%  SIFT inliers %.0f' % (
        v, np.mean(d['psnr']), 100*np.mean(d['ocr']), 100*np.mean(d['chars']), np.mean(d['sift'])))
PYEOF
