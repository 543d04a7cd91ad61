"""COLREG rules (collision.clp): each test builds a situation, runs the engine, asserts the order."""

import numpy as np
import pytest

from oodsim.ood import OODEngine
from test_ood_support import contacts, run, ships


def starboard_turn(old, new):
    """Signed turn old -> new, deg (+ = starboard)."""
    return (new - old + 180.0) % 360.0 - 180.0


@pytest.fixture
def eng():
    return OODEngine("open")


def by_ship(orders):
    return {o.ship: o for o in orders}


def test_meeting_both_alter_to_starboard_at_least_30(eng):
    s = ships(["A", "B"], [0, 100], [-5000, 5000], [0, 180], [15, 15])
    o = by_ship(eng.decide(0.0, s, contacts(s)))
    assert set(o) == {"A", "B"}
    assert starboard_turn(0, o["A"].heading) >= 30.0
    assert starboard_turn(180, o["B"].heading) >= 30.0
    assert "colreg-meeting-detect" in o["A"].rules


def test_meeting_run_passes_port_to_port_and_resumes():
    eng = OODEngine("open")
    s = ships(["A", "B"], [0, 0], [-8000, 8000], [0, 180], [15, 15])
    log, sep = run(eng, s, 1200)
    assert sep > 2000.0
    assert s["x"][0] > 0 > s["x"][1]  # each went to her starboard
    assert any("colreg-resume-course" in o.rules for _, o in log)
    assert np.allclose(s["ordered_heading"], [0, 180])


def test_crossing_from_starboard_gives_way_passing_astern(eng):
    # B comes from the starboard bow on a collision course: bearing 045, heading 270
    s = ships(["A", "B"], [0, 6000], [0, 6000], [0, 270], [15, 15])
    o = by_ship(eng.decide(0.0, s, contacts(s)))
    assert "B" not in o  # B has A on her port bow: stand on
    a = o["A"]
    assert a.heading == pytest.approx(75.0)  # her true bearing 045 + 30 -> astern of her
    assert a.rules[0] == "colreg-crossing-starboard-give-way"
    assert a.rules[-1] == "colreg-avoid-steer"
    assert a.why.startswith("crossing: B bearing 045° rel, 8,485 yd, CPA 0 yd in ")
    assert "give way, steer 075 to pass astern" in a.why


def test_crossing_give_way_passes_astern_in_a_run():
    eng = OODEngine("open")
    s = ships(["A", "B"], [0, 6000], [0, 6000], [0, 270], [15, 15])
    log, sep = run(eng, s, 900, fixed=("B",))
    assert sep > 1500.0
    assert {o.ship for _, o in log} == {"A"}


def test_stand_on_holds_then_acts_to_starboard_when_give_way_does_not():
    eng = OODEngine("open")
    # B crosses from A's port side on a collision course and never acts ("fixed")
    s = ships(["A", "B"], [0, -7000], [0, 7000], [0, 90], [15, 15], ood=[True, False])
    assert eng.decide(0.0, s, contacts(s)) == []  # stand on: no order
    assert "(action hold)" in eng.facts("encounter")[0]
    log, sep = run(eng, s, 900, fixed=("B",), t0=1.0)
    first = log[0][1]
    assert first.ship == "A"
    assert "colreg-stand-on-act-starboard" in first.rules
    assert 0.0 < starboard_turn(0.0, first.heading) <= 90.0  # to starboard, never to port
    t_act = log[0][0]
    assert t_act > 200.0  # she held course first
    assert sep > 1000.0


def test_stand_on_does_not_act_while_give_way_vessel_acts():
    eng = OODEngine("open")
    s = ships(["A", "B"], [0, -7000], [0, 7000], [0, 90], [15, 15])
    log, sep = run(eng, s, 900)  # both OOD: B gives way
    assert all(o.ship == "B" for _, o in log if "colreg-avoid-steer" in o.rules)
    assert sep > 1500.0


def test_overtaking_alters_30_to_starboard_and_overtaken_stands_on(eng):
    s = ships(["A", "B"], [0, 0], [0, 3000], [0, 0], [20, 10])
    o = by_ship(eng.decide(0.0, s, contacts(s)))
    assert set(o) == {"A"}
    assert o["A"].heading == pytest.approx(30.0)
    assert "colreg-overtaking-detect" in o["A"].rules
    assert "her starboard side" in o["A"].why


