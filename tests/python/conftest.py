"""Shared fixtures of the Python suite: the tree's folders, the programs, a private temporary folder per test."""

import os
import shutil
import subprocess
import tempfile

import pytest

ROOT = os.environ.get("DP_ROOT") or os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.environ.get("DP_BIN") or os.path.join(ROOT, "build", "bin")


@pytest.fixture
def workdir():
    """A folder of the test's own (mkdtemp), removed afterwards."""
    d = tempfile.mkdtemp(prefix="dp_pytest.")
    try:
        yield d
    finally:
        shutil.rmtree(d, ignore_errors=True)


def program(name, *args, stdin=None):
    """Runs build/bin/<name>; returns (exit status, stdout, stderr) as text."""
    p = subprocess.run([os.path.join(BIN, name), *args], input=stdin, capture_output=True, text=True, check=False)
    return p.returncode, p.stdout, p.stderr


def config_path(name):
    return os.path.join(ROOT, "configs", name)


def _skip_allowed():
    return os.environ.get("DP_ALLOW_SKIP") == "1"


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """A skipped test fails unless DP_ALLOW_SKIP=1 (docs/reliability.md): a case not run never passes silently."""
    outcome = yield
    rep = outcome.get_result()
    if rep.skipped and not _skip_allowed():
        reason = rep.longrepr[2] if isinstance(rep.longrepr, tuple) else str(rep.longrepr)
        rep.outcome = "failed"
        rep.longrepr = "case not run (DP_ALLOW_SKIP=1 allows it): %s" % reason
        rep.dp_skip = reason
    elif rep.skipped:
        rep.dp_skip = rep.longrepr[2] if isinstance(rep.longrepr, tuple) else str(rep.longrepr)


def pytest_terminal_summary(terminalreporter):
    """A DP_SKIP line per case not run and a CUnit-style row (tests total ran passed failed inactive), both read by
    make test's closing line (scripts/test_suite.sh)."""
    st = terminalreporter.stats
    reports = [r for key in ("passed", "failed", "error", "skipped") for r in st.get(key, [])]
    for r in reports:
        if getattr(r, "dp_skip", None) is not None:
            terminalreporter.write_line("DP_SKIP: %s: %s" % (r.nodeid, r.dp_skip))
    passed = len(st.get("passed", []))
    failed = len(st.get("failed", [])) + len(st.get("error", []))
    skipped = len(st.get("skipped", []))  # only with DP_ALLOW_SKIP=1; counted as run, not as passed
    total = passed + failed + skipped
    terminalreporter.write_line("Run Summary (pytest)    Type  Total    Ran Passed Failed Inactive")
    terminalreporter.write_line("              tests  %6d %6d %6d %6d %6d" % (total, total, passed, failed, 0))
