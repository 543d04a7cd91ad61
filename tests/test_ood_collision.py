"""COLREG rules (collision.clp): each test builds a situation, runs the engine, asserts the order."""

import json
import subprocess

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
    # (TCPA runs down with the clock: a changed fact is what wakes the rules)
    assert eng.decide(30.0, s, {**contacts(s), "tcpa": contacts(s)["tcpa"] - 30.0}) == []  # still waiting
    late = eng.decide(90.0, s, {**contacts(s), "tcpa": contacts(s)["tcpa"] - 90.0})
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


@pytest.mark.slow
def test_give_way_keeps_the_avoiding_course_while_resuming_would_recreate_the_risk():
    # A (goal far ahead, 15 kt) overtakes B (7 kt) who is on her goal line; A keeps clear on her
    # starboard side.  Past the CPA on the avoiding course, heading back for the goal would cross
    # B's bow again (imazu-17: three overtaking turns for the same ship): A keeps the avoiding
    # course until the goal bearing passes B at least clear-range off, then resumes once.
    eng = OODEngine("open")
    s = ships(["A", "B"], [0, 0], [0, 5400], [0, 0], [15, 7], has_goal=[True, False],
              goal_x=[0.0, 0.0], goal_y=[40000.0, 0.0], ood=[True, False])
    log, sep = run(eng, s, 3000, fixed=("B",))
    firsts = [o.rules[0] for _, o in log]
    # one avoiding turn, then one turn back for the goal (resume or transit), no second encounter
    assert firsts[0] == "colreg-overtaking-detect" and len(firsts) == 2, [(t, o.why) for t, o in log]
    assert firsts[1] in ("colreg-encounter-past-clear", "transit-goal-steer")
    assert sep > 2000.0


def test_give_way_encounter_past_cpa_is_not_cleared_into_a_new_risk(eng):
    # Rule-level: A on her avoiding course 030 is past the CPA with B (opening, 2,691 yd), but
    # the goal bears 000 and steering it at 15 kt would pass B 2,000 yd off in under 7 minutes.
    s = ships(["A", "B"], [0, 0], [0, 4000], [0, 0], [15, 7], has_goal=[True, False],
              goal_x=[0.0, 0.0], goal_y=[40000.0, 0.0], ood=[True, False])
    o = eng.decide(0.0, s, contacts(s))
    assert o[0].rules[0] == "colreg-overtaking-detect" and o[0].heading == pytest.approx(30.0)
    s2 = ships(["A", "B"], [0, -2000], [0, 1800], [30, 0], [15, 7], has_goal=[True, False],
               goal_x=[0.0, 0.0], goal_y=[40000.0, 0.0], ood=[True, False])
    s2["ordered_heading"][0] = 30.0
    c = contacts(s2)
    assert c["tcpa"][0] < 0 and c["range"][0] > 2500.0
    assert eng.decide(1.0, s2, c) == []  # keeps 030: no resume
    assert [f for f in eng.facts("encounter") if "(state active)" in f]
    # B far astern of the goal line: the goal bearing opens from her, the encounter is over
    s3 = ships(["A", "B"], [2000, 0], [6000, 1800], [30, 0], [15, 7], has_goal=[True, False],
               goal_x=[0.0, 0.0], goal_y=[40000.0, 0.0], ood=[True, False])
    s3["ordered_heading"][0] = 30.0
    r = eng.decide(2.0, s3, contacts(s3))
    assert not eng.facts("encounter")
    assert r and r[0].rules[-1] in ("colreg-resume-goal", "transit-goal-steer")  # back to the goal
    assert r[0].heading == pytest.approx(356.6, abs=0.1) and r[0].speed == 15.0


