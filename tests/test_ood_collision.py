"""COLREG rules (collision.clp): each test builds a situation, runs the engine, asserts the order."""

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from oodsim.ood import OODEngine
from oodsim.evaluate.runner import LONG_STOP_S, STOP_KT
from oodsim.evaluate.tracks import long_stops, read_tracks
from oodsim.ood.params import DEFAULT_PARAMS
from oodsim.units import KNOT_IN_YDS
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
    assert starboard_turn(0.0, a.heading) >= 30.0  # to starboard, readily apparent (Rules 8 b, 15, 16)
    assert a.rules[0] == "colreg-crossing-starboard-give-way" and a.rules[-1] == "colreg-avoid-steer"
    assert a.why.startswith("crossing: B (give-way) → plan: ")  # situation, contact, role
    assert "to starboard" in a.why.split("→")[1].split(",")[0]


def test_crossing_give_way_passes_astern_in_a_run():
    eng = OODEngine("open")
    s = ships(["A", "B"], [0, 6000], [0, 6000], [0, 270], [15, 15])
    track = []
    log, sep = run(eng, s, 900, fixed=("B",), extra=lambda s: track.append((s["x"].copy(), s["y"].copy())) or {})
    assert sep > 1500.0
    assert {o.ship for _, o in log} == {"A"}
    # A crosses B's track (y = 6,000, B westbound) astern of her: east of where B is then
    cross = next((x, y) for (x, y), (x2, y2) in zip(track, track[1:]) if (y[0] - y[1]) * (y2[0] - y2[1]) <= 0)
    assert cross[0][0] > cross[0][1] + 1000.0


def test_stand_on_holds_then_acts_to_starboard_when_give_way_does_not():
    eng = OODEngine("open")
    # B crosses from A's port side on a collision course and never acts ("fixed")
    s = ships(["A", "B"], [0, -7000], [0, 7000], [0, 90], [15, 15], ood=[True, False])
    assert eng.decide(0.0, s, contacts(s)) == []  # stand on: no order
    assert "(action hold)" in eng.facts("encounter")[0]
    log, sep = run(eng, s, 900, fixed=("B",), t0=1.0)
    first = log[0][1]
    assert first.ship == "A"
    assert "colreg-stand-on-act" in first.rules
    assert first.why.startswith("crossing: B (stand-on)")
    # to starboard, never to port for a vessel on her port side (Rule 17 c), at any replan
    assert 0.0 < starboard_turn(0.0, first.heading) <= 120.0
    assert all(starboard_turn(0.0, o.heading) >= 0.0 for _, o in log if "colreg-plan" in o.rules)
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
    # (name kept) the overtaking vessel keeps clear, by a readily apparent alteration; the overtaken
    # vessel stands on (no order)
    s = ships(["A", "B"], [0, 0], [0, 3000], [0, 0], [20, 10])
    o = by_ship(eng.decide(0.0, s, contacts(s)))
    assert set(o) == {"A"}
    assert abs(starboard_turn(0.0, o["A"].heading)) >= 30.0 or o["A"].speed <= 10.0
    assert "colreg-overtaking-detect" in o["A"].rules
    assert o["A"].why.startswith("overtaking: B (overtaking)")
    eng2 = OODEngine("open")
    s = ships(["A", "B"], [0, 0], [0, 3000], [0, 0], [20, 10])
    log, sep = run(eng2, s, 1200)
    assert sep > 1000.0  # kept clear
    assert not [o for _, o in log if o.ship == "B"]  # B stood on throughout


def test_two_threats_act_on_the_nearest_cpa_first():
    # (name kept; the plan weighs every contact at once) B and C both cross from the starboard bow on
    # collision courses: the order's why names both, and the run passes each well clear
    eng = OODEngine("open")
    s = ships(["A", "B", "C"], [0, 5000, 3500], [0, 5000, 3500], [0, 270, 270], [15, 15, 15],
              ood=[True, False, False])
    c = contacts(s)
    assert (c["cpa"][:2] < 600.0).all()  # both on collision courses with A
    first = eng.decide(0.0, s, c)
    assert [x.ship for x in first] == ["A"] and "B (give-way)" in first[0].why and "C (give-way)" in first[0].why
    assert starboard_turn(0.0, first[0].heading) >= 30.0 or first[0].speed < 15.0
    seps = {"B": np.inf, "C": np.inf}

    def watch(s):
        for k, n in ((1, "B"), (2, "C")):
            seps[n] = min(seps[n], float(np.hypot(s["x"][k] - s["x"][0], s["y"][k] - s["y"][0])))
        return {}
    run(eng, s, 900, fixed=("B", "C"), extra=watch, t0=1.0)
    assert min(seps.values()) > 1000.0, seps


