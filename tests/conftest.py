"""Shared fixtures."""

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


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
