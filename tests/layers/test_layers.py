#!/usr/bin/python3
"""The layer check (tools/check_layers.py) passes on this tree, and fails on each kind of planted
violation in a copy of it: a module including one above it, the firmware core including an OS
header or a port header, the host including a firmware-internal header, a module with no place
in the order; a missing tree is bad input (exit 2). Prints a CMocka-style summary for
tests/run_suites.sh."""
import os
import shutil
import subprocess
import sys
import tempfile

SRC = sys.argv[1]
SCRIPT = os.path.join(SRC, "tools", "check_layers.py")


def run(root):
    p = subprocess.run(["/usr/bin/python3", SCRIPT, "--root", root], capture_output=True, text=True, timeout=120)
    return p.returncode, p.stdout + p.stderr


def copy_tree(tmp):
    for part in ("host/softgrasp", "firmware/core"):
        shutil.copytree(os.path.join(SRC, part), os.path.join(tmp, part))
    return tmp


def plant(tmp, rel, line):
    path = os.path.join(tmp, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "a") as f:
        f.write(line + "\n")


def case_the_tree_keeps_its_layers():
    rc, out = run(SRC)
    assert rc == 0, out
    assert "0 violations" in out, out


def planted(rel, line, expect):
    with tempfile.TemporaryDirectory() as tmp:
        copy_tree(tmp)
        assert run(tmp)[0] == 0, "the copy is not clean"
        plant(tmp, rel, line)
        rc, out = run(tmp)
        assert rc == 1, "exit %d for %s in %s:\n%s" % (rc, line, rel, out)
        for e in expect:
            assert e in out, "'%s' not in:\n%s" % (e, out)
        assert "1 violation" in out, out


def case_a_module_including_one_above_it_fails():
    planted("host/softgrasp/geometry/surface.cpp", '#include "softgrasp/synthesis/planner.hpp"',
            ["host/softgrasp/geometry/surface.cpp:", "'synthesis' is above 'geometry'"])


def case_the_core_including_an_os_header_fails():
    planted("firmware/core/supervisor.c", "#include <unistd.h>", ["firmware/core/supervisor.c:", "<unistd.h>"])


def case_the_core_including_a_port_header_fails():
    planted("firmware/core/supervisor.c", '#include "ports/posix/port_posix.h"', ["port header"])


def case_the_host_including_a_firmware_internal_header_fails():
    planted("host/softgrasp/hil/scenario.cpp", '#include "softgrasp_fw/supervisor.h"', ["firmware's internal softgrasp_fw/supervisor.h"])


def case_a_module_without_a_place_fails():
    planted("host/softgrasp/robots/arm.cpp", "// a new module", ["module 'robots' has no place"])


def case_a_missing_tree_is_bad_input():
    with tempfile.TemporaryDirectory() as tmp:
        rc, out = run(tmp)
        assert rc == 2 and "no host/softgrasp/" in out, (rc, out)


def main():
    cases = [v for k, v in sorted(globals().items()) if k.startswith("case_")]
    print("[==========] Running %d test(s)." % len(cases))
    failed = []
    for c in cases:
        name = c.__name__[5:]
        print("[ RUN      ] " + name)
        try:
            c()
            print("[       OK ] " + name)
        except AssertionError as e:
            print(str(e))
            print("[  FAILED  ] " + name)
            failed.append(name)
    print("[==========] %d test(s) run." % len(cases))
    print("[  PASSED  ] %d test(s)." % (len(cases) - len(failed)))
    if failed:
        print("[  FAILED  ] %d test(s), listed below:" % len(failed))
        for n in failed:
            print("[  FAILED  ] " + n)
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
