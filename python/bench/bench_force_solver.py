#!/usr/bin/env python3
"""Force solver from Python: per-call overhead and throughput against the C++ bench, and
cvxpy + Clarabel on the same problems (make bench).

The problems are the C++ bench's (host/bench/bench_force_solver.cpp: 100 seeded random
feasible linf problems per k, point contacts, damage limits), built by the same generator
(softgrasp._softgrasp._bench_problems). Columns, medians over repeats, CPU time of the calling
thread [us] (these machines are shared: wall clocks also count the other users' builds; the
solves run on the calling thread, so its CPU time is theirs too):
  cpp_us      the C++ bench's dedicated solver per solve (its ded_cpu_us column, run here)
  py_call_us  one ForceSolver.solve call per problem (arrays in, dict of arrays out)
  overhead    py_call_us - cpp_us: what crossing into Python costs per call
  py_batch_us per problem when one call solves all 100 (n, k, 3) problems
  cvxpy_us    cvxpy (a DPP-parametrised problem compiled once, its parameters set per
              problem) solved by Clarabel, per problem; skipped when not installed
Then the throughput of one grasp under many loads in one call (k = 5, 10 000 loads).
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


def per_call_us(fs, p, repeats=30):
    n = len(p["wrenches"])
    args = [(p["points_m"][i], p["push_dirs"][i], p["mu"][i], p["wrenches"][i], 0.0, p["fn_max_N"][i]) for i in range(n)]
    times = []
    for _ in range(repeats):
        t0 = time.thread_time()
        for a in args:
            fs.solve(*a)
        times.append((time.thread_time() - t0) / n * 1e6)
    return statistics.median(times)


def batch_us(fs, p, repeats=30):
    n = len(p["wrenches"])
    times = []
    for _ in range(repeats):
        t0 = time.thread_time()
        fs.solve(p["points_m"], p["push_dirs"], p["mu"], p["wrenches"], fn_max_N=p["fn_max_N"])
        times.append((time.thread_time() - t0) / n * 1e6)
    return statistics.median(times)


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
    print("softgrasp.ForceSolver from Python vs the C++ bench and cvxpy + Clarabel "
          "(linf, point contacts, damage limits; the C++ bench's 100 problems per k; medians, thread CPU time)")
    print("%3s %9s %11s %9s %7s %12s %10s %8s %12s" % ("k", "cpp_us", "py_call_us", "overhead", "ratio", "py_batch_us",
                                                       "cvxpy_us", "x_py", "max_rel_diff"))
    note = None
    for k in range(2, 7):
        p = _softgrasp._bench_problems(k, 100, 1000 + k)
        call, batch = per_call_us(fs, p), batch_us(fs, p)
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
        print("%3d %9.2f %11.2f %9.2f %7.2f %12.2f %10s %8s %12s" % (k, c, call, call - c, call / c, batch, cvs, xs, rd))
    if note:
        print("cvxpy column skipped:", note)
    # one grasp, many loads per call: the learning-loop case
    p = _softgrasp._bench_problems(5, 1, 1005)
    rng = np.random.default_rng(1)
    loads = p["wrenches"][0] * rng.uniform(0.2, 1.0, size=(10000, 1))
    t = []
    for _ in range(5):
        t0 = time.thread_time()
        r = fs.solve(p["points_m"][0], p["push_dirs"][0], p["mu"][0], loads, fn_max_N=p["fn_max_N"][0])
        t.append(time.thread_time() - t0)
    dt = statistics.median(t)
    print("\nthroughput, k = 5, one grasp x 10000 loads per call: %.0f solves/s (%.2f us per solve, %d not optimal)" %
          (len(loads) / dt, dt / len(loads) * 1e6, int((r["status"] != 0).sum())))


if __name__ == "__main__":
    main()
