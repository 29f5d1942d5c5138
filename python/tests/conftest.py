"""Shared fixtures of the Python package's suite, and its summary in CMocka's format, which
tests/run_suites.sh counts with the C and C++ suites (passed, failed, skipped: a test skipped
here, e.g. because a PyPI-only package could not be installed, is never counted as passed)."""

import json
import os
import subprocess

import pytest

SOURCE_DIR = os.environ.get("SOFTGRASP_SOURCE_DIR", os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
BUILD_DIR = os.environ.get("SOFTGRASP_BUILD_DIR", os.path.join(SOURCE_DIR, "build"))
EXAMPLES = os.path.join(SOURCE_DIR, "examples")
CLI = os.path.join(BUILD_DIR, "bin", "softgrasp")


def example(name):
    return os.path.join(EXAMPLES, name)


def run_cli(*args, expect=(0,)):
    """Runs the softgrasp CLI; returns (exit code, stdout, stderr)."""
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, timeout=600)
    assert r.returncode in expect, "softgrasp %s exited %d: %s" % (" ".join(map(str, args)), r.returncode, r.stderr)
    return r.returncode, r.stdout, r.stderr


def cli_json(*args, expect=(0, 1)):
    return json.loads(run_cli(*args, expect=expect)[1])


def need_module(name):
    """Imports a PyPI-only module or skips the test saying why (tools/install-pydeps.sh)."""
    try:
        return __import__(name)
    except ImportError as e:
        pytest.skip("%s is not installed here (%s): tools/install-pydeps.sh installs it from PyPI "
                    "into /opt/softgrasp-venv; this test is SKIPPED, not passed" % (name, e))


def pytest_terminal_summary(terminalreporter):
    st = terminalreporter.stats
    passed = st.get("passed", [])
    failed = st.get("failed", []) + st.get("error", [])
    skipped = st.get("skipped", [])
    w = terminalreporter.write_line
    w("[==========] python suite (pytest): %d test(s) run." % (len(passed) + len(failed)))
    w("[  PASSED  ] %d test(s)." % len(passed))
    if skipped:
        w("[  SKIPPED ] %d test(s), listed below:" % len(skipped))
        for r in skipped:
            reason = r.longrepr[2] if isinstance(r.longrepr, tuple) else str(r.longrepr)
            w("[  SKIPPED ] %s: %s" % (r.nodeid, reason))
    if failed:
        w("[  FAILED  ] %d test(s), listed below:" % len(failed))
        for r in failed:
            w("[  FAILED  ] %s" % r.nodeid)
    elif not passed:
        w("[  FAILED  ] 1 test(s), listed below:")
        w("[  FAILED  ] no test ran")
