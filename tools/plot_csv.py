#!/usr/bin/python3
"""plot_csv.py: draw columns of a CSV file as stacked panels into one PNG, SVG or PDF.

Used by every softgrasp tool that draws (softgrasp sim, fit, log2csv) through
host/softgrasp/io/plot.hpp, and usable by hand:

  /usr/bin/python3 tools/plot_csv.py DATA.csv -o OUT.png --x t_s \
      --panel 'Object centre|position (m)|object_?_m' \
      --panel 'Fit|force (N)|model_force_N|force_N'

Each --panel is TITLE|YLABEL|LINES[|POINTS]: LINES and POINTS are comma-separated fnmatch
patterns of header names, drawn as lines and as markers. The CSV has one header row; cells are
numbers (empty or non-numeric cells are skipped). Each --mask PATTERNS=COLUMN:BIT leaves out the
cells of the columns matching PATTERNS (comma-separated) in the rows where bit BIT of COLUMN is
0 (a gap in the line): a value marked as not received is not drawn as a value. Exit 2 with a message naming the file, panel
or column on bad input. The format follows OUT's extension (.png, .svg, .pdf; another
extension is refused before anything is drawn); the file is written through a temporary file
and a rename.
Needs Debian's python3-matplotlib (run it with /usr/bin/python3; `make deps` installs it).
"""
import argparse
import csv
import fnmatch
import math
import os
import sys


FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf"}


def fail(msg):
    sys.stderr.write("plot_csv: " + msg + "\n")
    sys.exit(2)


def read_csv(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        fail("cannot read '%s': %s" % (path, e.strerror))
    if not rows or not rows[0]:
        fail("'%s' is empty (expected a header row)" % path)
    header = [h.strip() for h in rows[0]]
    cols = {h: [] for h in header}
    for r in rows[1:]:
        for h, cell in zip(header, r):
            try:
                cols[h].append(float(cell))
            except ValueError:
                cols[h].append(math.nan)
        for h in header[len(r):]:
            cols[h].append(math.nan)
    return header, cols


def match(header, patterns, where):
    names = []
    for p in patterns:
        hits = [h for h in header if fnmatch.fnmatchcase(h, p)]
        if not hits:
            fail("%s: no column matches '%s' (columns: %s)" % (where, p, ", ".join(header)))
        names += [h for h in hits if h not in names]
    return names


def apply_mask(header, cols, spec, where):
    lhs, sep, rhs = spec.partition("=")
    column, sep2, bit = rhs.partition(":")
    if not sep or not sep2 or not lhs:
        fail("%s: expected PATTERNS=COLUMN:BIT" % where)
    try:
        bit = int(bit)
    except ValueError:
        bit = -1
    if not 0 <= bit <= 31:
        fail("%s: BIT must be an integer 0..31" % where)
    if column not in cols:
        fail("%s: no mask column '%s' (columns: %s)" % (where, column, ", ".join(header)))
    names = match(header, [p for p in lhs.split(",") if p], where)
    for r, m in enumerate(cols[column]):
        if math.isnan(m) or not (int(m) >> bit) & 1:
            for n in names:
                cols[n][r] = math.nan


def main():
    ap = argparse.ArgumentParser(description="Draw CSV columns as stacked panels into a PNG, SVG or PDF.")
    ap.add_argument("csv")
    ap.add_argument("-o", "--out", required=True, help="file to write: .png, .svg or .pdf (the format follows the extension)")
    ap.add_argument("--x", default="t_s", help="column of the horizontal axis (default t_s)")
    ap.add_argument("--xlabel", default=None)
    ap.add_argument("--title", default="")
    ap.add_argument("--panel", action="append", default=[], help="TITLE|YLABEL|LINES[|POINTS]")
    ap.add_argument("--mask", action="append", default=[], help="PATTERNS=COLUMN:BIT: gaps where bit BIT of COLUMN is 0")
    a = ap.parse_args()
    if not a.panel:
        fail("give at least one --panel TITLE|YLABEL|LINES[|POINTS]")
    fmt = FORMATS.get(os.path.splitext(a.out)[1].lower())
    if fmt is None:
        fail("-o '%s': the extension must be one of %s (it chooses the format)" % (a.out, ", ".join(sorted(FORMATS))))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        fail("python3-matplotlib is not installed for /usr/bin/python3 (run `make deps`)")

    header, cols = read_csv(a.csv)
    if a.x not in cols:
        fail("'%s' has no column '%s' for the horizontal axis (columns: %s)" % (a.csv, a.x, ", ".join(header)))
    x = cols[a.x]
    for i, spec in enumerate(a.mask):
        apply_mask(header, cols, spec, "--mask %d '%s'" % (i + 1, spec))
    panels = []
    for i, spec in enumerate(a.panel):
        parts = spec.split("|")
        if len(parts) not in (3, 4):
            fail("--panel %d '%s': expected TITLE|YLABEL|LINES[|POINTS]" % (i + 1, spec))
        where = "--panel %d '%s'" % (i + 1, parts[0])
        lines = match(header, [p for p in parts[2].split(",") if p], where) if parts[2] else []
        points = match(header, [p for p in parts[3].split(",") if p], where) if len(parts) == 4 and parts[3] else []
        if not lines and not points:
            fail("%s: names no columns" % where)
        panels.append((parts[0], parts[1], lines, points))

    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.6 * len(panels)), sharex=True, squeeze=False)
    for ax, (title, ylabel, lines, points) in zip(axes[:, 0], panels):
        for name in points:
            ax.plot(x, cols[name], ".", markersize=3, label=name)
        for name in lines:
            ax.plot(x, cols[name], "-", linewidth=1.2, label=name)
        ax.set_title(title, fontsize=10)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        if len(lines) + len(points) > 1:
            ax.legend(fontsize=7, loc="best")
    axes[-1, 0].set_xlabel(a.xlabel or a.x)
    if a.title:
        fig.suptitle(a.title)
    fig.tight_layout()
    tmp = a.out + ".tmp"
    try:
        fig.savefig(tmp, dpi=110, format=fmt)
        os.replace(tmp, a.out)
    except OSError as e:
        if os.path.exists(tmp):
            os.remove(tmp)
        fail("cannot write '%s': %s" % (a.out, e.strerror))


if __name__ == "__main__":
    main()
