#!/usr/bin/python3
"""Bode plots of identify's frequency responses: for each DIR/frf_<channel>_<pair>.csv, writes
DIR/bode_<channel>_<pair>.png (magnitude, phase and coherence^2 of the data; the fit).
usage: bode_plot.py DIR"""
import glob
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot(csv):
    d = np.loadtxt(csv, delimiter=",", comments="#", ndmin=2)
    w, mag, ph, coh, fmag, fph = d.T
    name = os.path.basename(csv)[4:-4]
    fig, ax = plt.subplots(3, 1, sharex=True, figsize=(7, 8))
    ax[0].semilogx(w, 20 * np.log10(mag), "o", ms=3, label="data")
    ax[0].semilogx(w, 20 * np.log10(fmag), "-", label="fit")
    ax[0].set_ylabel("magnitude [dB]")
    ax[0].legend()
    ax[0].set_title(name.replace("_", " "))
    ax[1].semilogx(w, ph, "o", ms=3)
    ax[1].semilogx(w, fph, "-")
    ax[1].set_ylabel("phase [deg]")
    ax[2].semilogx(w, coh, "o-", ms=3)
    ax[2].axhline(0.6, color="gray", ls="--", lw=1)
    ax[2].set_ylim(0, 1.05)
    ax[2].set_ylabel("coherence$^2$")
    ax[2].set_xlabel("frequency [rad/s]")
    for a in ax:
        a.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    out = os.path.join(os.path.dirname(csv), "bode_" + name + ".png")
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return out


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    files = sorted(glob.glob(os.path.join(sys.argv[1], "frf_*.csv")))
    if not files:
        print("bode_plot: no frf_*.csv in %s" % sys.argv[1], file=sys.stderr)
        return 2
    for f in files:
        print("bode_plot: wrote %s" % plot(f))
    return 0


if __name__ == "__main__":
    sys.exit(main())
