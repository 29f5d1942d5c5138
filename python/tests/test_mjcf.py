"""softgrasp export mjcf: the plan of examples/apple_plan.yaml in MuJoCo (PyPI `mujoco`) holds
the apple under gravity for 1 s (settled within 1 mm, no creep); with the friction cut the same
model drops it (so the check
can fail); masses, inertia, friction and the Hertz-derived contact softness are the plan's,
the last recomputed here from Hertz's law (dP/d delta = 1.5 P / delta)."""

import json
import math

import numpy as np
import pytest

import softgrasp
from conftest import example, need_module, run_cli


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    d = tmp_path_factory.mktemp("mjcf")
    plan = softgrasp.plan(example("apple_plan.yaml"), starts=1)
    assert plan["found"]
    (d / "plan.json").write_text(json.dumps(plan))
    run_cli("export", "mjcf", d / "plan.json", "--out", d / "apple.xml")
    return plan, d / "apple.xml"


def simulate(mujoco, model, seconds=1.0):
    """(data, displacement [m], rotation [rad], height change [m], displacement at half time)."""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    p0 = data.qpos[:3].copy()
    q0 = data.qpos[3:7].copy()
    steps = int(round(seconds / model.opt.timestep))
    for i in range(steps):
        mujoco.mj_step(model, data)
        if i == steps // 2:
            half = np.linalg.norm(data.qpos[:3] - p0)
    dq = abs(float(np.dot(q0, data.qpos[3:7])))
    return data, np.linalg.norm(data.qpos[:3] - p0), 2 * math.acos(min(1.0, dq)), data.qpos[2] - p0[2], half


def test_the_plan_holds_the_apple_for_one_second(exported):
    mujoco = need_module("mujoco")
    plan, xml = exported
    model = mujoco.MjModel.from_xml_path(str(xml))
    k = len(plan["contacts"])
    assert model.nbody == 2 + k and model.npair == k
    data, moved_m, turned_rad, dz_m, half_m = simulate(mujoco, model)
    # it settles onto the contacts' compliance (< 1 mm) and then stays: no creep in the second half
    assert moved_m < 0.001, "the apple moved %.2f mm in 1 s" % (moved_m * 1e3)
    assert abs(moved_m - half_m) < 5e-5, "still moving: %.3f mm at 0.5 s, %.3f mm at 1 s" % (half_m * 1e3, moved_m * 1e3)
    assert turned_rad < 0.02
    assert data.ncon >= k  # every fingertip still touches it
    # the negative control: friction cut to a tenth, the same model drops the apple
    model.pair_friction[:, :2] *= 0.1
    _, _, _, dz_m, _ = simulate(mujoco, model)
    assert dz_m < -0.02, "with a tenth of the friction the apple fell only %.1f mm" % (-dz_m * 1e3)


def test_numbers_come_from_the_plan(exported):
    mujoco = need_module("mujoco")
    plan, xml = exported
    model = mujoco.MjModel.from_xml_path(str(xml))
    obj = plan["input"]["object"]
    m_obj = obj["mass_kg"]
    assert model.body_mass[1] == pytest.approx(m_obj, rel=1e-12)
    # the apple preset's superquadric: inertia of a uniform ellipsoid, m (b^2 + c^2) / 5, ...
    a, b, c = obj["superquadric"]["semi_axes_m"]
    if obj["superquadric"]["exponents"] == [1.0, 1.0]:
        want = sorted([m_obj * (b * b + c * c) / 5, m_obj * (a * a + c * c) / 5, m_obj * (a * a + b * b) / 5])
        np.testing.assert_allclose(sorted(model.body_inertia[1]), want, rtol=1e-6)
    m_tip = model.body_mass[2]
    m_red = m_obj * m_tip / (m_obj + m_tip)
    for i, c in enumerate(plan["contacts"]):
        assert model.pair_friction[i, 0] == pytest.approx(c["mu"], rel=1e-12)
        P0, delta0 = c["planned_normal_force_N"], c["penetration_setpoint_m"]
        kn = 1.5 * P0 / delta0  # Hertz: P = K delta^1.5
        assert model.pair_solref[i, 0] == pytest.approx(math.sqrt(m_red / kn) / 0.95, rel=1e-4)
        assert model.pair_solimp[i, 2] == pytest.approx(delta0, rel=1e-4)
        assert model.pair_dim[i] == (4 if c["model"] == "soft" else 3)
        assert model.opt.timestep <= model.pair_solref[i, 0] / 2


def test_export_refuses_what_it_cannot_write(tmp_path):
    bad = tmp_path / "notaplan.json"
    bad.write_text(json.dumps(json.load(open(example("sphere_two_fingers.json")))))
    _, _, err = run_cli("export", "mjcf", bad, expect=(2,))
    assert "found" in err and "not a plan" in err
    plan = softgrasp.plan(example("apple_plan.yaml"), starts=1)
    del plan["input"]["object"]["mass_kg"]
    (tmp_path / "nomass.json").write_text(json.dumps(plan))
    _, _, err = run_cli("export", "mjcf", tmp_path / "nomass.json", expect=(2,))
    assert "mass_kg" in err
