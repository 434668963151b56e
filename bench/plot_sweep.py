#!/usr/bin/python3
"""Draws the sweep of bench/guide_experiments (Γ' reached against Γ* asked
for, one panel per grammar value) as a PNG.

    bench/plot_sweep.py SWEEP.csv OUT.png [TITLE]
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    rows = list(csv.DictReader(open(sys.argv[1])))
    values = sorted({r["value"] for r in rows})
    if not rows:
        sys.exit(f"{sys.argv[1]}: no rows")
    fig, axes = plt.subplots(1, len(values), figsize=(5.5 * len(values), 5), squeeze=False)
    for ax, value in zip(axes[0], values):
        pts = [(float(r["target"]), float(r["reached"]), float(r["phi"])) for r in rows if r["value"] == value]
        pts.sort()
        t = [p[0] for p in pts]
        g = [p[1] for p in pts]
        lo, hi = min(t + g), max(t + g)
        ax.plot([lo, hi], [lo, hi], color="0.7", linestyle="--", label="Γ' = Γ*")
        ax.plot(t, g, marker="o", label="Γ' reached")
        for x, y, phi in pts:
            ax.annotate(f"Φ {phi:.2f}", (x, y), textcoords="offset points", xytext=(4, -12), fontsize=7)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(f"target {value} (Γ*)")
        ax.set_ylabel(f"{value} reached (Γ')")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    if len(sys.argv) > 3:
        fig.suptitle(sys.argv[3])
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)
    print(f"wrote {sys.argv[2]}")


if __name__ == "__main__":
    main()