def test_close_quarters_also_slows_down():
    # (name kept) B 2,121 yd on the starboard bow on a collision course, CPA 0 within 2 min: too close
    # for a turn alone; A takes way off or turns hard to starboard, and B (not acting) passes > 500 yd off
    eng = OODEngine("open")
    s = ships(["A", "B"], [0, 1500], [0, 1500], [0, 270], [16, 15], ood=[True, False])
    o = by_ship(eng.decide(0.0, s, contacts(s)))
    assert o["A"].speed < 16.0 or starboard_turn(0.0, o["A"].heading) >= 60.0
    assert o["A"].why.startswith("crossing: B")
    log, sep = run(eng, s, 600, fixed=("B",), t0=1.0)
    assert sep > 500.0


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
    assert [o.ship for o in late] == ["A"] and "colreg-stand-on-act" in late[0].rules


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
    # encounters begun: a COLREG order after an order that was not one
    starts = [t for k, (t, o) in enumerate(log) if o.rules[0].startswith("colreg-")
              and (k == 0 or not log[k - 1][1].rules[0].startswith("colreg-"))]
    assert len(starts) == 1, [(t, o.why[:80]) for t, o in log]
    assert sep > 2000.0


def test_give_way_encounter_past_cpa_is_not_cleared_into_a_new_risk(eng):
    # Rule-level: A on her avoiding course is past the CPA with B (opening, 2,691 yd), but
    # the goal bears 000 and steering it at 15 kt would pass B 2,000 yd off in under 7 minutes.
    s = ships(["A", "B"], [0, 0], [0, 4000], [0, 0], [15, 7], has_goal=[True, False],
              goal_x=[0.0, 0.0], goal_y=[40000.0, 0.0], ood=[True, False])
    o = eng.decide(0.0, s, contacts(s))
    assert o[0].rules[0] == "colreg-overtaking-detect" and abs(starboard_turn(0.0, o[0].heading)) >= 30.0
    avoid = o[0].heading
    s2 = ships(["A", "B"], [0, -2000], [0, 1800], [avoid, 0], [15, 7], has_goal=[True, False],
               goal_x=[0.0, 0.0], goal_y=[40000.0, 0.0], ood=[True, False])
    s2["ordered_heading"][0] = avoid
    c = contacts(s2)
    assert c["tcpa"][0] < 0 and c["range"][0] > 2500.0
    r = eng.decide(1.0, s2, c)
    assert not [x for x in r if abs(starboard_turn(x.heading, 0.0)) < 1.0], r  # no turn back to the goal yet
    assert [f for f in eng.facts("encounter") if "(state active)" in f]
    # B far astern of the goal line: the goal bearing opens from her, the encounter is over
    s3 = ships(["A", "B"], [2000, 0], [6000, 1800], [avoid, 0], [15, 7], has_goal=[True, False],
               goal_x=[0.0, 0.0], goal_y=[40000.0, 0.0], ood=[True, False])
    s3["ordered_heading"][0] = avoid
    r = eng.decide(2.0, s3, contacts(s3))
    assert not eng.facts("encounter")
    assert r and r[0].rules[-1] in ("colreg-resume-goal", "transit-goal-steer")  # back to the goal
    goal = np.degrees(np.arctan2(0.0 - 2000.0, 40000.0 - 6000.0)) % 360.0  # the goal's bearing from A
    assert r[0].heading == pytest.approx(goal, abs=0.1) and r[0].speed == 15.0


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


