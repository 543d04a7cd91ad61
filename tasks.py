#!/usr/bin/env python3
"""Set-up and entry points for a fresh clone: `python3 tasks.py demo` and `python3 tasks.py test`.

Creates `.venv` (Python >= 3.11), installs oodsim with its test extras when pyproject.toml changed
(re-runs are fast), installs the Debian packages the tests need (tshark for DIS checks, chromium
for the browser tests) when run as root and they are missing, then runs the demo or the suite.

`python3 tasks.py test [--fast] [--serial] [PYTEST ARGS]`:
  lints with `ruff check`, then runs pytest in two passes: everything not marked `realtime` on all
  cores (pytest-xdist, `-n auto --dist loadgroup`), then the `realtime` tests (paced by the wall
  clock) in one process, so no other test competes with them for the CPU.
  --fast    the developer loop: leave out the `slow`, `needs_tshark`, `needs_chromium` and
            `realtime` tests (markers in pyproject.toml); no Debian packages needed.
  --serial  one pytest process, no xdist (as before; slower).
Exit code non-zero when ruff finds anything, any pass fails, or no test ran at all (pytest's 5).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = ROOT / ".venv"
PY = VENV / "bin" / "python"
STAMP = VENV / ".oodsim-installed"
# Debian packages the test suite drives for real: tshark decodes our DIS PDUs, chromium runs the viewer.
DEBIAN_FOR_TESTS = {"tshark": "tshark", "chromium": "chromium"}


def sh(*cmd, **kw):
    print("+", " ".join(str(c) for c in cmd), flush=True)
    return subprocess.run([str(c) for c in cmd], check=True, **kw)


def ensure_venv():
    if sys.version_info < (3, 11):
        sys.exit("oodsim needs Python 3.11 or newer to set up (run with python3.11)")
    if not PY.exists():
        sh(sys.executable, "-m", "venv", VENV)
    want = hashlib.sha256((ROOT / "pyproject.toml").read_bytes()).hexdigest()
    if STAMP.exists() and STAMP.read_text().strip() == want:
        return
    sh(PY, "-m", "pip", "install", "-q", "--upgrade", "pip")
    sh(PY, "-m", "pip", "install", "-q", "-e", f"{ROOT}[test]")
    STAMP.write_text(want)


def ensure_debian_packages():
    missing = [pkg for exe, pkg in DEBIAN_FOR_TESTS.items() if shutil.which(exe) is None]
    if not missing:
        return
    if os.geteuid() != 0 or shutil.which("apt-get") is None:
        print(f"note: Debian packages {missing} are missing and cannot be installed here; "
              "tests that need them will fail", flush=True)
        return
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    sh("apt-get", "update", "-q", env=env, stdout=subprocess.DEVNULL)
    sh("apt-get", "install", "-y", "-q", "--no-install-recommends", *missing, env=env,
       stdout=subprocess.DEVNULL)


def demo(extra):
    out = ROOT / "runs" / "demo"
    sh(VENV / "bin" / "oodsim", "run", "lake", "--duration", "3600", "--seed", "1", "--out", out, *extra)
    print(f"demo plot: {out / 'tracks.png'}   decisions: oodsim why {out}")


FAST_DESELECT = "not slow and not needs_tshark and not needs_chromium and not realtime"
NO_TESTS = 5  # pytest's exit code when nothing was collected or everything was deselected


def lint():
    print("+ ruff check", flush=True)
    return subprocess.run([str(VENV / "bin" / "ruff"), "check", "."], cwd=ROOT).returncode


def split_marker_expr(extra):
    """(the user's -m expression or None, the other arguments), so ours can be and-ed with it."""
    user, rest, args = None, [], iter(extra)
    for a in args:
        if a == "-m":
            user = next(args, "")
        elif a.startswith("-m") and not a.startswith("--"):
            user = a[2:].lstrip("=")
        else:
            rest.append(a)
    return user, rest


def pytest_pass(marks, args, parallel):
    user, rest = split_marker_expr(args)
    expr = " and ".join(f"({m})" for m in (user, marks) if m)
    xdist = ["-n", "auto", "--dist", "loadgroup"] if parallel and not any(
        a == "-n" or a.startswith(("-n", "--numprocesses", "--dist")) or a == "no:xdist" for a in rest) else []
    cmd = [str(PY), "-m", "pytest", *xdist, *(["-m", expr] if expr else []), *rest]
    print("+", " ".join(cmd), flush=True)
    return subprocess.run(cmd, cwd=ROOT).returncode


def test(extra):
    fast = "--fast" in extra
    serial = "--serial" in extra
    extra = [a for a in extra if a not in ("--fast", "--serial")]
    if not fast:
        ensure_debian_packages()
    lint_rc = lint()
    if serial:
        codes = [pytest_pass(FAST_DESELECT if fast else None, extra, parallel=False)]
    elif fast:
        codes = [pytest_pass(FAST_DESELECT, extra, parallel=True)]
    else:
        codes = [pytest_pass("not realtime", extra, parallel=True),
                 pytest_pass("realtime", extra, parallel=False)]
    if all(c == NO_TESTS for c in codes):
        print("no test ran", flush=True)
        return NO_TESTS
    failed = [c for c in codes if c not in (0, NO_TESTS)]
    if lint_rc:
        print("ruff check found problems (see above)", flush=True)
    return failed[0] if failed else (1 if lint_rc else 0)


def main():
    if len(sys.argv) < 2 or sys.argv[1] not in ("demo", "test", "setup"):
        sys.exit("usage: python3 tasks.py demo|test|setup [extra args]")
    ensure_venv()
    what, extra = sys.argv[1], sys.argv[2:]
    if what == "demo":
        demo(extra)
    elif what == "test":
        sys.exit(test(extra))


if __name__ == "__main__":
    main()
