"""Shared fixtures, and the marker rules keyed on them.

Markers (registered in pyproject.toml; `python3 tasks.py test --fast` leaves out all four):
  slow            more than ~3 s on the 2-core machine; every test that starts oodsim in its own process
                  (the `oodsim_cmd` and `run_summary` fixtures) gets it here, others carry it themselves
  needs_tshark    drives Debian's tshark (module-level `pytestmark` in test_dis_tshark.py)
  needs_chromium  drives Debian's Chromium through Playwright (test_viewer_browser.py)
  realtime        paced by the wall clock; `tasks.py test` runs these after the parallel pass, in one
                  process, so no other test competes with them for the CPU; the `lake_server` fixture
                  (a live viewer server) gives it here
"""

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

MARKS_BY_FIXTURE = {"oodsim_cmd": "slow", "run_summary": "slow", "lake_server": "realtime"}


@pytest.hookimpl(tryfirst=True)  # before `-m` deselects
def pytest_collection_modifyitems(config, items):
    for item in items:
        for mark in sorted({m for f, m in MARKS_BY_FIXTURE.items() if f in item.fixturenames}):
            item.add_marker(mark)


class EventLog:
    """A simulation observer that keeps every event record (`events`)."""

    def __init__(self, sim):
        self.events: list[dict] = []
        sim.observers.append(self)

    def on_event(self, _sim, record):
        self.events.append(record)

    def on_step(self, _sim):
        pass


@pytest.fixture
def oodsim_cmd():
    """The installed console script (same interpreter as the tests)."""
    return [str(Path(sys.executable).parent / "oodsim")]


@pytest.fixture
def run_summary(oodsim_cmd, tmp_path):
    """run_summary(scenario): `oodsim run SCENARIO --quiet` in its own process; its summary.json line."""
    import json
    import subprocess

    def run(scenario):
        res = subprocess.run([*oodsim_cmd, "run", scenario, "--out", str(tmp_path / "run"), "--quiet"],
                             capture_output=True, text=True, timeout=120)
        assert res.returncode == 0, res.stderr
        return json.loads(res.stdout.strip().splitlines()[-1])
    return run