def _imazu_case(oodsim_cmd, tmp_path, case):
    p = subprocess.run(oodsim_cmd + ["eval", "imazu", "--cases", str(case), "--processes", "1", "--quiet",
                                     "--out", str(tmp_path / "im")], capture_output=True, text=True, timeout=240)
    assert p.returncode == 0, p.stderr
    row = json.loads(p.stdout.strip().splitlines()[-1])["cases"][0]
    events = [json.loads(line) for line in open(tmp_path / "im" / f"imazu-{case:02d}" / "events.jsonl")]
    return row, [e for e in events if e["kind"] == "order" and e["entity"] == row["own"]]


def test_imazu_04_does_not_run_beside_a_vessel_that_holds_on(oodsim_cmd, tmp_path):
    # Acting as stand-on for TS1 (Rule 17 a ii), own ship once turned onto TS1's own course and ran
    # 2,398 yd abeam of her to the end of the run: the resume cost makes her turn far enough to pass
    # astern of her, and she resumes and reaches her goal
    row, orders = _imazu_case(oodsim_cmd, tmp_path, 4)
    assert row["arrived"] and row["collisions"] == 0 and row["min_distance_yd"] >= 1000.0, row
    assert row["first_change_dir"] == "starboard"
    assert any(o["rules"][-1] in ("colreg-resume-goal", "transit-goal-steer") for o in orders)


def test_imazu_11_slows_once_and_does_not_alternate_her_speed(oodsim_cmd, tmp_path):
    # Standing on for TS1 and giving way to TS2 she slows; coming back to full speed while she still
    # gives way pays Rule 8 b as holding on would, so the speed does not flip between full and half
    # at every replan (it did every 5 s for six minutes, passing TS1 at 879 yd)
    row, orders = _imazu_case(oodsim_cmd, tmp_path, 11)
    assert row["collisions"] == 0 and row["min_distance_yd"] >= 1000.0, row
    speeds = [o for o in orders if abs(o["speed"] - o["prev_speed"]) >= 1.0]
    flips = [b for a, b in zip(speeds, speeds[1:]) if b["t"] - a["t"] < 60.0 and (b["speed"] - b["prev_speed"])
             * (a["speed"] - a["prev_speed"]) < 0.0]
    assert not flips, flips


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
    # passing starboard to starboard, neither turns to starboard toward the other with way on (the
    # old rules turned both to starboard, lake seed 68); the two keep more than cpa-danger/2 apart
    s = run_summary("lake-zone-turn-contact")
    assert s["collisions"] == 0 and s["groundings"] == 0 and s["min_separation_yd"] > 400.0
    events = [json.loads(line) for line in open(f"{s['out']}/events.jsonl")]
    orders = [e for e in events if e["kind"] == "order"]
    cv = [o for o in orders if o["entity"] == "CV-63"]
    assert not any("zone-open-water-propose-centre" in o["rules"] and starboard_turn(o["prev_heading"], o["heading"]) > 45.0
                   for o in cv)
    cq = [o for o in orders if "colreg-close-quarters-detect" in o["rules"]]
    assert cq
    for ship in ("CV-63", "AOR-1"):
        first = [o for o in cq if o["entity"] == ship][:1]
        assert not [o for o in first if starboard_turn(o["prev_heading"], o["heading"]) > 0.0 and o["speed"] > 0.5], ship
        assert all(o["why"].startswith(("close-quarters: ", "crossing: ")) for o in first)


def test_a_second_encounter_keeps_the_speed_before_any_avoidance():
    # A gives way to B; C then comes up on her starboard bow while A is on her avoiding course and
    # speed.  C's encounter takes the base course and speed from before B (colreg-base-speed-inherit
    # and the oldest encounter's base heading): the plan is made from the course and speed to resume,
    # not from the avoiding ones (two bases swapped the order between them, lake seed 057).
    eng = OODEngine("open")
    s = ships(["A", "B"], [0, 2000], [0, 2000], [0, 270], [18, 15], ood=[True, False])
    o = eng.decide(0.0, s, contacts(s))
    assert o[0].ship == "A"
    slow = min(o[0].speed, 9.0)  # as if the first plan had slowed her (as at close quarters)
    s = ships(["A", "B", "C"], [0, 1200, 2828], [0, 2000, -2828], [75, 270, 330], [slow, 15, 15],
              ordered_heading=[75.0, 270, 330], ordered_speed=[slow, 15, 15], ood=[True, False, False])
    eng.decide(1.0, s, contacts(s))
    enc = {f.split("(other ")[1].split(")")[0]: f for f in eng.facts("encounter")}
    assert set(enc) == {"B", "C"}
    assert "(base-speed 18.0)" in enc["C"] and "(base-speed 18.0)" in enc["B"]
    plan = eng.facts("plan")
    assert len(plan) == 1 and "(speed " in plan[0]
    speed = float(plan[0].split("(speed ")[1].split(")")[0])
    offset = float(plan[0].split("(offset ")[1].split(")")[0])
    course = float(plan[0].split("(course ")[1].split(")")[0])
    assert speed in (pytest.approx(18.0), pytest.approx(9.0), pytest.approx(0.0))  # full, half, stop of 18
    assert (course - offset) % 360.0 == pytest.approx(0.0)  # offsets from the course before B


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


