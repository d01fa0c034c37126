#!/usr/bin/env python3
"""Compares two result folders of one experiment (e.g. an unsharded run and a merged sweep):
every file must be identical apart from wall-clock timings. Skipped: run.toml (it records
how the result was made), the note line a merge adds ("Merged from N shard folders."), CSV
columns whose name ends in `time_ms`, and summary rows whose metric ends in `.time_ms`.
Exit status 0 when identical, 1 with the differences listed otherwise."""
import csv
import os
import sys


def csv_rows(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return rows
    header = rows[0]
    keep = [i for i, name in enumerate(header) if not name.endswith("time_ms")]
    out = []
    for row in rows:
        if header[:1] == ["metric"] and row and row[0].endswith(".time_ms"):
            continue
        out.append([row[i] if i < len(row) else "" for i in keep])
    return out


def note_lines(path):
    with open(path) as f:
        lines = [l for l in f.read().splitlines() if not l.startswith("Merged from ")]
    # The merge's note is its own paragraph: the blank line before it goes with it.
    while lines and not lines[-1].strip():
        lines.pop()
    return lines


def main():
    if len(sys.argv) != 3:
        print("usage: compare_results.py RESULT_A RESULT_B", file=sys.stderr)
        return 2
    a, b = sys.argv[1], sys.argv[2]
    names_a = sorted(n for n in os.listdir(a) if not n.startswith("."))
    names_b = sorted(n for n in os.listdir(b) if not n.startswith("."))
    problems = []
    if names_a != names_b:
        problems.append(f"files differ: {sorted(set(names_a) ^ set(names_b))}")
    compared = 0
    for name in sorted(set(names_a) & set(names_b)):
        pa, pb = os.path.join(a, name), os.path.join(b, name)
        if name == "run.toml" or os.path.isdir(pa):
            continue
        compared += 1
        if name.endswith(".csv"):
            ra, rb = csv_rows(pa), csv_rows(pb)
            if ra != rb:
                diff = next((i for i, (x, y) in enumerate(zip(ra, rb)) if x != y), min(len(ra), len(rb)))
                problems.append(
                    f"{name}: row {diff + 1} differs: {ra[diff] if diff < len(ra) else None} vs {rb[diff] if diff < len(rb) else None}"
                )
        elif name == "notes.md":
            if note_lines(pa) != note_lines(pb):
                problems.append("notes.md differs")
        else:
            with open(pa, "rb") as fa, open(pb, "rb") as fb:
                if fa.read() != fb.read():
                    problems.append(f"{name} differs")
    for p in problems:
        print(p)
    if problems:
        return 1
    print(f"identical apart from wall-clock timings: {compared} files of {a} and {b}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
