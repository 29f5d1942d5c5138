#!/usr/bin/python3
"""plot_sim_convergence.py - the simulator's convergence figure (README "softgrasp sim", issue 22).

    /usr/bin/python3 tools/plot_sim_convergence.py [--bench build/bench/bench_sim_accuracy]
        [--scenario examples/sim_proposal_llr.yaml] [--runs 5] [--out docs/sim_convergence.png]

Runs bench_sim_accuracy on the proposal scenario and plots, per tolerance, the end-point error
against the converged reference (log scale) over the integrator's real-time factor (the cost),
each point labelled with its tolerance, with the line error = tolerance and the bench's baseline
(fixed RK4 at 1.6 ms, measured in the same run) for comparison. The
bench's table is also written beside the PNG (same name, .txt) so the figure's numbers can be
read back.
"""
import argparse
import os
import re
import subprocess
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bench", default="build/bench/bench_sim_accuracy")
    ap.add_argument("--scenario", default="examples/sim_proposal_llr.yaml")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--out", default="docs/sim_convergence.png")
    a = ap.parse_args()
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.exit("plot_sim_convergence.py: needs python3-matplotlib (make deps) under /usr/bin/python3")
    text = subprocess.run([a.bench, a.scenario, str(a.runs)], check=True, capture_output=True, text=True).stdout
    rows = []
    for line in text.splitlines():
        m = re.match(r"\s+([0-9.e+-]+)\s+([0-9.e+-]+)\s+(\d+)\s+(\d+)\s+(\d+)\s+([0-9.]+)x", line)
        if m:
            rows.append((float(m.group(1)), float(m.group(2)), int(m.group(3)), float(m.group(6))))
    base = re.search(r"baseline: fixed RK4 at ([0-9.e+-]+) ms: error ([0-9.e+-]+) m, (\d+) steps, ([0-9.]+)x", text)
    if len(rows) < 3:
        sys.exit("plot_sim_convergence.py: fewer than 3 rows in the bench's output:\n" + text)
    os.makedirs(os.path.dirname(a.out) or ".", exist_ok=True)
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ax.loglog([r[3] for r in rows], [r[1] for r in rows], "o-", label="Dormand-Prince 5(4), tolerance_m")
    for tol, err, steps, rtf in rows:
        ax.annotate("%.0e m\n%d steps" % (tol, steps), (rtf, err), textcoords="offset points", xytext=(6, 4), fontsize=8)
    ax.loglog([r[3] for r in rows], [r[0] for r in rows], ":", color="grey", label="error = tolerance")
    if base:
        ax.loglog([float(base.group(4))], [float(base.group(2))], "s", color="tab:red",
                  label="baseline: fixed RK4, %s ms (%s steps)" % (base.group(1), base.group(3)))
    ax.set_xlabel("real-time factor of the integrator (CPU, median of %d runs)" % a.runs)
    ax.set_ylabel("end-point error against the reference (m)")
    ax.set_title("softgrasp sim, proposal scenario (5 s): error vs cost")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    with open(os.path.splitext(a.out)[0] + ".txt", "w") as f:
        f.write(text)
    print("written %s (%d tolerances)" % (a.out, len(rows)))


if __name__ == "__main__":
    main()