def test_imazu_17_end_to_end_passes(oodsim_cmd, tmp_path):
    # The case that met the slow overtaken TS1 again near the goal (547 yd, goal not reached):
    # with one overtaking manoeuvre kept until clear she reaches the goal well clear of all three.
    p = subprocess.run(oodsim_cmd + ["eval", "imazu", "--cases", "17", "--processes", "1", "--quiet",
                                     "--out", str(tmp_path / "im")], capture_output=True, text=True, timeout=240)
    assert p.returncode == 0, p.stderr
    row = json.loads(p.stdout.strip().splitlines()[-1])["cases"][0]
    assert row["pass"], row
    assert row["min_distance_yd"] >= 1000.0 and row["arrived"] and row["collisions"] == 0
    assert row["first_change_dir"] == "starboard"


def test_no_further_turn_away_once_the_other_is_abaft_the_beam():
    # A, stand-on, has acted alone (+60 to 060) for B crossing from her port side at the same
    # speed and B does not give way.  With B forward of the beam and CPA still small A alters more;
    # once B is abaft the beam a further turn only brings her astern on a parallel course (imazu-11
    # and -16 ran 1-2 hours beside such a ship; imazu-17, slower, was overtaken 547 yd off): no more.
    # Nor when the further turn closes the CPA (B heading 090 at 300 rel: 906 -> 457 yd; imazu-13 ran
    # an hour beside TS3 after four such steps).
    def acted(rel, xh=90.0):
        eng = OODEngine("open", params={"tcpa_stand_on": 900.0})
        s = ships(["A", "B"], [0, -5000], [0, 5000], [0, 90], [15, 15], ood=[True, False])
        assert eng.decide(0.0, s, contacts(s)) == []
        act = eng.decide(90.0, s, {**contacts(s), "tcpa": contacts(s)["tcpa"] - 90.0})
        assert act[0].heading == pytest.approx(60.0) and "colreg-stand-on-act-starboard" in act[0].rules
        tb = np.radians(60.0 + rel)  # B at this relative bearing, 3,500 yd, still closing
        s = ships(["A", "B"], [0, 3500 * np.sin(tb)], [0, 3500 * np.cos(tb)], [60, xh], [15, 15],
                  ood=[True, False])
        c = contacts(s)
        assert c["cpa"][0] < 2000.0 and c["tcpa"][0] >= 0.0
        return eng.decide(91.0, s, c)

    more = acted(300.0, 120.0)  # forward of the port beam, CPA 0 -> 457 yd: alter alter-step more
    assert more[0].heading == pytest.approx(75.0) and "colreg-give-way-alter-more" in more[0].rules
    assert acted(300.0) == []  # forward of the beam, but the further turn closes the CPA: hold 060
    assert acted(255.0) == []  # abaft the beam: hold 060


# Collisions found by `oodsim eval lake` (2 h runs), kept as deterministic scenarios started a little
# before the trouble from the run's tracks; each collided with the rules before its fix.
COLLISION_SCENARIOS = ["lake-standon-port-turn", "lake-zone-turn-contact", "lake-giveway-stale-course"]


@pytest.mark.parametrize("scenario", COLLISION_SCENARIOS)
def test_collision_scenarios_found_by_eval_no_longer_collide(run_summary, scenario):
    s = run_summary(scenario)
    assert s["complete"] and s["collisions"] == 0 and s["groundings"] == 0


def test_zone_turn_across_a_contact_is_not_taken_and_close_quarters_both_turn_to_port(run_summary):
    # lake seed 6 (scenario lake-zone-turn-contact): the carrier's zone turn 54 degrees to starboard
    # across the oiler's bow is not taken (an open-side turn of 30 degrees instead); at close quarters,
    # passing starboard to starboard, both turn to port; the two keep more than cpa-danger/2 apart
    s = run_summary("lake-zone-turn-contact")
    assert s["collisions"] == 0 and s["min_separation_yd"] > 400.0
    events = [json.loads(line) for line in open(f"{s['out']}/events.jsonl")]
    orders = [e for e in events if e["kind"] == "order"]
    cv = [o for o in orders if o["entity"] == "CV-63"]
    assert not any("zone-open-water-propose-centre" in o["rules"] and starboard_turn(o["prev_heading"], o["heading"]) > 45.0
                   for o in cv)
    for ship in ("CV-63", "AOR-1"):
        cq = [o for o in orders if o["entity"] == ship and o["rules"][0] == "colreg-close-quarters-detect"]
        assert cq and starboard_turn(cq[0]["prev_heading"], cq[0]["heading"]) < 0.0, ship  # to port
        assert "alter to port" in cq[0]["why"]