def test_close_quarters_starboard_to_starboard_both_turn_away_to_port(eng):
    # Nearly reciprocal courses, each with the other 20 deg on her starboard bow, CPA 650 yd in under
    # 2 min, no intercept forward of both beams: close quarters.  The old rules turned both to
    # starboard, toward each other (lake seed 68: CPA 791 -> 55 yd, collision at t = 236 s); each
    # turns to the side that passes the other farther off: both to port, away from each other.
    b = np.radians(20.0)
    s = ships(["A", "B"], [0, 1900 * np.sin(b)], [0, 1900 * np.cos(b)], [0, 180], [15, 15])
    o = by_ship(eng.decide(0.0, s, contacts(s)))
    alter = DEFAULT_PARAMS["alter"]
    assert starboard_turn(0.0, o["A"].heading) <= -alter and starboard_turn(180.0, o["B"].heading) <= -alter
    assert all(x.rules[0] == "colreg-close-quarters-detect" for x in o.values())


def test_close_quarters_with_the_turn_blocked_one_ship_stops_and_the_other_passes(run_summary):
    # lake seed 160 (scenario lake-bay-blocked-stop): in the west bay the oiler's give-way turn and
    # the cruiser's stand-on turn both lead into shoal water; at half speed each stayed on the
    # other's track (a collision at 120 yd in the 2-h run).  Whatever the plans choose (the blocked
    # stop and getting under way are gone), no collision, no grounding, the two keep more than 500 yd
    # apart (the bound of the old fix), and no ship is left stopped at the end.
    s = run_summary("lake-bay-blocked-stop")
    _outcome(s, 500.0)


def test_overtaken_vessel_with_her_turn_blocked_stops_instead_of_being_turned_across_the_bow(run_summary):
    # lake seed 115 (scenario lake-overtaken-blocked-stop): the oiler, overtaken by the carrier
    # along the east shore, acts alone at close quarters (Rule 17) but her turn to port leads into
    # shoal water; the shore turned her to starboard across the slowed carrier's bow (0.9 yd in the
    # 2-h run).  Outcome: no collision or grounding, more than cpa-danger/2 apart, none left stopped.
    s = run_summary("lake-overtaken-blocked-stop")
    _outcome(s, 0.5 * DEFAULT_PARAMS["cpa_danger"])


def test_give_way_vessel_alters_beyond_alter_max_for_a_ship_stopped_on_her_course(run_summary):
    # lake seed 130 (scenario lake-giveway-stopped-cruiser): the oiler's give-way course led straight
    # at the cruiser that had stopped (her turns blocked by the shore; 41 yd in the 2-h run).  The
    # plan's offsets reach 120 deg; outcome: no collision or grounding, more than cpa-danger/2 apart,
    # none left stopped.
    s = run_summary("lake-giveway-stopped-cruiser")
    _outcome(s, 0.5 * DEFAULT_PARAMS["cpa_danger"])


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
    # takes all way off for the carrier (both turns blocked by the shore); the carrier ran into her
    # sliding on her head reach (a collision at 34 yd in the 2-h run).  Outcome: no collision or
    # grounding, more than cpa-danger/2 apart, and the ships that stopped get under way again (the
    # removed colreg-both-stopped-get-under-way did this; two ships dead in the water for the rest of
    # the run are not a passing).
    s = run_summary("lake-giveway-stopping-aor")
    _outcome(s, 0.5 * DEFAULT_PARAMS["cpa_danger"])


