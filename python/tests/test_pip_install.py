"""`pip install ./python` installs a working package: built through python/setup.py (the
project's CMake, here reusing the test build's tree through SOFTGRASP_CMAKE_BUILD_DIR, so only
the extension target is brought up to date), into a --target directory, imported from there
alone by a fresh interpreter, which plans nothing but evaluates a grasp and solves forces."""

import json
import os
import subprocess
import sys

import pytest

from conftest import BUILD_DIR, SOURCE_DIR, example


def test_pip_install_target_dir(tmp_path):
    try:
        import setuptools  # noqa: F401
        import pip  # noqa: F401
        import wheel  # noqa: F401
    except ImportError as e:
        pytest.skip("pip, setuptools or wheel missing for %s (%s; make deps installs python3-pip, python3-setuptools, "
                    "python3-wheel): SKIPPED, not passed" % (sys.executable, e))
    site = tmp_path / "site"
    env = dict(os.environ, SOFTGRASP_CMAKE_BUILD_DIR=BUILD_DIR, PIP_NO_INDEX="1")
    r = subprocess.run([sys.executable, "-m", "pip", "install", "--no-build-isolation", "--no-deps", "-q", "--target",
                        str(site), os.path.join(SOURCE_DIR, "python")], capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    dist = [p for p in os.listdir(site) if p.startswith("softgrasp_deformable-") and p.endswith(".dist-info")]
    assert dist, os.listdir(site)
    assert (site / "softgrasp" / "__init__.pyi").exists() and (site / "softgrasp" / "py.typed").exists()
    code = ("import json, sys, softgrasp\n"
            "print(json.dumps({'file': softgrasp.__file__,"
            " 'quality': softgrasp.eval(sys.argv[1])['quality'],"
            " 'fn': softgrasp.ForceSolver().solve([[0.04, 0, 0], [-0.04, 0, 0]], [[-1, 0, 0], [1, 0, 0]], 0.5,"
            " [0, 0, -2, 0, 0, 0])['value']}))\n")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    r = subprocess.run([sys.executable, "-c", code, example("sphere_two_fingers.json")], capture_output=True, text=True,
                       env=env, cwd=str(tmp_path), timeout=120)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["file"].startswith(str(site))
    assert out["quality"] == pytest.approx(1.96133, rel=1e-7)
    assert out["fn"] == pytest.approx(2.0, rel=1e-7)