def _shore_stbd_60(clear):
    """Shore input for two ships: the first has shore `clear` yd off on her starboard 60-deg ray."""
    from oodsim.ood import BIG
    return dict(ahead_range=[BIG, BIG], fwd_range=[BIG, BIG], fwd_rel_bearing=[0.0, 0.0],
                clear=np.array([[BIG, BIG, BIG, BIG, clear, BIG], [BIG] * 6], dtype=float),
                nearest_range=[clear, BIG])


def test_stand_on_with_the_turn_blocked_does_not_slow_into_the_give_way_vessels_path():
    # A stands on for B crossing from her port side (CPA 849 yd, B passing astern); B does not act,
    # so A acts alone, but her starboard turn (060) leads into shoal water.  The old rules slowed her
    # to half speed instead -- to CPA 0: B steers for where she would then be (lake seeds 26, 139,
    # 060: both ships slowed, collision).  Slowing only when it does not bring B closer, she keeps
    # her speed.
    eng = OODEngine("lake")
    s = ships(["A", "B"], [0, -2400], [0, 1200], [0, 90], [15, 15], ood=[True, False])
    c = contacts(s)
    assert eng.decide(0.0, s, c, shore=_shore_stbd_60(300.0)) == []
    o = eng.decide(61.0, s, {**c, "tcpa": c["tcpa"] - 61.0}, shore=_shore_stbd_60(300.0))
    assert all(x.speed < 0.0 or x.speed >= 15.0 for x in o)
    assert "(action steer)" in eng.facts("encounter")[0] and "(speed 15.0)" in eng.facts("encounter")[0]
    # with B passing closer astern (283 yd, close quarters) slowing opens the CPA (B passes ahead):
    # she slows -- and, her turn blocked at close quarters, takes all way off
    # (colreg-close-quarters-blocked-stop: stopped, B passes 2,000 yd ahead)
    eng = OODEngine("lake")
    s = ships(["A", "B"], [0, -2400], [0, 2000], [0, 90], [15, 15], ood=[True, False])
    o = eng.decide(0.0, s, contacts(s), shore=_shore_stbd_60(300.0))
    assert o[0].speed == pytest.approx(0.0) and "colreg-avoid-slow-instead" in o[0].rules
    assert "colreg-close-quarters-blocked-stop" in o[0].rules


def test_a_second_encounter_keeps_the_speed_before_any_avoidance():
    # A gives way to B at close quarters and slows 18 -> 9 kt; C then comes up on her starboard bow.
    # C's encounter takes the base speed from before B (18 kt, the speed to resume), not the halved
    # 9 kt (then a close-quarters slow for C halved it again, 4.5 kt), and A's avoiding speed is one
    # for both encounters (9 kt): two intents at different speeds swapped the order between them
    # every few seconds (lake seed 057: 9 <-> 4.5 kt for ten minutes).
    eng = OODEngine("open")
    s = ships(["A", "B"], [0, 2000], [0, 2000], [0, 270], [18, 15], ood=[True, False])
    o = eng.decide(0.0, s, contacts(s))
    assert o[0].speed == pytest.approx(9.0) and "colreg-close-quarters-slow" in o[0].rules
    s = ships(["A", "B", "C"], [0, 1200, 2828], [0, 2000, -2828], [75, 270, 330], [9, 15, 15],
              ordered_heading=[o[0].heading, 270, 330], ordered_speed=[9, 15, 15], ood=[True, False, False])
    eng.decide(1.0, s, contacts(s))
    enc = {f.split("(other ")[1].split(")")[0]: f for f in eng.facts("encounter")}
    assert set(enc) == {"B", "C"}
    assert "(base-speed 18.0)" in enc["C"] and "(speed 9.0)" in enc["C"]
    assert "(base-speed 18.0)" in enc["B"] and "(speed 9.0)" in enc["B"]


