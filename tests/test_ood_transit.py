"""Transit rules (transit.clp): steer for the goal, slow near it, stop there; lowest priority."""

import pytest

from oodsim.ood import OODEngine
from oodsim.ood.params import DEFAULT_PARAMS
from test_ood_support import contacts, run, ships

SLOW = DEFAULT_PARAMS["goal_slow_speed"]  # kt: the speed near the goal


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
    assert (o[0].heading, o[0].speed) == (0.0, SLOW)
    o = eng.decide(1.0, goal_ship(y=9900.0, heading=0.0, speed=SLOW))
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


def test_transit_does_not_slow_down_across_the_bow_of_a_crossing_vessel():
    # A, 15 kt heading 270, enters goal-slow-range; B (7 kt, heading 000) comes up from A's port
    # side toward A's track.  At 15 kt A crosses well ahead (CPA 2,166 yd, no risk); slowing to
    # 5 kt would put both near the crossing together (CPA 331 yd; imazu-17: 2,046 -> 189 yd).
    # A keeps her speed until slowing no longer brings B into risk.
    eng = OODEngine("open")
    s = ships(["A", "B"], [1950, 0], [0, -3300], [270, 0], [15, 7], has_goal=[True, False],
              goal_x=[0.0, 0.0], goal_y=[0.0, 0.0], ood=[True, False])
    c = contacts(s)
    assert c["cpa"][0] > 2000.0  # no risk at the present speed
    assert eng.decide(0.0, s, c) == []  # on the goal bearing, keeps 15 kt: no order
    f = eng.facts("slow-risk")
    assert len(f) == 1 and "(other B)" in f[0]
    # without B the same ship slows down for the goal
    alone = OODEngine("open").decide(0.0, ships(["A"], [1950], [0], [270], [15], has_goal=[True],
                                                goal_x=[0.0], goal_y=[0.0]))
    assert alone[0].speed == SLOW and alone[0].rules == ["transit-goal-near-slow"]
    # a turn for the goal while slowing is blocked keeps the speed and says why
    s["heading"][0] = s["ordered_heading"][0] = 280.0
    o = eng.decide(1.0, s, contacts(s))
    assert o[0].heading == pytest.approx(270.0) and o[0].speed == 15.0
    assert o[0].rules == ["transit-goal-slow-risk-flag", "transit-goal-near-keep-speed"]
    assert f"keep 15.0 kt: slowing to {SLOW:.1f} kt would bring B to CPA" in o[0].why
    # B well past A's track: slowing is safe again
    s["heading"][0] = s["ordered_heading"][0] = 270.0
    s["y"][1] = 3000.0
    assert eng.decide(2.0, s, contacts(s))[0].speed == SLOW
