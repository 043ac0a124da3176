#!/usr/bin/python3
"""Compare the self-stable speed bands of several presets and plot them to a PNG.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/plot_bands.py --out bands.png

Top: the largest real part of the eigenvalues against speed (the bicycle is self-stable where it
is below zero), from bikestab.sweep. Bottom: each preset's exact stable intervals, weave and
capsize speeds, from bikestab.band (Routh-Hurwitz, no grid).
"""

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import bikestab  # noqa: E402

DEFAULT_PRESETS = ["benchmark", "browser", "crescendo", "stratos", "yellow", "yellowrev"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="bands.png", help="the PNG to write (default: bands.png)")
    ap.add_argument("--presets", default=",".join(DEFAULT_PRESETS), help="comma-separated preset names")
    ap.add_argument("--vmax", type=float, default=10.0, help="highest speed shown [m/s]")
    args = ap.parse_args()
    names = args.presets.split(",")
    speeds = np.linspace(0.0, args.vmax, 1001)

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 7.5), sharex=True,
                                      gridspec_kw={"height_ratios": [3, 2]})
    for row, name in enumerate(names):
        s = bikestab.sweep(name, speeds)
        max_re = np.nanmax(s["eigenvalues"].real, axis=1)
        (line,) = top.plot(s["speeds"], max_re, label=name)
        colour = line.get_color()

        b = bikestab.band(name)
        for lo, hi in b["stable_intervals"]:
            hi = args.vmax if hi is None else min(hi, args.vmax)
            if lo < hi:
                bottom.barh(row, hi - lo, left=lo, height=0.6, color=colour, alpha=0.7)
        for key, marker in (("weave_speed", "|"), ("capsize_speed", "x")):
            v = b[key]
            if v is not None and v <= args.vmax:
                bottom.plot([v], [row], marker, color="black", markersize=12)
        print(f"{name:12s} {b['description']}")

    top.axhline(0.0, color="black", linewidth=0.8)
    top.set_ylim(-1.5, 6)
    top.set_ylabel("largest Re(eigenvalue) [1/s]")
    top.set_title("Self-stability of bikestab's presets (stable where the curve is below 0)")
    top.legend(loc="upper right", fontsize="small")
    top.grid(True, alpha=0.3)
    bottom.set_yticks(range(len(names)), names)
    bottom.invert_yaxis()
    bottom.set_xlim(0, args.vmax)
    bottom.set_xlabel("forward speed v [m/s]")
    bottom.set_title("exact stable intervals (bars), weave speed |, capsize speed x", fontsize="medium")
    bottom.grid(True, axis="x", alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