def test_only_one_gives_way_when_each_has_the_other_on_her_starboard_side():
    # B nearly dead ahead of A (0.0 rel) crossing to starboard, A on B's starboard bow (074.5 rel),
    # with an intercept ahead (as the deadbanded slots gave it while A was turning, lake seed 15):
    # both classified themselves give-way and both turned to starboard (138 yd).  B, who has A
    # further round on her starboard side, gives way; A stands on.
    eng = OODEngine("open")
    s = ships(["A", "B"], [0, 0], [0, 3228], [0, 105.5], [18, 15])
    c = {**contacts(s), "intercept_range": np.array([3000.0, 3000.0])}
    o = by_ship(eng.decide(0.0, s, c))
    assert set(o) == {"B"} and o["B"].rules[0] == "colreg-crossing-starboard-give-way"
    enc = {f.split("(own ")[1].split(")")[0]: f for f in eng.facts("encounter")}
    assert "(role stand-on)" in enc["A"] and "colreg-crossing-both-starboard-stand-on" in enc["A"]


def _shore_ray(row, ray, clear):
    """Shore input for two ships: ship `row` has shore `clear` yd off on ray index `ray`
    (0..5 = port 90, 60, 30, starboard 30, 60, 90), everything else open."""
    from oodsim.ood import BIG
    cl = np.full((2, 6), BIG)
    cl[row, ray] = clear
    return dict(ahead_range=[BIG, BIG], fwd_range=[BIG, BIG], fwd_rel_bearing=[0.0, 0.0], clear=cl,
                nearest_range=[BIG, BIG])


def test_overtaking_with_the_turn_blocked_drops_back_and_the_overtaken_vessel_keeps_her_speed():
    # A (18 kt) overtakes B (8 kt) 150 yd off her track.  A's starboard turn leads into shoal water:
    # at half speed (9 kt) she would still close on B, slowly, for half an hour (lake seed 42: the
    # cruiser at 9 kt behind the oiler at 6 kt, collision); she drops back to B's speed less 2 kt.
    eng = OODEngine("lake")
    s = ships(["A", "B"], [0, 150], [0, 2500], [0, 0], [18, 8], ood=[True, False])
    o = eng.decide(0.0, s, contacts(s), shore=_shore_ray(0, 3, 1800.0))
    assert o[0].ship == "A" and o[0].speed == pytest.approx(6.0) and "colreg-course-blocked-slow" in o[0].rules
    # B, overtaken, acts alone when A does not keep clear; her turn blocked, she does not slow
    # (the old rules halved her speed, keeping A alongside longer): she keeps 8 kt.
    eng = OODEngine("lake")
    s = ships(["A", "B"], [0, 150], [0, 2200], [0, 0], [18, 8], ood=[False, True])
    c = contacts(s)
    assert eng.decide(0.0, s, c, shore=_shore_ray(1, 4, 1800.0)) == []
    assert eng.decide(61.0, s, {**c, "tcpa": c["tcpa"] - 61.0}, shore=_shore_ray(1, 4, 1800.0)) == []
    enc = eng.facts("encounter")[0]
    assert "(situation overtaken)" in enc and "(action steer)" in enc and "(speed 8.0)" in enc


def test_close_quarters_starboard_to_starboard_both_turn_away_to_port(eng):
    # Nearly reciprocal courses, each with the other 20 deg on her starboard bow, CPA 650 yd in under
    # 2 min, no intercept forward of both beams: close quarters.  The old rules turned both to
    # starboard, toward each other (lake seed 68: CPA 791 -> 55 yd, collision at t = 236 s); each
    # turns to the side that passes the other farther off: both to port, away from each other.
    b = np.radians(20.0)
    s = ships(["A", "B"], [0, 1900 * np.sin(b)], [0, 1900 * np.cos(b)], [0, 180], [15, 15])
    o = by_ship(eng.decide(0.0, s, contacts(s)))
    assert o["A"].heading == pytest.approx(330.0) and o["B"].heading == pytest.approx(150.0)
    assert all(x.rules[0] == "colreg-close-quarters-detect" for x in o.values())


