"""Telemetry the usual tools read: the DBC generated from hand_protocol.h decodes a HIL run's CAN
log with cantools into exactly the fingertip forces the bridge published on LCM; log2csv's
--t0 is checked; lcm-spy's class path holds jchart2d (the spy's charts load)."""

import csv
import os
import shutil
import subprocess

import numpy as np
import pytest

from conftest import BUILD_DIR, SOURCE_DIR, need_module, run_cli

DBC = os.path.join(BUILD_DIR, "telemetry", "softgrasp_hand.dbc")


def test_dbc_describes_every_protocol_frame():
    cantools = need_module("cantools")
    db = cantools.database.load_file(DBC)
    names = {m.name for m in db.messages}
    for base in ("SP_POINT", "SP_DIR", "GAINS", "TLM_JOINTS", "TLM_FORCE", "TLM_TORQUE"):
        assert {base + "_%d" % f for f in range(3)} <= names
    assert {"COMMAND", "HOST_HB", "TLM_CFG", "STATUS", "HAND_HB"} <= names
    # hand-checked layouts (hand_protocol.h: little-endian int16 0.01 N x3, then Fn)
    m = db.get_message_by_name("TLM_FORCE_1")
    assert m.frame_id == 0x199 and m.length == 8
    raw = bytes([0x2C, 0x01, 0x9C, 0xFF, 0x00, 0x00, 0xE8, 0x03])  # 300, -100, 0, 1000
    d = m.decode(raw)
    assert (d["force_x_N"], d["force_y_N"], d["force_z_N"], d["normal_force_N"]) == pytest.approx((3.0, -1.0, 0.0, 10.0))
    sp = db.get_message_by_name("SP_POINT_0")
    # target bit 15: a 2.5 N force target is 2500 mN | 0x8000
    d = sp.decode(bytes([0, 0, 0, 0, 0, 0]) + (2500 | 0x8000).to_bytes(2, "little"))
    assert d["target_is_force"] == 1 and d["target_force_N"] == pytest.approx(2.5, rel=1e-6)
    st = db.get_message_by_name("STATUS").decode(bytes([3, 2, 1, 7, 0x05, 0x01, 0, 7]))
    assert str(st["mode"]) == "HOLD" and str(st["reason"]) == "HOST_REQUEST" and st["faults"] == 0x105


def read_wrench_rows(path):
    with open(path) as fh:
        r = csv.DictReader(fh)
        keys = ["normal_force_N_%d" % f for f in range(3)] + ["force_N_%d_%d" % (f, a) for f in range(3) for a in range(3)]
        return np.array([[float(row[k]) for k in keys] for row in r])


def can_cycles(db, log):
    """Per bridge cycle (TLM_FORCE of the three fingers) the same 12 numbers, from the CAN log."""
    cur, out = {}, []
    for line in open(log):
        f = line.split()
        if len(f) < 3 or "##" in f[2]:
            continue
        ident, _, data = f[2].partition("#")
        fid = int(ident, 16)
        if not 0x198 <= fid < 0x19B:
            continue
        d = db.decode_message(fid, bytes.fromhex(data))
        finger = fid - 0x198
        if finger in cur:  # a new cycle before the last one closed
            cur = {}
        cur[finger] = d
        if len(cur) == 3:
            out.append([cur[i]["normal_force_N"] for i in range(3)] +
                       [cur[i]["force_%s_N" % a] for i in range(3) for a in "xyz"])
            cur = {}
    return np.array(out)


