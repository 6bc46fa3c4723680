#!/usr/bin/python3
"""Bode plots of an `identify` output directory: for every <ch>_<H>_response.csv, a
<ch>_<H>_bode.png with the measured magnitude and phase (points, shaded by coherence), the fit,
and the coherence (r -> y, and r -> u for the instrument). Usage: plot_bode.py DIR"""
import csv
import glob
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]} if rows else None


def plot(path, min_coherence=0.6):
    d = read(path)
    if d is None:
        raise SystemExit(f"plot_bode: {path} is empty")
    name = os.path.basename(path)[: -len("_response.csv")]
    f = d["f_hz"]
    good = [c >= min_coherence for c in d["coherence"]]
    fig, ax = plt.subplots(3, 1, sharex=True, figsize=(7, 8))
    for a, key, fit, unit in ((ax[0], "mag_db", "fit_mag_db", "magnitude [dB]"),
                              (ax[1], "phase_deg", "fit_phase_deg", "phase [deg]")):
        a.semilogx([x for x, g in zip(f, good) if g], [y for y, g in zip(d[key], good) if g], "o",
                   ms=3, label=f"data (coherence >= {min_coherence})")
        a.semilogx([x for x, g in zip(f, good) if not g], [y for y, g in zip(d[key], good) if not g],
                   "o", ms=3, color="0.7", label="data (not fitted)")
        a.semilogx(f, d[fit], "-", label="fit")
        a.set_ylabel(unit)
        a.grid(True, which="both", alpha=0.3)
    ax[0].legend(fontsize=8)
    ax[0].set_title(name.replace("_", " "))
    ax[2].semilogx(f, d["coherence"], "-", label="r -> y")
    if not all(math.isnan(x) for x in d["input_coherence"]):
        ax[2].semilogx(f, d["input_coherence"], "--", label="r -> u")
    ax[2].axhline(min_coherence, color="0.5", lw=0.8)
    ax[2].set_ylim(0, 1.05)
    ax[2].set_ylabel("coherence")
    ax[2].set_xlabel("frequency [Hz]")
    ax[2].legend(fontsize=8)
    ax[2].grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    out = path[: -len("_response.csv")] + "_bode.png"
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return out


def main():
    if len(sys.argv) != 2:
        raise SystemExit("usage: plot_bode.py DIR")
    files = sorted(glob.glob(os.path.join(sys.argv[1], "*_response.csv")))
    if not files:
        raise SystemExit(f"plot_bode: no *_response.csv in {sys.argv[1]}")
    for p in files:
        plot(p)


if __name__ == "__main__":
    main()