def test_give_way_course_gone_stale_while_blocked_is_not_steered_across_her_bow():
    # A gives way to B crossing from her starboard side (steer 064 to pass astern) but the shoal on
    # her starboard side keeps her on 000 at half speed.  B then turns and comes down on A from
    # ahead, to pass astern of her; the shoal clears.  The stale course 064 would now take A across
    # B's bow (lake seed 107: 964 -> 9 yd, collision); she keeps her heading instead.
    from oodsim.ood import BIG
    eng = OODEngine("lake")
    s = ships(["A", "B"], [0, 3300], [0, 4950], [0, 270], [18, 12], ood=[True, False])
    o = by_ship(eng.decide(0.0, s, contacts(s), shore=_shore_ray(0, 4, 300.0)))
    assert o["A"].heading == pytest.approx(0.0, abs=0.1) and o["A"].speed == pytest.approx(9.0)
    assert "colreg-course-blocked-slow" in o["A"].rules and "colreg-avoid-slow-instead" in o["A"].rules
    s = ships(["A", "B"], [0, 1629], [0, 979], [0, 240], [9, 7.5], ood=[True, False],
              ordered_speed=[9.0, 7.5])
    c = contacts(s)
    open_water = dict(ahead_range=[BIG, BIG], fwd_range=[BIG, BIG], fwd_rel_bearing=[0.0, 0.0],
                      clear=np.full((2, 6), BIG), nearest_range=[BIG, BIG])
    o = by_ship(eng.decide(120.0, s, c, shore=open_water))
    assert "A" not in o or abs(starboard_turn(0.0, o["A"].heading)) < 1.0
    enc = [f for f in eng.facts("encounter") if "(own A)" in f][0]
    assert "colreg-give-way-course-stale" in enc and "(course 0.0)" in enc


def test_close_quarters_with_the_turn_blocked_one_ship_stops_and_the_other_passes(run_summary):
    # lake seed 160 (scenario lake-bay-blocked-stop): in the west bay the oiler's give-way turn and
    # the cruiser's stand-on turn both lead into shoal water; at half speed each stayed on the
    # other's track (276 yd here, a collision at 120 yd in the 2-h run).  Now the oiler takes all
    # way off (only one of the two does), gets under way once the cruiser is past, and the two
    # keep more than 500 yd apart.
    s = run_summary("lake-bay-blocked-stop")
    assert s["complete"] and s["collisions"] == 0 and s["groundings"] == 0 and s["min_separation_yd"] > 500.0
    events = [json.loads(line) for line in open(f"{s['out']}/events.jsonl")]
    orders = [e for e in events if e["kind"] == "order"]
    stops = [o for o in orders if o["rules"][-2:] == ["colreg-close-quarters-blocked-stop", "colreg-avoid-slow-instead"]]
    assert stops and all(o["speed"] == 0.0 for o in stops)
    assert len({o["entity"] for o in stops}) == 1
    ship = stops[0]["entity"]
    assert any(o["entity"] == ship and "colreg-stopped-past-get-under-way" in o["rules"] and o["speed"] > 0.0
               and o["t"] > stops[0]["t"] for o in orders)


def test_an_encounter_that_begins_while_she_is_stopped_for_another_does_not_send_her_ahead():
    # lake seed 38: the cruiser had taken all way off for the carrier (colreg-close-quarters-blocked-stop)
    # when a meeting with the oiler began; that encounter took the base speed from before the stop
    # (18 kt), ranked first by its smaller CPA, and sent her ahead at 18 kt into the carrier (111 yd).
    # The stop is shared with her other encounters now; she stays stopped.
    eng = OODEngine("open")
    s = ships(["A", "B", "C"], [0, 2121, 0], [0, 2121, 6000], [0, 270, 180], [0, 10, 15],
              ordered_speed=np.array([0.0, 10.0, 15.0]))
    c = contacts(s)
    eng.decide(0.0, s, c)  # (B and C at risk: the engine's own encounters for A, replaced below)
    for f in eng.env.facts():
        if f.template.name == "encounter" and str(f["own"]) == "A":
            f.retract()
    eng.env.assert_string("(encounter (own A) (other B) (situation crossing) (role give-way) (action steer) "
                          "(base-heading 0.0) (base-speed 18.0) (course 0.0) (speed 0.0) (alter 0.0) (since 0.0) "
                          "(state active) (intent \"give way\") (aim \"\") "
                          "(rules colreg-crossing-starboard-give-way colreg-close-quarters-blocked-stop))")
    o = by_ship(eng.decide(10.0, s, c))
    assert "A" not in o or o["A"].speed < 0.05, o.get("A")
    enc = [f for f in eng.facts("encounter") if "(own A) (other C)" in f]
    assert enc and "(speed 0.0)" in enc[0]


