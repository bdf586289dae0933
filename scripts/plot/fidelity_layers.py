#!/usr/bin/env python3
"""Small multiples of the layer height, ours against FDS, for every case bench_fidelity ran.

  /usr/bin/python3 scripts/plot/fidelity_layers.py --dir out/fidelity --out docs/fidelity-layers.png

Reads <dir>/<case>-samples.csv (bench_fidelity writes one per case: time_s, layer_m,
fds_soot50_m, ...) and the split of each case from bench/fidelity/matrix.csv. Needs Debian's
python3-matplotlib.
"""
import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_matrix(path):
    cases = []
    with open(path, newline="") as f:
        lines = [line for line in f if line.strip() and not line.startswith("#")]
    for row in csv.DictReader(lines):
        cases.append((row["case"], row["split"]))
    return cases


def read_samples(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    t = [float(r["time_s"]) for r in rows]
    ours = [float(r["layer_m"]) for r in rows]
    fds = [float(r["fds_soot50_m"]) for r in rows]
    return t, ours, fds


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--dir", default="out/fidelity", help="bench_fidelity's --png_dir")
    parser.add_argument("--matrix", default=os.path.join(here, "..", "..", "bench", "fidelity",
                                                         "matrix.csv"))
    parser.add_argument("--out", default="docs/fidelity-layers.png")
    args = parser.parse_args()
    try:
        cases = [(c, s) for c, s in read_matrix(args.matrix)
                 if os.path.exists(os.path.join(args.dir, c + "-samples.csv"))]
    except OSError as e:
        sys.exit("fidelity_layers: %s" % e)
    if not cases:
        sys.exit("fidelity_layers: no <case>-samples.csv in %s (run bench_fidelity first)" % args.dir)
    cols = min(5, len(cases))
    rows = math.ceil(len(cases) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.0 * cols, 2.4 * rows), squeeze=False)
    for ax in axes.flat[len(cases):]:
        ax.axis("off")
    for ax, (case, split) in zip(axes.flat, cases):
        t, ours, fds = read_samples(os.path.join(args.dir, case + "-samples.csv"))
        ax.plot(t, fds, color="tab:orange", label="FDS")
        ax.plot(t, ours, color="tab:blue", label="ours")
        ax.set_ylim(0, max(ours[0], fds[0]) * 1.02)
        ax.set_title("%s (%s)" % (case, split), fontsize=9)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.supxlabel("time (s)", fontsize=8)
    fig.supylabel("layer height, soot 50 % (m)", fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print("fidelity_layers: wrote %s (%d cases)" % (args.out, len(cases)))


if __name__ == "__main__":
    main()
