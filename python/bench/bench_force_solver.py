#!/usr/bin/env python3
"""Force solver from Python: per-call overhead and throughput against the C++ bench, and
cvxpy + Clarabel on the same problems (make bench).

The problems are the C++ bench's (host/bench/bench_force_solver.cpp: 100 seeded random
feasible linf problems per k, point contacts, damage limits), built by the same generator
(softgrasp._softgrasp._bench_problems). Columns, per solve, medians over rounds, CPU time of the
calling thread [us] (these machines are shared: wall clocks also count the other users' builds;
the solves run on the calling thread, so its CPU time is theirs too):
  cpp_us       the C++ bench binary's dedicated solver (its ded_cpu_us column, run first)
  base_us      the baseline of this run: the same C++ solve loop on the same problems inside this
               process (_softgrasp._time_solves: no Python, numpy or result arrays), timed in
               turn with the two Python columns in each round, so all three see the same load
  py_call_us   one ForceSolver.solve call per problem (arrays in, dict of arrays out)
  overhead     py_call_us - base_us: what one call from Python costs beyond the solve
  ratio        py_call_us / base_us
  py_batch_us  one call solving all 100 (n, k, 3) problems, per problem; batch_ratio its ratio
  cvxpy_us     cvxpy (a DPP-parametrised problem compiled once, its parameters set per
               problem) solved by Clarabel, per problem; skipped when not installed; x_py its
               ratio to py_call_us; max_rel_diff of the optima
Then the throughput of one grasp under many loads in one call (k = 5, 10 000 loads), median
of 7 rounds, against the in-process C++ loop on the same 10 000 problems in the same rounds.
Usage: bench_force_solver.py BUILD_DIR  (PYTHONPATH=BUILD_DIR/python). Prints; never fails.
"""

import os
import statistics
import subprocess
import sys
import time

import numpy as np

import softgrasp
from softgrasp import _softgrasp


def cpp_bench(build):
    """k -> (cpu_us, wall_us) from the C++ bench's table."""
    exe = os.path.join(build, "bench", "bench_force_solver")
    out = subprocess.run([exe], capture_output=True, text=True, check=True).stdout
    rows = {}
    for line in out.splitlines():
        f = line.split()
        if len(f) == 9 and f[0].isdigit():
            rows[int(f[0])] = (float(f[1]), float(f[2]))
    return rows


def baseline_us(p):
    """One pass of the C++ solve loop over problems p, in this process, per solve."""
    return _softgrasp._time_solves(p["points_m"], p["push_dirs"], p["mu"], p["wrenches"], p["fn_max_N"])[0]


def interleaved_us(fs, p, rounds=30):
    """(base_us, py_call_us, py_batch_us): medians over rounds, each round timing the C++ loop,
    one call per problem and one call for all, in turn."""
    n = len(p["wrenches"])
    args = [(p["points_m"][i], p["push_dirs"][i], p["mu"][i], p["wrenches"][i], 0.0, p["fn_max_N"][i]) for i in range(n)]
    base, call, batch = [], [], []
    for _ in range(rounds):
        base.append(baseline_us(p))
        t0 = time.thread_time()
        for a in args:
            fs.solve(*a)
        call.append((time.thread_time() - t0) / n * 1e6)
        t0 = time.thread_time()
        fs.solve(p["points_m"], p["push_dirs"], p["mu"], p["wrenches"], fn_max_N=p["fn_max_N"])
        batch.append((time.thread_time() - t0) / n * 1e6)
    return statistics.median(base), statistics.median(call), statistics.median(batch)


def frames(dirs):
    """Tangents completing each push direction (any orthonormal pair: the cone is round)."""
    t = np.cross(dirs, np.eye(3)[np.argmin(np.abs(dirs), axis=1)])
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    return t, np.cross(dirs, t)