def test_a_shared_stop_and_getting_under_way_settle():
    # A stopped for B (colreg-close-quarters-blocked-stop), B now past and opening: A's encounter with B
    # gets her under way (half the base speed); her encounter with C, closing head-on, holds the
    # shared stop.  The sharing must not stop the B encounter again (sharing and getting under way
    # undid each other without end, lake seeds 38 and 52: the 1,000,000-firing limit); the nearer
    # CPA (C) keeps her stopped.
    eng = OODEngine("open")
    s = ships(["A", "B", "C"], [0, 1500, 0], [0, 500, 5000], [0, 90, 180], [0, 10, 10],
              ordered_speed=np.array([0.0, 10.0, 10.0]))
    c = contacts(s)
    eng.decide(0.0, s, c)
    for f in eng.env.facts():
        if f.template.name == "encounter" and str(f["own"]) == "A":
            f.retract()
    for other, rules in (("B", "colreg-close-quarters-blocked-stop"), ("C", "colreg-slow-share")):
        eng.env.assert_string(f"(encounter (own A) (other {other}) (situation crossing) (role give-way) (action steer) "
                              "(base-heading 0.0) (base-speed 18.0) (course 0.0) (speed 0.0) (alter 0.0) (since 0.0) "
                              f"(state active) (intent \"give way\") (aim \"\") (rules colreg-crossing-starboard-give-way {rules}))")
    o = by_ship(eng.decide(10.0, s, c))  # (a loop would raise at the firing limit)
    assert "A" not in o or o["A"].speed < 0.05
    enc = {other: [f for f in eng.facts("encounter") if f"(own A) (other {other})" in f][0] for other in "BC"}
    assert "colreg-stopped-past-get-under-way" in enc["B"] and "(speed 9.0)" in enc["B"]
    assert "(speed 0.0)" in enc["C"]


def test_overtaken_vessel_with_her_turn_blocked_stops_instead_of_being_turned_across_the_bow(run_summary):
    # lake seed 115 (scenario lake-overtaken-blocked-stop): the oiler, overtaken by the carrier
    # along the east shore, acts alone at close quarters (Rule 17) but her turn to port leads into
    # shoal water; kept at 12 kt (no slow or stop for an overtaken vessel), the shore turned her to
    # starboard across the slowed carrier's bow (67 yd here, 0.9 yd in the 2-h run).  Now she takes
    # all way off and gets under way once the carrier is past; stopping is taken only when the other
    # then passes at least cpa-danger/2 off, so the two keep more than that apart.
    from oodsim.ood.params import DEFAULT_PARAMS
    s = run_summary("lake-overtaken-blocked-stop")
    assert s["complete"] and s["collisions"] == 0 and s["groundings"] == 0
    assert s["min_separation_yd"] > 0.5 * DEFAULT_PARAMS["cpa_danger"]
    events = [json.loads(line) for line in open(f"{s['out']}/events.jsonl")]
    orders = [e for e in events if e["kind"] == "order"]
    stops = [o for o in orders if o["entity"] == "AOR-1" and "colreg-close-quarters-blocked-stop" in o["rules"]
             and o["speed"] == 0.0]
    assert stops and stops[0]["why"].startswith("overtaken: CV-63")
    assert any(o["entity"] == "AOR-1" and "colreg-stopped-past-get-under-way" in o["rules"] and o["speed"] > 0.0
               and o["t"] > stops[0]["t"] for o in orders)


