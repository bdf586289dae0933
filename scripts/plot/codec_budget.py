#!/usr/bin/env python3
"""Quality against bandwidth budget: the full setting fitted to each budget by the frame hub.

  build/bench/codec/bench_codec --budget_only --budget_csv out/codec-budget.csv
  /usr/bin/python3 scripts/plot/codec_budget.py --csv out/codec-budget.csv --out docs/codec-budget.png

Reads bench_codec's --budget_csv rows (scenario, budget_kbit_s, kbit_s, density_error_mean_rel,
particles_sent, position_error_cm, ...; budget 0 is the full setting as asked) and draws three
panels against the budget (log scale): the measured rate with the budget itself as a dashed
line, the mean density error (over the densest cell, level of detail included), and the
particles sent per frame with their largest position error as labels. One line per scenario;
the full setting is a separate marker at the right. Needs Debian's python3-matplotlib.
"""
import argparse
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def by_scenario(rows):
    out = {}
    for r in rows:
        out.setdefault(r["scenario"], []).append(r)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--csv", required=True, help="bench_codec --budget_csv output")
    parser.add_argument("--out", required=True, help="PNG to write")
    args = parser.parse_args()
    groups = by_scenario(read_rows(args.csv))
    if not groups:
        sys.exit(f"{args.csv}: no rows")

    fig, (rate, dens, parts) = plt.subplots(1, 3, figsize=(15, 4.6))
    budgets = sorted({int(r["budget_kbit_s"]) for g in groups.values() for r in g} - {0})
    full_x = budgets[-1] * 2.0  # where the "full" points go
    for name, rows in sorted(groups.items()):
        fitted = sorted((r for r in rows if int(r["budget_kbit_s"]) > 0),
                        key=lambda r: int(r["budget_kbit_s"]))
        full = [r for r in rows if int(r["budget_kbit_s"]) == 0]
        x = [int(r["budget_kbit_s"]) for r in fitted]
        line = rate.plot(x, [float(r["kbit_s"]) for r in fitted], "o-", label=name)[0]
        color = line.get_color()
        dens.plot(x, [float(r["density_error_mean_rel"]) for r in fitted], "o-", color=color,
                  label=name)
        parts.plot(x, [float(r["particles_sent"]) for r in fitted], "o-", color=color, label=name)
        for r in fitted:
            parts.annotate(f'{float(r["position_error_cm"]):.2f} cm',
                           (int(r["budget_kbit_s"]), float(r["particles_sent"])),
                           textcoords="offset points", xytext=(4, 4), fontsize=7, color=color)
        for r in full:
            rate.plot([full_x], [float(r["kbit_s"])], "s", color=color)
            dens.plot([full_x], [float(r["density_error_mean_rel"])], "s", color=color)
            parts.plot([full_x], [float(r["particles_sent"])], "s", color=color)
    rate.plot(budgets, budgets, "--", color="red", label="budget")
    for ax, title, ylabel in (
            (rate, "measured rate", "kbit/s (encoded bytes at 10 Hz)"),
            (dens, "density error", "mean |decoded - true| / densest cell"),
            (parts, "particles", "particles sent per frame (labels: max position error)")):
        ax.set_xscale("log")
        ax.set_xticks(budgets + [full_x])
        ax.set_xticklabels([str(b) for b in budgets] + ["full"])
        ax.set_xlabel("budget, kbit/s (squares: the full setting, no budget)")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
    rate.set_yscale("log")
    rate.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)


if __name__ == "__main__":
    main()
