"""The fused decision cycle (sim/cycle.py) against the general path: the same frames, the same run,
the same incidents."""

import dataclasses

import numpy as np
import pytest

from conftest import EventLog
from oodsim.sim.cycle import FusedCycle
from oodsim.sim.simulation import Simulation, SimOptions
from oodsim.sim.situation import OODInputs
from oodsim.world.scenario import load_scenario


def general_frames(sim, inputs):
    con, shore, zones = sim.sense()
    return inputs.frames(con, shore, zones)


def assert_frames_equal(a, b):
    for fa, fb in zip(a, b):
        assert (fa is None) == (fb is None)
        if fa is None:
            continue
        np.testing.assert_array_equal(fa.num, fb.num)
        assert fa.sig == fb.sig and list(fa.keys()) == list(fb.keys()) and fa.sym == fb.sym
        assert (fa.own is None and fb.own is None) or np.array_equal(fa.own, fb.own)


@pytest.mark.parametrize("name", ["lake", "imazu-07"])
def test_fused_frames_are_the_general_frames_cycle_by_cycle(name):
    sim = Simulation(load_scenario(name, seed=3), SimOptions())
    fused, a, b = FusedCycle(sim), OODInputs(sim.fleet), OODInputs(sim.fleet)
    contacts_seen = 0
    for _ in range(400):  # 40 s, orders given on the way
        assert_frames_equal(fused.frames(a), general_frames(sim, b))
        contacts_seen += int(fused.out.info[0])
        for _ in range(5):
            sim.step()
    assert contacts_seen > 0


def run(scenario, fused: bool, seconds: float):
    sim = Simulation(scenario, SimOptions(fused_cycle=fused))
    log = EventLog(sim)
    sim.run(seconds)
    return sim, log.events


@pytest.mark.slow
def test_a_fused_lake_run_is_the_general_run():
    sc = load_scenario("lake", seed=5)
    a, ea = run(sc, True, 900.0)
    b, eb = run(sc, False, 900.0)
    assert a._fused_k >= 0 and b._fused_k == -1  # the two paths really ran
    for name in ("x", "y", "heading", "u", "ordered_heading", "ordered_speed"):
        np.testing.assert_array_equal(getattr(a.fleet.state, name), getattr(b.fleet.state, name))
    assert ea == eb and any(e["kind"] == "order" for e in ea)
    assert dataclasses.asdict(a.stats) | {"wall_seconds": 0} == dataclasses.asdict(b.stats) | {"wall_seconds": 0}


@pytest.mark.slow
def test_fused_incidents_are_the_general_ones():
    """Two ships that never act, steaming into each other and then onto the shore."""
    sc = load_scenario("lake", seed=2)
    e0 = sc.entities[0]
    ships = [dataclasses.replace(e0, behavior="fixed", heading=90.0, speed=20.0),
             dataclasses.replace(sc.entities[1], behavior="fixed", x=e0.x + 1500.0, y=e0.y, heading=270.0,
                                 speed=20.0)]
    sc = dataclasses.replace(sc, entities=ships)
    a, ea = run(sc, True, 1800.0)
    b, eb = run(sc, False, 1800.0)
    assert a.stats.collisions >= 1 and a.stats.groundings >= 1
    assert [e for e in ea if e["kind"] in ("collision", "grounding")] == \
        [e for e in eb if e["kind"] in ("collision", "grounding")]
    assert a.stats.min_separation_yd == b.stats.min_separation_yd