def test_a_stand_on_vessel_trapped_between_the_shore_and_the_give_way_vessel_stops_rather_than_turn_into_her(
        run_summary):
    # lake seed 9377 (scenario lake-standon-shore-port-trap): the carrier stands on with the shore on
    # her starboard hand; a stop lost to a port turn toward the oiler because the way under way after
    # the stop paid the encounter's COLREG penalties as if the oiler were still there (57 yd, collision).
    # Outcome: no collision or grounding, the hulls well clear (a quarter of cpa-danger), no long stop.
    s = run_summary("lake-standon-shore-port-trap")
    _outcome(s, 0.25 * DEFAULT_PARAMS["cpa_danger"])


def _outcome(s, min_sep):
    """A lake scenario's outcome: complete, no collision, no grounding, every pair more than min_sep yd
    apart, and no OOD ship stopped (under 1 kt) for 10 minutes or more (issue 18's target: a stop
    that never ends is an avoidance failure, not a safe outcome)."""
    assert s["complete"] and s["collisions"] == 0 and s["groundings"] == 0, s
    assert s["min_separation_yd"] > min_sep, s["min_separation_yd"]
    tr = read_tracks(Path(s["out"]))
    stops = long_stops(tr, tr.surface_ids(), STOP_KT, LONG_STOP_S)
    assert not stops, stops


@pytest.mark.parametrize("b_heading, clears", [(270.0, True), (250.0, False)])
def test_encounter_ends_short_of_the_cpa_only_when_the_other_holds_her_course(b_heading, clears):
    # A gives way to B crossing from starboard (B heading 270 when it begins).  Later, short of the
    # CPA (TCPA > 0), A's avoiding course 030 has no risk and her base course 000 would pass B
    # ~4,900 yd off: if B still steers 270 the prediction stands and A resumes (a ship that ends up
    # running beside the other does not keep her avoiding course for ever); if B has turned 20 deg she
    # may be manoeuvring, and A keeps clear until past the CPA.
    eng = OODEngine("open")
    s = ships(["A", "B"], [0, 6000], [0, 6000], [0, 270], [15, 15], ood=[True, False])
    assert eng.decide(0.0, s, contacts(s))[0].rules[0] == "colreg-crossing-starboard-give-way"
    s2 = ships(["A", "B"], [0, -2000], [0, 5000], [30, b_heading], [15, 15], ood=[True, False])
    s2["ordered_heading"][0] = 30.0
    c = contacts(s2)
    assert c["tcpa"][0] > 0 and c["cpa"][0] > DEFAULT_PARAMS["cpa_risk"]
    r = by_ship(eng.decide(1.0, s2, c))
    active = [f for f in eng.facts("encounter") if "(own A)" in f and "(state active)" in f]
    if clears:
        assert not active and r["A"].heading == pytest.approx(0.0, abs=0.1)
        assert r["A"].why.startswith("clear of B: resume course 000")
    else:
        assert active and "A" not in r


def test_stand_on_remembers_that_the_give_way_vessel_acted_when_her_cpa_dips_back_under_cpa_risk():
    # B crosses from A's port side and gives way: 40° to starboard at 40 s (CPA 3,200 yd), then back
    # to 18° off her first course at 200 s, which leaves a CPA of 1,940 yd, just under cpa-risk, with
    # TCPA running down through tcpa-stand-on.  She is taking action (Rule 17 a ii): A keeps her
    # course and speed -- she does not forget B's turn when the CPA opened for a while and judge
    # her afresh from the course that turn left her on (lake seeds 11311, 11429, 11456).
    eng = OODEngine("open")
    s = ships(["A", "B"], [0, -7000], [0, 7000], [0, 90], [15, 15], ood=[True, False])
    acted = []
    for k in range(650):
        t = float(k)
        s["heading"][1] = s["ordered_heading"][1] = 90.0 if t < 40 else (130.0 if t < 200 else 108.0)
        acted += [o for o in eng.decide(t, s, contacts(s)) if o.ship == "A"]
        for i in range(2):
            h, v = np.radians(s["heading"][i]), s["speed"][i] * KNOT_IN_YDS
            s["x"][i] += v * np.sin(h)
            s["y"][i] += v * np.cos(h)
    assert acted == [], [(o.rules, o.heading) for o in acted]
