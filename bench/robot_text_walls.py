#!/usr/bin/python3
"""Text walls for the robot evaluation (docs/robot.md): lines of words printed on a Kodak photo
(dark ink on a faded band of the photo, so that the background keeps its texture), one wall
per (photo, font size). The words are drawn from the GPL-3 text that Debian ships, seeded.

usage: bench/robot_text_walls.py OUT_DIR [--photos kodim05,kodim08] [--sizes 16,22,30]
Writes OUT_DIR/<photo>_<size>px.png (1000x520, enough for the six 640x480 frames at 30 px per
frame of bench/robot_eval.sh at scale 1). Needs python3-pil.
"""
import argparse
import os
import random
import re

from PIL import Image, ImageDraw, ImageFont

DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'shared', 'data')
FONT = '/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf'
TEXT = '/usr/share/common-licenses/GPL-3'


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('out')
    ap.add_argument('--photos', default='kodim05,kodim08,kodim12')
    ap.add_argument('--sizes', default='16,22,30')
    ap.add_argument('--data', default=DATA)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    words = [w for w in re.findall(r'[A-Za-z]+', open(TEXT).read()) if len(w) >= 2]
    for photo in a.photos.split(','):
        base = Image.open(os.path.join(a.data, 'kodak24', photo + '.png')).convert('RGB')
        base = base.resize((1000, 520 * base.width // 1000 if base.width > base.height else 1000))
        base = base.crop((0, 0, 1000, 520))
        for size in [int(s) for s in a.sizes.split(',')]:
            rng = random.Random(f'{photo}-{size}')
            img = base.copy()
            # Fade the photo towards light grey so that dark ink reads on it.
            img = Image.blend(img, Image.new('RGB', img.size, (225, 225, 215)), 0.7)
            draw = ImageDraw.Draw(img)
            font = ImageFont.truetype(FONT, size)
            y = size
            while y + 2 * size < img.height:
                line, x = [], 20
                while True:
                    w = rng.choice(words)
                    width = draw.textlength(w + ' ', font=font)
                    if x + width > img.width - 20:
                        break
                    line.append(w)
                    x += width
                draw.text((20, y), ' '.join(line), fill=(20, 20, 30), font=font)
                y += int(size * 1.6)
            img.save(os.path.join(a.out, f'{photo}_{size}px.png'))


if __name__ == '__main__':
    main()