def test_give_way_vessel_alters_beyond_alter_max_for_a_ship_stopped_on_her_course(run_summary):
    # lake seed 130 (scenario lake-giveway-stopped-cruiser): the oiler's give-way course, already
    # alter-max round from her base course, led straight at the cruiser that had stopped (her turns
    # blocked by the shore); alter-more could turn her no further and she held on at 6 kt (46 yd
    # here, 41 yd in the 2-h run).  With the CPA under cpa-danger within tcpa-stand-on she now turns
    # on, beyond alter-max, while each step opens the CPA, and passes more than cpa-danger/2 off.
    from oodsim.ood.params import DEFAULT_PARAMS
    s = run_summary("lake-giveway-stopped-cruiser")
    assert s["complete"] and s["collisions"] == 0 and s["groundings"] == 0
    assert s["min_separation_yd"] > 0.5 * DEFAULT_PARAMS["cpa_danger"]
    events = [json.loads(line) for line in open(f"{s['out']}/events.jsonl")]
    aor = [e for e in events if e["kind"] == "order" and e["entity"] == "AOR-1"]
    give_way = [o for o in aor if o["rules"][0] == "colreg-crossing-starboard-give-way"]
    base = give_way[0]["prev_heading"]
    more = [o for o in give_way if "colreg-give-way-alter-more" in o["rules"]]
    assert more and max(starboard_turn(base, o["heading"]) % 360.0 for o in more) > DEFAULT_PARAMS["alter_max"]


def test_risk_stays_while_the_contact_is_at_risk_and_goes_when_it_is_not():
    # the risk fact is not re-made at every update of the contact's numbers (it was, with logical
    # support: a fifth of a big fleet's rule firings); it goes once the CPA opens past cpa-risk
    eng = OODEngine("open")
    s = ships(["A", "B"], [0, 0], [-5000, 5000], [0, 180], [15, 15])
    c = contacts(s)
    eng.decide(0.0, s, c)
    risks = [f for f in eng.env.facts() if f.template.name == "risk"]
    assert len(risks) == 2
    first = {f.index for f in risks}
    for k in range(1, 4):  # closing: range and TCPA move every cycle
        eng.decide(float(k), s, {**c, "range": c["range"] - 100.0 * k, "tcpa": c["tcpa"] - 10.0 * k})
    assert {f.index for f in eng.env.facts() if f.template.name == "risk"} == first
    eng.decide(5.0, s, {**c, "cpa": c["cpa"] * 0 + 2500.0})
    assert not [f for f in eng.env.facts() if f.template.name == "risk"]


def test_give_way_vessel_with_her_turn_blocked_stops_for_a_ship_stopping_in_her_path(run_summary):
    # lake seed 82 (scenario lake-giveway-stopping-aor): in the west channel the oiler, standing on,
    # takes all way off for the carrier (both turns blocked by the shore); the carrier, the give-way
    # vessel, was let go on at 7.5 kt, swung onto her shore turn and ran into the oiler sliding on
    # her 1,580-yd head reach (187 yd here, a collision at 34 yd in the 2-h run).  Now the carrier
    # stops too, the first of the two to get under way does so clear of the other, and the two keep
    # more than cpa-danger apart.
    from oodsim.ood.params import DEFAULT_PARAMS
    s = run_summary("lake-giveway-stopping-aor")
    assert s["complete"] and s["collisions"] == 0 and s["groundings"] == 0
    assert s["min_separation_yd"] > 0.5 * DEFAULT_PARAMS["cpa_danger"]  # (1,005 yd before fitting-side, 755 since)
    events = [json.loads(line) for line in open(f"{s['out']}/events.jsonl")]
    orders = [e for e in events if e["kind"] == "order"]
    assert any(o["entity"] == "CV-63" and o["speed"] == 0.0 and o["t"] < 600.0 for o in orders)
    assert any(o["entity"] == "AOR-1" and "colreg-both-stopped-get-under-way" in o["rules"] and o["speed"] > 0.0
               for o in orders)
