"""softgrasp.ForceSolver on numpy arrays: hand-checked problems, the C++ benchmark's problems
(values printed by bench_force_solver --values), equilibrium and cone checks computed here in
numpy, batches against one-by-one calls, errors naming the argument, and cvxpy + Clarabel as
an independent solver when installed."""

import os
import subprocess
import threading

import numpy as np
import pytest

import softgrasp
from conftest import BUILD_DIR, need_module

# Two opposed point contacts on a sphere of radius 40 mm, pushing inward along x; the load is
# a weight of 2 N along -z. Each contact carries 1 N by friction; with mu = 0.5 the least
# largest normal force is 1 / 0.5 = 2 N, the forces (-2, 0, 1) at +x and (2, 0, 1) at -x.
R = 0.04
PTS = np.array([[R, 0, 0], [-R, 0, 0]])
DIRS = np.array([[-1.0, 0, 0], [1.0, 0, 0]])
WEIGHT = np.array([0, 0, -2.0, 0, 0, 0])


def test_two_fingers_by_hand():
    r = softgrasp.ForceSolver("linf").solve(PTS, DIRS, 0.5, WEIGHT)
    assert softgrasp.SOLVE_STATUS[r["status"]] == "optimal"
    assert r["value"] == pytest.approx(2.0, rel=1e-7)
    np.testing.assert_allclose(r["fn_N"], [2.0, 2.0], rtol=1e-7)
    np.testing.assert_allclose(r["forces_N"], [[-2, 0, 1], [2, 0, 1]], atol=1e-6)
    # l2: minimise the sum of the force norms: each (2, 0, 1) at least (friction 1 N needs
    # fn >= 2 N), so 2 sqrt(5).
    r2 = softgrasp.ForceSolver("l2").solve(PTS, DIRS, 0.5, WEIGHT)
    assert r2["value"] == pytest.approx(2 * np.sqrt(5), rel=1e-7)
    # margin: with a 4 N damage limit the weight can grow to twice itself
    ms = softgrasp.ForceSolver().max_scale(PTS, DIRS, 0.5, WEIGHT, fn_max_N=4.0)
    assert ms["scale"] == pytest.approx(2.0, rel=1e-7)


def test_infeasible_and_unnormalised():
    # one contact cannot resist a lateral load: infeasible, NaN forces
    r = softgrasp.ForceSolver().solve(PTS[:1], DIRS[:1], 0.5, [0, 1.0, 0, 0, 0, 0])
    assert softgrasp.SOLVE_STATUS[r["status"]] == "infeasible"
    assert np.isnan(r["value"]) and np.isnan(r["fn_N"]).all()
    # push directions are normalised
    r = softgrasp.ForceSolver().solve(PTS, 3 * DIRS, 0.5, WEIGHT)
    assert r["value"] == pytest.approx(2.0, rel=1e-7)


def equilibrium_residual(points, forces, torsion, dirs, wrench):
    F = forces.sum(axis=0) + wrench[:3]
    T = np.cross(points, forces).sum(axis=0) + (torsion[:, None] * dirs).sum(axis=0) + wrench[3:]
    return max(np.abs(F).max(), np.abs(T).max())


def bench_values(k, n):
    exe = os.path.join(BUILD_DIR, "bench", "bench_force_solver")
    out = subprocess.run([exe, "--values", str(k), str(n)], capture_output=True, text=True, check=True).stdout
    return np.array([float(line.split()[0]) for line in out.splitlines()])


@pytest.mark.parametrize("k", [2, 3, 5, 6])
def test_bench_problems_agree_with_cpp(k):
    n = 100
    p = softgrasp._softgrasp._bench_problems(k, n, 1000 + k)
    r = softgrasp.ForceSolver().solve(p["points_m"], p["push_dirs"], p["mu"], p["wrenches"], fn_max_N=p["fn_max_N"])
    assert (r["status"] == 0).all()
    np.testing.assert_allclose(r["value"], bench_values(k, n), rtol=1e-9)
    for i in range(n):
        dirs = p["push_dirs"][i] / np.linalg.norm(p["push_dirs"][i], axis=1, keepdims=True)
        f = r["forces_N"][i]
        assert equilibrium_residual(p["points_m"][i], f, r["torsion_Nm"][i], dirs, p["wrenches"][i]) < 1e-7
        fn = (f * dirs).sum(axis=1)
        np.testing.assert_allclose(fn, r["fn_N"][i], atol=1e-9)
        ft = np.linalg.norm(f - fn[:, None] * dirs, axis=1)
        assert (ft <= p["mu"][i] * fn + 1e-7).all()
        assert (fn <= p["fn_max_N"][i] + 1e-7).all() and (fn >= -1e-7).all()  # interior point: to tolerance
        assert r["value"][i] == pytest.approx(fn.max(), rel=1e-6)