def test_two_threats_act_on_the_nearest_cpa_first(eng):
    s = ships(["A", "B", "C"], [0, 4000, 6000], [0, 4000, 1000], [0, 270, 270], [15, 15, 15])
    base = dict(own=np.array([0, 0]), other=np.array([1, 2]), range=np.array([5657.0, 6083.0]),
                true_bearing=np.array([45.0, 80.0]), rel_bearing=np.array([45.0, 80.0]),
                target_angle=np.array([315.0, 290.0]), tcpa=np.array([300.0, 350.0]),
                intercept_range=np.array([4000.0, 5000.0]))
    o = eng.decide(0.0, s, {**base, "cpa": np.array([100.0, 900.0])})
    assert [(x.ship, x.heading) for x in o] == [("A", 75.0)]  # B: bearing 045 + 30
    assert "CPA 100 yd" in o[0].why
    eng2 = OODEngine("open")
    o = eng2.decide(0.0, s, {**base, "cpa": np.array([900.0, 100.0])})
    assert [(x.ship, x.heading) for x in o] == [("A", 110.0)]  # C: bearing 080 + 30


def test_close_quarters_also_slows_down(eng):
    s = ships(["A", "B"], [0, 1500], [0, 1500], [0, 270], [16, 15])
    c = contacts(s)
    o = by_ship(eng.decide(0.0, s, c))
    assert o["A"].speed == pytest.approx(8.0)  # slow_factor 0.5
    assert "colreg-close-quarters-slow" in o["A"].rules
    assert "slow to 8.0 kt" in o["A"].why


def test_contact_that_disappears_is_retracted_and_stops_causing_orders(eng):
    s = ships(["A", "B"], [0, 6000], [0, 6000], [0, 270], [15, 15])
    o = eng.decide(0.0, s, contacts(s))
    assert [x.ship for x in o] == ["A"]
    s["ordered_heading"][0] = o[0].heading
    o = eng.decide(1.0, s, None)  # B no longer sensed
    assert eng.facts("contact") == [] and eng.facts("risk") == [] and eng.facts("encounter") == []
    assert [x.rules[-1] for x in o] == ["colreg-resume-course"]  # back to 000, nothing else
    s["ordered_heading"][0] = o[0].heading
    for k in range(2, 5):
        assert eng.decide(float(k), s, None) == []


def test_contact_pairs_are_modified_in_place_not_duplicated(eng):
    s = ships(["A", "B", "C"], [0, 0, 30000], [0, 9000, 0], [0, 180, 0], [15, 15, 15])
    for k in range(5):
        eng.decide(float(k), s, contacts(s, max_range=25000.0))
        s["y"] = s["y"] + np.array([8.0, -8.0, 0.0])
    assert len(eng.facts("contact")) == 2  # A<->B only
    assert len(eng.facts("ship")) == 3
    c = contacts(s, max_range=40000.0)  # C comes into range: its pairs are asserted
    eng.decide(5.0, s, c)
    assert len(eng.facts("contact")) == 6


def test_fixed_ships_take_no_orders(eng):
    s = ships(["A", "B"], [0, 0], [-5000, 5000], [0, 180], [15, 15])
    s["ood"] = np.array([True, False])
    assert [o.ship for o in eng.decide(0.0, s, contacts(s))] == ["A"]


def test_stand_on_gives_the_give_way_vessel_time_to_act():
    # B crosses from A's port side; the encounter starts inside tcpa-stand-on, so only the
    # stand-on-wait keeps A from acting before B has had a chance to turn
    eng = OODEngine("open", params={"tcpa_stand_on": 900.0})
    s = ships(["A", "B"], [0, -5000], [0, 5000], [0, 90], [15, 15], ood=[True, False])
    assert eng.decide(0.0, s, contacts(s)) == []
    assert eng.decide(30.0, s, {**contacts(s), "tcpa": contacts(s)["tcpa"] - 1.0}) == []  # still waiting
    late = eng.decide(90.0, s, {**contacts(s), "tcpa": contacts(s)["tcpa"] - 2.0})
    assert [o.ship for o in late] == ["A"] and "colreg-stand-on-act-starboard" in late[0].rules


def test_equal_threats_do_not_flip_flop():
    eng = OODEngine("open")
    s = ships(["A", "B", "C"], [0, 3000, -3000], [0, 3000, 3000], [0, 270, 90], [15, 15, 15],
              ood=[True, False, False])
    c = contacts(s)
    first = eng.decide(0.0, s, c)
    assert [o.ship for o in first] == ["A"]
    s["ordered_heading"][0] = first[0].heading
    # next cycles: the same picture gives no new order (ties between B and C broken the same way)
    for k in range(1, 6):
        assert eng.decide(0.1 * k, s, c) == []
