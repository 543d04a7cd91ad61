"""Transit rules (transit.clp): steer for the goal, slow near it, stop there; lowest priority."""

import pytest

from oodsim.ood import OODEngine
from test_ood_support import contacts, run, ships


def goal_ship(x=0.0, y=0.0, heading=90.0, speed=15.0, gx=0.0, gy=10000.0):
    return ships(["DDG-1"], [x], [y], [heading], [speed], has_goal=[True], goal_x=[gx], goal_y=[gy])


def test_transit_steers_for_the_goal():
    o = OODEngine("open").decide(0.0, goal_ship())
    assert [(x.ship, x.heading, x.speed) for x in o] == [("DDG-1", 0.0, 15.0)]
    assert o[0].rules == ["transit-goal-steer"]
    assert "goal bears 000, 10,000 yd" in o[0].why


def test_transit_gives_no_order_when_on_the_goal_bearing():
    assert OODEngine("open").decide(0.0, goal_ship(heading=0.0)) == []


def test_transit_slows_near_the_goal_and_stops_there():
    eng = OODEngine("open")
    o = eng.decide(0.0, goal_ship(y=8500.0, heading=0.0))
    assert (o[0].heading, o[0].speed) == (0.0, 5.0)
    o = eng.decide(1.0, goal_ship(y=9900.0, heading=0.0, speed=5.0))
    assert o[0].speed == 0.0 and o[0].rules[-1] == "transit-goal-arrived-stop"


def test_transit_run_reaches_the_goal():
    eng = OODEngine("open")
    s = goal_ship(heading=120.0)
    run(eng, s, 1600)
    assert abs(s["x"][0]) < 300 and abs(s["y"][0] - 10000.0) < 300
    assert s["ordered_speed"][0] == 0.0


def test_collision_avoidance_outranks_transit_and_the_goal_is_resumed():
    eng = OODEngine("open")
    s = ships(["A", "B"], [0, 6000], [0, 6000], [0, 270], [15, 15], has_goal=[True, False],
              goal_x=[0.0, 0.0], goal_y=[30000.0, 0.0])
    o = eng.decide(0.0, s, contacts(s))
    assert [x.rules[-1] for x in o] == ["colreg-avoid-steer"]
    log, sep = run(eng, s, 1500, fixed=("B",), t0=1.0)
    assert sep > 1500.0
    assert log[-1][1].rules[-1] in ("transit-goal-steer", "colreg-resume-goal")
    assert abs(((s["heading"][0] - s["ordered_heading"][0]) + 180) % 360 - 180) < 1.0