def test_batch_axes_equal_one_by_one():
    p = softgrasp._softgrasp._bench_problems(4, 20, 7)
    fs = softgrasp.ForceSolver()
    batch = fs.solve(p["points_m"], p["push_dirs"], p["mu"], p["wrenches"], fn_max_N=p["fn_max_N"])
    for i in range(20):
        one = fs.solve(p["points_m"][i], p["push_dirs"][i], p["mu"][i], p["wrenches"][i], fn_max_N=p["fn_max_N"][i])
        assert one["value"] == batch["value"][i]
        np.testing.assert_array_equal(one["forces_N"], batch["forces_N"][i])
    # one grasp, many loads: the weight scaled 1..5 times needs 2..10 N
    loads = np.outer(np.arange(1, 6), WEIGHT)
    r = fs.solve(PTS, DIRS, [0.5, 0.5], loads)
    assert r["forces_N"].shape == (5, 2, 3)
    np.testing.assert_allclose(r["value"], 2.0 * np.arange(1, 6), rtol=1e-7)


def test_threads_share_nothing():
    p = softgrasp._softgrasp._bench_problems(5, 200, 11)
    want = softgrasp.ForceSolver().solve(p["points_m"], p["push_dirs"], p["mu"], p["wrenches"], fn_max_N=p["fn_max_N"])
    results = [None] * 4
    shared = softgrasp.ForceSolver()

    def work(j):
        results[j] = shared.solve(p["points_m"], p["push_dirs"], p["mu"], p["wrenches"], fn_max_N=p["fn_max_N"])

    threads = [threading.Thread(target=work, args=(j,)) for j in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results:
        np.testing.assert_array_equal(r["value"], want["value"])


@pytest.mark.parametrize("kwargs,field", [
    (dict(points_m=np.zeros((2, 2))), "points_m"),
    (dict(push_dirs=np.zeros((3, 3))), "push_dirs"),
    (dict(push_dirs=np.zeros((2, 3))), "push_dirs[0]"),
    (dict(mu=[-0.1, 0.5]), "mu[0]"),
    (dict(mu=np.ones(3)), "mu"),
    (dict(wrenches=np.zeros(5)), "wrenches"),
    (dict(wrenches=[0, 0, np.nan, 0, 0, 0]), "wrenches[flat 2]"),
    (dict(fn_max_N=0.0), "fn_max_N[0]"),
])
def test_bad_arrays_name_the_argument(kwargs, field):
    args = dict(points_m=PTS, push_dirs=DIRS, mu=0.5, wrenches=WEIGHT)
    args.update(kwargs)
    with pytest.raises(softgrasp.InputError) as e:
        softgrasp.ForceSolver().solve(**args)
    assert e.value.field == field
    with pytest.raises(softgrasp.InputError) as e:
        softgrasp.ForceSolver("max")
    assert e.value.field == "criterion"


def cvxpy_linf(points, dirs, mu, fn_max, w):
    cp = need_module("cvxpy")
    k = len(points)
    f = cp.Variable((k, 3))
    dirs = dirs / np.linalg.norm(dirs, axis=1, keepdims=True)
    fn = cp.sum(cp.multiply(f, dirs), axis=1)
    cons = [cp.sum(f, axis=0) + w[:3] == 0,
            sum(cp.hstack([points[i][1] * f[i, 2] - points[i][2] * f[i, 1],
                           points[i][2] * f[i, 0] - points[i][0] * f[i, 2],
                           points[i][0] * f[i, 1] - points[i][1] * f[i, 0]]) for i in range(k)) + w[3:] == 0,
            fn <= fn_max]
    for i in range(k):
        cons.append(cp.norm(f[i] - fn[i] * dirs[i]) <= mu[i] * fn[i])
    prob = cp.Problem(cp.Minimize(cp.max(fn)), cons)
    prob.solve(solver="CLARABEL")
    return prob.value


def test_agrees_with_cvxpy_clarabel():
    need_module("cvxpy")
    need_module("clarabel")
    p = softgrasp._softgrasp._bench_problems(5, 10, 1005)
    r = softgrasp.ForceSolver().solve(p["points_m"], p["push_dirs"], p["mu"], p["wrenches"], fn_max_N=p["fn_max_N"])
    for i in range(10):
        ref = cvxpy_linf(p["points_m"][i], p["push_dirs"][i], p["mu"][i], p["fn_max_N"][i], p["wrenches"][i])
        assert r["value"][i] == pytest.approx(ref, rel=1e-6)


def test_time_solves_times_the_same_problems():
    # the bench's in-process baseline: one CPU time per pass, arrays checked like solve's
    p = softgrasp._softgrasp._bench_problems(3, 10, 1003)
    args = (p["points_m"], p["push_dirs"], p["mu"], p["wrenches"], p["fn_max_N"])
    t = softgrasp._softgrasp._time_solves(*args, repeats=3)
    assert len(t) == 3 and all(x > 0 for x in t)
    with pytest.raises(softgrasp.InputError) as e:
        softgrasp._softgrasp._time_solves(*args, repeats=0)
    assert e.value.field == "repeats"
    with pytest.raises(softgrasp.InputError) as e:
        softgrasp._softgrasp._time_solves(p["points_m"], p["push_dirs"], -p["mu"], p["wrenches"], p["fn_max_N"])
    assert e.value.field == "mu[0, 0]"
