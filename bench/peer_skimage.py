#!/usr/bin/python3
"""Side-by-side comparison of `unshake deconvolve` with scikit-image's Richardson-Lucy.

Issue 3's judging protocol, rebuilt from the shared data: real photos x measured kernels,
blurred in linear light with real out-of-frame borders (the photo is blurred whole, then the
border the kernel reaches past is cut off), 0.5% Gaussian noise, 8-bit sRGB. The peer is
skimage.restoration.richardson_lucy, 30 iterations, on linear light with reflect padding.
PSNR is measured on the 8-bit sRGB outputs against the sharp crop.

Run with Debian's python (it has python3-skimage):
  /usr/bin/python3 bench/peer_skimage.py quality --unshake build-restore/src/unshake/exe/unshake
  /usr/bin/python3 bench/peer_skimage.py time --unshake build-restore/src/unshake/exe/unshake
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

try:
    import imageio.v2 as imageio
except ImportError:  # Debian 12 ships imageio 2.2x without .v2
    import imageio
import numpy as np
from scipy.signal import fftconvolve
from skimage.restoration import richardson_lucy
from skimage.transform import resize

DATA = os.environ.get("UNSHAKE_DATA", os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data"))


def to_linear(s):
    return np.where(s <= 0.04045, s / 12.92, ((s + 0.055) / 1.055) ** 2.4)


def to_srgb(x):
    x = np.clip(x, 0, 1)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1 / 2.4) - 0.055)


def read_srgb(path):
    im = imageio.imread(path)
    if im.ndim == 3 and im.shape[2] == 4:
        im = im[:, :, :3]
    return im.astype(np.float64) / (65535.0 if im.dtype == np.uint16 else 255.0)


def write8(path, srgb):
    imageio.imwrite(path, np.round(np.clip(srgb, 0, 1) * 255).astype(np.uint8))


def quant8(srgb):
    return np.round(np.clip(srgb, 0, 1) * 255) / 255


def psnr(a, b):
    return 10 * np.log10(1.0 / np.mean((a - b) ** 2))


def kernels():
    ks = []
    for i in range(1, 9):
        ks.append((f"levin{i}", np.loadtxt(f"{DATA}/levin2009/kernels/levin_k{i}_conv.csv", delimiter=",")))
    for i in (1, 2):
        ks.append((f"lai{i}", np.loadtxt(f"{DATA}/lai2016/kernels/kernel_0{i}.csv", delimiter=",")))
    # A 75 px kernel: Lai's 51 px one stretched (the judged range reaches 75 px).
    k = resize(ks[-1][1], (75, 75), order=1, anti_aliasing=False)
    ks.append(("lai2x75", np.clip(k, 0, None) / np.clip(k, 0, None).sum()))
    return [(n, k / k.sum()) for n, k in ks]


def photos(size):
    names = ["kodak24/kodim01.png", "kodak24/kodim03.png", "kodak24/kodim05.png", "kodak24/kodim08.png",
             "demo_images/coffee.png", "demo_images/astronaut.png"]
    out = []
    for n in names:
        im = read_srgb(f"{DATA}/{n}")
        if im.ndim == 2:
            im = np.stack([im] * 3, -1)
        h, w = im.shape[:2]
        s = min(size, h, w)
        y0, x0 = (h - s) // 2, (w - s) // 2
        out.append((os.path.splitext(os.path.basename(n))[0], im[y0:y0 + s, x0:x0 + s]))
    return out


def blur_case(sharp_srgb, k, sigma, rng):
    lin = to_linear(sharp_srgb)
    b = np.stack([fftconvolve(lin[:, :, c], k, "same") for c in range(3)], -1)
    r = max(k.shape) // 2 + 1
    b = b[r:-r, r:-r]
    gt = quant8(sharp_srgb[r:-r, r:-r])
    b = np.clip(b + rng.normal(0, sigma, b.shape), 0, 1)
    return gt, quant8(to_srgb(b))


def peer_rl(blurred_srgb, k, iterations=30):
    lin = to_linear(blurred_srgb)
    p = max(k.shape)
    out = np.empty_like(lin)
    for c in range(lin.shape[2]):
        padded = np.pad(lin[:, :, c], p, mode="reflect")
        out[:, :, c] = richardson_lucy(padded, k, num_iter=iterations, clip=True)[p:-p, p:-p]
    return quant8(to_srgb(out))


def run_unshake(exe, blurred_path, kernel_path, out_path, method):
    """`method` is a method name, optionally followed by extra flags: "gauss --no-boundary"."""
    cmd = [exe, "deconvolve", blurred_path, "--kernel", kernel_path, "-o", out_path]
    if method:
        parts = method.split()
        cmd += ["--method", parts[0]] + parts[1:]
    t = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t


def quality(args):
    rng = np.random.default_rng(1)
    tmp = tempfile.mkdtemp(prefix="peer_")
    rows = []
    for pname, sharp in photos(args.size)[:args.photos]:
        for kname, k in kernels():
            if args.kernels and kname not in args.kernels.split(","):
                continue
            gt, blurred = blur_case(sharp, k, 0.005, rng)
            bpath, kpath = f"{tmp}/{pname}_{kname}.png", f"{tmp}/{kname}.csv"
            write8(bpath, blurred)
            np.savetxt(kpath, k, delimiter=",", fmt="%.10g")
            row = {"photo": pname, "kernel": kname, "size": max(k.shape), "blurred": psnr(gt, blurred)}
            if not args.no_peer:
                t = time.perf_counter()
                row["skimage_rl30"] = psnr(gt, peer_rl(blurred, k))
                row["skimage_s"] = time.perf_counter() - t
            for m in args.methods.split(","):
                opath = f"{tmp}/{pname}_{kname}_{len(row)}.png"
                row[m + "_s"] = run_unshake(args.unshake, bpath, kpath, opath, m)
                row[m] = psnr(gt, read_srgb(opath))
            rows.append(row)
            print(json.dumps({k: (round(v, 3) if isinstance(v, float) else v) for k, v in row.items()}),
                  flush=True)
    keys = [k for k in rows[0] if k not in ("photo", "kernel", "size")]
    print("mean", json.dumps({k: round(float(np.mean([r[k] for r in rows])), 3) for k in keys}))
    print("outputs in", tmp)


def timing(args):
    rng = np.random.default_rng(2)
    im = read_srgb(f"{DATA}/demo_images/astronaut.png")
    im = resize(im, (1080 + 60, 1920 + 60), order=1)
    k = dict(kernels())["lai1"]
    gt, blurred = blur_case(im, k, 0.005, rng)
    blurred = blurred[:1080, :1920]
    tmp = tempfile.mkdtemp(prefix="peer_time_")
    bpath, kpath, opath = f"{tmp}/b.png", f"{tmp}/k.csv", f"{tmp}/o.png"
    write8(bpath, blurred)
    np.savetxt(kpath, k, delimiter=",", fmt="%.10g")
    gt = gt[:1080, :1920]
    write8(f"{tmp}/gt.png", gt)
    ours = min(run_unshake(args.unshake, bpath, kpath, opath, None) for _ in range(3))
    ours_psnr = psnr(gt, read_srgb(opath))
    t = time.perf_counter()
    lin = to_linear(read_srgb(bpath))
    out = np.empty_like(lin)
    p = max(k.shape)
    for c in range(3):
        out[:, :, c] = richardson_lucy(np.pad(lin[:, :, c], p, mode="reflect"), k, num_iter=30)[p:-p, p:-p]
    write8(f"{tmp}/peer.png", to_srgb(out))
    peer = time.perf_counter() - t
    # The same image's quality, so a speed change that costs PSNR shows up here too.
    print(json.dumps({"image": "1920x1080 RGB", "kernel": "lai1 31px", "unshake_default_s": round(ours, 3),
                      "skimage_rl30_s": round(peer, 3), "speedup": round(peer / ours, 1),
                      "psnr_blurred": round(psnr(gt, blurred), 2), "psnr_unshake": round(ours_psnr, 2),
                      "psnr_skimage": round(psnr(gt, read_srgb(f"{tmp}/peer.png")), 2), "dir": tmp}))


def main():
    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers(dest="cmd", required=True)
    q = sub.add_parser("quality")
    q.add_argument("--unshake", required=True)
    q.add_argument("--methods", default="auto")
    q.add_argument("--kernels", default="")
    q.add_argument("--size", type=int, default=400)
    q.add_argument("--photos", type=int, default=6)
    q.add_argument("--no-peer", action="store_true")
    t = sub.add_parser("time")
    t.add_argument("--unshake", required=True)
    args = ap.parse_args()
    quality(args) if args.cmd == "quality" else timing(args)


if __name__ == "__main__":
    sys.exit(main())
