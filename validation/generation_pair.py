"""Paddle signals of the bichromatic twin (validation/generation_pair.yaml): the irregular flume's peak
component alone, its 1.5 fp component alone, and the two together, as piston displacement files.

    python validation/generation_pair.py        # writes validation/generation_pair/{peak,short,pair}.csv

h = 0.2 m; the peak f_p = 1/0.89697 Hz (kh = 1.2) with a = 9.88 mm and 1.5 f_p with a = 3.26 mm, the
amplitudes of the components at f_p and 1.5 f_p of validation/irregular_generation.py's JONSWAP sea
(25 components, seed 1).  X(t) = sum a_n / (H/S)(k_n h) sin(2 pi f_n t), Biesel's piston transfer
function, sampled at Tp/100 over 9 s (the motion stops there; the flume runs 8 s).  Does a short wave
lose more in SPH when a longer one passes through it?  docs/irregular.md, "Where the short components go".
"""
from pathlib import Path

import numpy as np

DEPTH, TP, END = 0.2, 0.89697, 9.0
PEAK, SHORT = (1.0 / TP, 0.00988), (1.5 / TP, 0.00326)
FOLDER = Path(__file__).resolve().parent / "generation_pair"


def displacement(t, components):
    """Piston displacement X(t) (m) of first-order components ((f Hz, a m), ...) at DEPTH."""
    from sphframe.analysis import linear

    X = np.zeros_like(t)
    for f, a in components:
        kh = float(linear.wavenumber(1.0 / f, DEPTH)) * DEPTH
        X += a / float(linear.piston_transfer(kh)) * np.sin(2.0 * np.pi * f * t)
    return X


def main():
    FOLDER.mkdir(exist_ok=True)
    t = np.arange(0.0, END + 1e-9, TP / 100)
    for name, comps in (("peak", [PEAK]), ("short", [SHORT]), ("pair", [PEAK, SHORT])):
        path = FOLDER / f"{name}.csv"
        rows = "\n".join(f"{a:.6f},{b:.9f}" for a, b in zip(t, displacement(t, comps)))
        path.write_text(f"t_s,X_m\n{rows}\n")
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