def cvxpy_us(p, k, count=20):
    try:
        import cvxpy as cp
        import clarabel  # noqa: F401
    except ImportError as e:
        return None, "cvxpy/clarabel not installed (%s): tools/install-pydeps.sh" % e
    G = [cp.Parameter((6, 3)) for _ in range(k)]
    mu = cp.Parameter(k, nonneg=True)
    fmax = cp.Parameter(k, nonneg=True)
    w = cp.Parameter(6)
    x = cp.Variable((k, 3))  # (fn, ft, fo) per contact
    cons = [sum(G[i] @ x[i] for i in range(k)) + w == 0, x[:, 0] <= fmax]
    cons += [cp.norm(x[i, 1:]) <= mu[i] * x[i, 0] for i in range(k)]
    prob = cp.Problem(cp.Minimize(cp.max(x[:, 0])), cons)
    times, values = [], []
    for j in range(count):
        pts, d = p["points_m"][j], p["push_dirs"][j] / np.linalg.norm(p["push_dirs"][j], axis=1, keepdims=True)
        t, o = frames(d)
        for i in range(k):
            B = np.column_stack([d[i], t[i], o[i]])
            G[i].value = np.vstack([B, np.cross(pts[i], B.T).T])
        mu.value, fmax.value, w.value = p["mu"][j], p["fn_max_N"][j], p["wrenches"][j]
        t0 = time.thread_time()
        prob.solve(solver="CLARABEL")
        times.append((time.thread_time() - t0) * 1e6)
        values.append(prob.value)
    return statistics.median(times[1:]), np.array(values)  # the first solve compiles the problem


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else "build"
    cpp = cpp_bench(build)
    fs = softgrasp.ForceSolver("linf")
    print("softgrasp.ForceSolver from Python vs C++ (the bench binary, and the same loop in this process: the "
          "baseline) and cvxpy + Clarabel\n(linf, point contacts, damage limits; the C++ bench's 100 problems per k; "
          "per solve, medians, thread CPU time [us])")
    print("%3s %8s %8s %10s %9s %6s %11s %11s %9s %6s %12s" % (
        "k", "cpp_us", "base_us", "py_call_us", "overhead", "ratio", "py_batch_us", "batch_ratio", "cvxpy_us", "x_py",
        "max_rel_diff"))
    note = None
    overheads = []
    for k in range(2, 7):
        p = _softgrasp._bench_problems(k, 100, 1000 + k)
        base, call, batch = interleaved_us(fs, p)
        overheads.append(call - base)
        c = cpp.get(k, (float("nan"), float("nan")))[0]
        cv, vals = cvxpy_us(p, k)
        if cv is None:
            note = vals
            cvs, xs, rd = "skipped", "-", "-"
        else:
            ours = fs.solve(p["points_m"][:20], p["push_dirs"][:20], p["mu"][:20], p["wrenches"][:20],
                            fn_max_N=p["fn_max_N"][:20])["value"]
            cvs, xs = "%.1f" % cv, "%.0f" % (cv / call)
            rd = "%.1e" % np.max(np.abs(ours - vals) / np.abs(ours))
        print("%3d %8.2f %8.2f %10.2f %9.2f %6.2f %11.2f %11.3f %9s %6s %12s" % (
            k, c, base, call, call - base, call / base, batch, batch / base, cvs, xs, rd))
    if note:
        print("cvxpy column skipped:", note)
    print("per-call overhead from Python (py_call_us - base_us), k = 2..6: median %.2f us (%.2f .. %.2f)" %
          (statistics.median(overheads), min(overheads), max(overheads)))
    # one grasp, many loads per call: the learning-loop case
    p = _softgrasp._bench_problems(5, 1, 1005)
    rng = np.random.default_rng(1)
    loads = p["wrenches"][0] * rng.uniform(0.2, 1.0, size=(10000, 1))
    many = dict(points_m=p["points_m"][0], push_dirs=p["push_dirs"][0], mu=p["mu"][0], wrenches=loads,
                fn_max_N=p["fn_max_N"][0])
    t, base = [], []
    for _ in range(7):
        base.append(baseline_us(many))
        t0 = time.thread_time()
        r = fs.solve(**many)
        t.append((time.thread_time() - t0) / len(loads) * 1e6)
    per, b = statistics.median(t), statistics.median(base)
    print("throughput, k = 5, one grasp x 10000 loads per call: %.0f solves/s from Python (%.2f us per solve), "
          "the C++ loop %.0f solves/s (%.2f us): ratio %.3f; mean %.2f iterations, %d not optimal" %
          (1e6 / per, per, 1e6 / b, b, per / b, float(np.mean(r["iterations"])), int((r["status"] != 0).sum())))


if __name__ == "__main__":
    main()
