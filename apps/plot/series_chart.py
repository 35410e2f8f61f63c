#!/usr/bin/env python3
"""Time series of one or more runs in one chart: columns of each run's series.csv against t.

    /usr/bin/python3 apps/plot/series_chart.py OUT.png RUN_DIR[=LABEL] ... --columns A,B [--logy] [--ymin Y0] [--title T] [--ylabel Y]

One colour per run; the first column solid, the others dashed (e.g. measured and exact). Rows with a
missing or non-finite value are skipped (and non-positive ones with --logy); --ymin cuts the axis (a
series that starts at 0 on a log axis).
Needs Debian's python3-matplotlib (apt-get install python3-matplotlib) and /usr/bin/python3."""
import argparse
import csv
import math
import os
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.exit("matplotlib is missing: run with /usr/bin/python3 after 'apt-get install python3-matplotlib'")


def number(v):
    try:
        x = float(v)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("runs", nargs="+", help="run folders (holding series.csv), each optionally =LABEL")
    ap.add_argument("--columns", required=True, help="comma-separated series.csv columns")
    ap.add_argument("--logy", action="store_true")
    ap.add_argument("--ymin", type=float)
    ap.add_argument("--title", default="")
    ap.add_argument("--ylabel", default="")
    a = ap.parse_args()
    cols = [c for c in a.columns.split(",") if c]
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    drawn = 0
    for q, spec in enumerate(a.runs):
        run, _, label = spec.partition("=")
        label = label or os.path.basename(os.path.normpath(run))
        with open(os.path.join(run, "series.csv")) as f:
            rows = list(csv.DictReader(f))
        for j, c in enumerate(cols):
            pts = [(number(r.get("t")), number(r.get(c))) for r in rows]
            pts = [(t, y) for t, y in pts if t is not None and y is not None and (y > 0 or not a.logy)]
            if not pts:
                continue
            ax.plot([p[0] for p in pts], [p[1] for p in pts], color=colours[q % len(colours)],
                    linestyle="-" if j == 0 else "--", linewidth=1.6 if j == 0 else 1.1, label=f"{label}: {c}")
            drawn += 1
    if not drawn:
        sys.exit("nothing to plot: no such columns")
    if a.logy:
        ax.set_yscale("log")
    if a.ymin is not None:
        ax.set_ylim(bottom=a.ymin)
    ax.set_xlabel("t")
    ax.set_ylabel(a.ylabel or ", ".join(cols))
    if a.title:
        ax.set_title(a.title, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    fig.savefig(a.out, dpi=110)
    print(a.out)


if __name__ == "__main__":
    main()
