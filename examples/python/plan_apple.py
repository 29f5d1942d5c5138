#!/usr/bin/env python3
"""Plan a three-finger grasp of an apple from Python, check it, and plot the contact forces.

Notebook-style: each step is a cell. Run it from the repository root after `make build`:
    PYTHONPATH=build/python /usr/bin/python3 examples/python/plan_apple.py [--out apple_forces.png]
(or after `pip install ./python`, without PYTHONPATH).
"""

import argparse
import os

import numpy as np

import softgrasp

here = os.path.dirname(os.path.abspath(__file__))
parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--out", default="apple_forces.png", help="figure file (.png, .svg or .pdf)")
parser.add_argument("--starts", type=int, default=2, help="local optimisations of the planner")
args = parser.parse_args()

# %% 1. The planning document: the same keys as examples/apple_plan.yaml, as a dict.
doc = {
    "object": {"preset": "apple"},
    "fingertip": {"preset": "dragon_skin_30"},
    "k": 3,
    "model": "point",
    "criterion": "linf",
    "loads": [{"family": "gravity", "directions": 26},
              {"family": "acceleration", "label": "shake", "linear_m_s2": 3.0, "directions": 26, "with_gravity": True}],
    "constraints": {"min_distance_m": 0.025,
                    "exclusions": [{"label": "stem", "axis": [0, 0, 1], "half_angle_rad": 0.35}]},
}

# %% 2. Plan (softgrasp plan --json), then re-check the plan (softgrasp eval --json).
plan = softgrasp.plan(doc, method="continuous", starts=args.starts)
assert plan["found"], "no grasp found"
ev = softgrasp.eval(plan)
print("worst-case largest normal force: %.3f N over %d loads" % (ev["quality"], len(ev["loads"])))

# %% 3. The same forces from the fast path: ForceSolver on numpy arrays, every load at once.
points = np.array([c["point_m"] for c in ev["contacts"]])
push = np.array([c["push_dir"] for c in ev["contacts"]])
mu = np.array([c["mu"] for c in ev["contacts"]])
fn_max = np.array([np.inf if c["normal_force_limit_N"] is None else c["normal_force_limit_N"] for c in ev["contacts"]])
wrenches = np.array([load["wrench"] for load in ev["loads"]])
res = softgrasp.ForceSolver("linf").solve(points, push, mu, wrenches, fn_max_N=fn_max)
print("ForceSolver: %d loads, largest normal force %.3f N (eval: %.3f N)" % (len(wrenches), np.nanmax(res["value"]), ev["quality"]))

# %% 4. Plot: the normal force of each contact under each load, and the surface with the contacts.
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

surface = softgrasp.Surface.from_object(doc["object"])
fig = plt.figure(figsize=(11, 4.5))
ax = fig.add_subplot(1, 2, 1)
for i in range(len(points)):
    ax.plot(res["fn_N"][:, i], marker="o", ms=3, label="contact %d" % i)
ax.set_xlabel("load case")
ax.set_ylabel("normal force (N)")
ax.set_title("contact normal forces, %d loads" % len(wrenches))
ax.legend()
ax3 = fig.add_subplot(1, 2, 2, projection="3d")
v, t = surface.triangles()
ax3.plot_trisurf(v[:, 0], v[:, 1], v[:, 2], triangles=t, color="#d33", alpha=0.25, linewidth=0)
worst = int(np.nanargmax(res["value"]))
f = res["forces_N"][worst]
ax3.scatter(points[:, 0], points[:, 1], points[:, 2], color="k")
ax3.quiver(points[:, 0], points[:, 1], points[:, 2], f[:, 0], f[:, 1], f[:, 2], length=0.004, color="b")
ax3.set_title("contacts and forces, worst load (%s)" % ev["loads"][worst].get("label", worst))
fig.tight_layout()
fig.savefig(args.out)
print("written", args.out)
