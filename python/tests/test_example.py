"""examples/python/plan_apple.py runs as documented and its two routes to the worst-case force
(softgrasp.eval of the plan, ForceSolver on the same contacts and loads) agree."""

import os
import re
import subprocess
import sys

from conftest import SOURCE_DIR


def test_plan_apple_example(tmp_path):
    out = tmp_path / "forces.svg"
    r = subprocess.run([sys.executable, os.path.join(SOURCE_DIR, "examples", "python", "plan_apple.py"), "--starts", "1",
                        "--out", str(out)], capture_output=True, text=True, timeout=300, cwd=str(tmp_path))
    assert r.returncode == 0, r.stderr
    m = re.search(r"largest normal force ([0-9.]+) N \(eval: ([0-9.]+) N\)", r.stdout)
    assert m and m.group(1) == m.group(2), r.stdout
    assert out.read_text().lstrip().startswith("<?xml")
