#!/usr/bin/env python3
"""Turns bench_fidelity's --csv output into the README's results table (Markdown).

  python3 scripts/fidelity_table.py out/fidelity/matrix.csv            # print the table
  python3 scripts/fidelity_table.py out/fidelity/matrix.csv --update README.md

--update replaces the text between the lines '<!-- fidelity-table:begin -->' and
'<!-- fidelity-table:end -->' of the file, so the README's figures always come from a run.
"""
import argparse
import csv
import sys

# bench_fidelity's metrics, in the order of its scores, with the README's column names.
COLUMNS = [
    ("layer height RMSE", "layer RMSE (% H)"),
    ("at loc1", "vis. < 10 m, loc1"),
    ("at loc2", "vis. < 10 m, loc2"),
    ("soot at 1.8 m", "soot at 1.8 m, end"),
    ("upper layer rise", "upper-layer rise"),
    ("temperature inversion", "inversion (cells)"),
    ("speed", "speed (x real time)"),
    ("particle-steps per wall s", "M particle-steps/s"),
]


def cell(row):
    """One score as the table shows it: the error in % (the speed as is), and a mark if failed."""
    metric = row["metric"]
    if metric.startswith("throughput"):
        return "%.1f" % float(row["ours"])  # reported, no target
    error = float(row["error"])
    if metric.startswith("speed") or metric.startswith("temperature inversion"):
        text = "%.0f" % error
    else:
        text = "%.0f %%" % (100.0 * error) if not metric.startswith("layer") else "%.1f" % (100.0 * error)
    return text if row["pass"] == "1" else "**%s** ✗" % text


def table(rows):
    cases = []
    by_case = {}
    for row in rows:
        key = (row["case"], row["split"])
        if key not in by_case:
            cases.append(key)
            by_case[key] = {}
        for prefix, _ in COLUMNS:
            if prefix in row["metric"]:
                by_case[key][prefix] = row
    lines = ["| case | split | " + " | ".join(name for _, name in COLUMNS) + " |",
             "|---|---|" + "---:|" * len(COLUMNS)]
    for name, split in sorted(cases, key=lambda c: (c[1] != "train", c[0])):
        scores = by_case[(name, split)]
        lines.append("| %s | %s | %s |" % (name, split, " | ".join(
            cell(scores[p]) if p in scores else "-" for p, _ in COLUMNS)))
    for split in ("train", "test"):
        chosen = [r for r in rows if r["split"] == split
                  and not r["metric"].startswith(("speed", "temperature inversion", "throughput"))]
        passed = sum(r["pass"] == "1" for r in chosen)
        n_cases = len({r["case"] for r in chosen})
        lines.append("")
        lines.append("%s: %d cases, %d of %d accuracy scores pass." % (split, n_cases, passed, len(chosen)))
    seeds = {r["seeds"] for r in rows}
    lines.append("")
    lines.append("Errors against FDS (nfpa92-*: the NFPA 92 correlation); targets: layer 10 %% of H, "
                 "visibility 15 %%, soot 25 %%, rise 20 %%, inversion 1 cell, speed on one thread "
                 "at 0.25 m cells 100x up to 100 m3 and 20x beyond (docs/physics.md); medians "
                 "over %s seeds; ✗ fails." % "/".join(sorted(seeds)))
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("csv", help="bench_fidelity --csv output")
    parser.add_argument("--update", metavar="FILE", help="replace the table between the markers")
    args = parser.parse_args()
    try:
        with open(args.csv, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit("fidelity_table: %s" % e)
    if not rows:
        sys.exit("fidelity_table: %s: no scores" % args.csv)
    text = table(rows)
    if not args.update:
        print(text)
        return
    begin, end = "<!-- fidelity-table:begin -->", "<!-- fidelity-table:end -->"
    with open(args.update) as f:
        doc = f.read()
    if begin not in doc or end not in doc:
        sys.exit("fidelity_table: %s has no %s ... %s markers" % (args.update, begin, end))
    head, rest = doc.split(begin, 1)
    _, tail = rest.split(end, 1)
    with open(args.update, "w") as f:
        f.write(head + begin + "\n" + text + "\n" + end + tail)


if __name__ == "__main__":
    main()
