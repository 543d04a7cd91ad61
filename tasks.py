#!/usr/bin/env python3
"""Set-up and entry points for a fresh clone: `python3 tasks.py demo` and `python3 tasks.py test`.

Creates `.venv` (Python >= 3.11), installs oodsim with its test extras when pyproject.toml changed
(re-runs are fast), installs the Debian packages the tests need (tshark for DIS checks, chromium
for the browser tests) when run as root and they are missing, then runs the demo or the suite.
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


def test(extra):
    ensure_debian_packages()
    return subprocess.run([str(PY), "-m", "pytest", *extra], cwd=ROOT).returncode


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
