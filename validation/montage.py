"""Tile rendered frames (PNG files from `sphframe render`) into one figure, in the given order.

    python validation/montage.py OUT.png FRAME.png [FRAME.png ...] [--columns 2]
"""
from __future__ import annotations

import argparse
import math


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("frames", nargs="+")
    ap.add_argument("--columns", type=int, default=2)
    ap.add_argument("--width", type=float, default=12.0, help="figure width (inches)")
    args = ap.parse_args()

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt

    images = [mpimg.imread(f) for f in args.frames]
    cols = min(args.columns, len(images))
    rows = math.ceil(len(images) / cols)
    h, w = images[0].shape[:2]
    fig, axes = plt.subplots(rows, cols, figsize=(args.width, args.width * rows * h / (cols * w)), squeeze=False)
    for ax in axes.flat:
        ax.axis("off")
    for ax, im in zip(axes.flat, images):
        ax.imshow(im)
    fig.subplots_adjust(left=0, right=1, top=1, bottom=0, wspace=0.01, hspace=0.01)
    fig.savefig(args.out, dpi=100)
    print(f"written {args.out} ({len(images)} frames)")


if __name__ == "__main__":
    main()