def test_dbc_decodes_a_hil_can_log_as_the_bridge_published_it(tmp_path):
    cantools = need_module("cantools")
    if os.geteuid() != 0:
        pytest.skip("softgrasp-hil needs root (a private network namespace for LCM): SKIPPED, not passed")
    hil = os.path.join(BUILD_DIR, "bin", "softgrasp-hil")
    plan = tmp_path / "plan.json"
    run_cli("plan", os.path.join(SOURCE_DIR, "examples", "apple_plan.yaml"), "--starts", "1", "--quiet", "--out", plan)
    r = subprocess.run([hil, "--scenario", "nominal", "--loads", "1", "--plan", str(plan), "--out", str(tmp_path / "hil"),
                        "--no-plots", "--summary", "--no-timing-asserts"], capture_output=True, text=True, timeout=300)
    run = tmp_path / "hil" / "nominal"
    # exit 1 is a scenario verdict (e.g. a timing assertion); without its LCM log the run failed
    assert r.returncode in (0, 1) and (run / "hil.lcmlog").exists(), \
        "softgrasp-hil exited %d without %s:\n%s%s" % (r.returncode, run / "hil.lcmlog", r.stdout[-2000:], r.stderr[-2000:])
    run_cli("log2csv", run / "hil.lcmlog", "--out", tmp_path / "csv", "--allow-loss")
    lcm = read_wrench_rows(tmp_path / "csv" / "SOFTGRASP_WRENCH.csv")
    can = can_cycles(cantools.database.load_file(DBC), run / "can.log")
    assert len(lcm) >= 20 and len(can) >= len(lcm) * 0.9
    assert np.abs(lcm).max() > 0.5  # the fingers pushed: not a log of zeros
    # float32 on both sides: the bridge multiplies in float (raw * 0.01f), cantools in double
    can32 = {tuple(row) for row in np.float32(can)}
    lcm32 = np.float32(lcm)
    matched = sum(tuple(row) in can32 for row in lcm32)
    near = sum(bool(np.any(np.all(np.isclose(can.astype(np.float32), row, rtol=2.0 ** -22, atol=0), axis=1)))
               for row in lcm32)
    assert near >= 0.98 * len(lcm), "%d of %d LCM rows found in the CAN log (%d bit-identical)" % (near, len(lcm), matched)


def test_log2csv_t0_is_checked(tmp_path):
    _, _, err = run_cli("log2csv", tmp_path / "none.lcmlog", "--out", tmp_path / "o", "--t0", "yesterday", expect=(2,))
    assert "--t0" in err


def java_probe(tmp_path, classpath):
    src = tmp_path / "Probe.java"
    src.write_text("public class Probe { public static void main(String[] a) throws Exception {"
                   " Class.forName(\"lcm.spy.ZoomableChartScrollWheel\", true, Probe.class.getClassLoader());"
                   " Class.forName(\"info.monitorenter.gui.chart.Chart2D\");"
                   " System.out.println(\"charts ok\"); } }")
    subprocess.run(["javac", "-d", str(tmp_path), str(src)], check=True, capture_output=True, timeout=120)
    return subprocess.run(["java", "-Djava.awt.headless=true", "-cp", "%s:%s" % (tmp_path, classpath), "Probe"],
                          capture_output=True, text=True, timeout=120)


def test_lcm_spy_class_path_has_the_charts(tmp_path):
    for tool in ("java", "javac", "jar", "lcm-gen"):
        if not shutil.which(tool):
            pytest.skip("%s is not installed: lcm-spy.sh cannot run here; SKIPPED, not passed" % tool)
    env = dict(os.environ, SOFTGRASP_BUILD=str(tmp_path / "build"))
    r = subprocess.run(["bash", os.path.join(SOURCE_DIR, "tools", "lcm-spy.sh"), "--print-classpath"],
                       capture_output=True, text=True, env=env, timeout=300)
    if r.returncode == 2 and "lcm.jar" in r.stderr:
        pytest.skip("liblcm-java is not installed (make deps installs it): SKIPPED, not passed")
    assert r.returncode == 0, r.stderr
    cp = r.stdout.strip().splitlines()[-1]
    assert any("jchart2d" in p for p in cp.split(":"))
    probe = java_probe(tmp_path, cp)
    assert probe.returncode == 0 and "charts ok" in probe.stdout, probe.stderr
    # without jchart2d (the launcher before issue 20) the spy's chart classes do not load
    bare = ":".join(p for p in cp.split(":") if "jchart2d" not in p)
    probe = java_probe(tmp_path, bare)
    assert probe.returncode != 0 and "NoClassDefFoundError" in probe.stderr + probe.stdout
