"""Near-miss counting, situation classes and the Rule 14/15/17 scorers on hand-built tracks and orders."""

import numpy as np
import pytest

from oodsim.evaluate.colreg import named_vessel, score_encounters, tally
from oodsim.evaluate.tracks import classify, episodes, long_stops, longest_stop_s, near_misses, tracks_from_rows
from oodsim.units import heading_vector, kts_to_yds, norm180

SPEED = 15.0


def sail(ident, x, y, heading, orders=(), speed=SPEED, duration=1500, rate=2.0, cls="CG"):
    """1 Hz rows of a ship steering ordered courses at `rate` deg/s; orders = [(t, heading), ...]."""
    rows, ordered, pending = [], heading, sorted(orders)
    for k in range(duration + 1):
        t = float(k)
        while pending and pending[0][0] <= t:
            ordered = pending.pop(0)[1]
        heading = (heading + float(np.clip(norm180(ordered - heading), -rate, rate))) % 360.0
        rows.append((t, ident, cls, x, y, heading, speed))
        e, n = heading_vector(heading)
        x, y = x + e * kts_to_yds(speed), y + n * kts_to_yds(speed)
    return rows


def order(t, ship, heading, prev, why, rules=("colreg-avoid-steer",)):
    return {"t": t, "entity": ship, "kind": "order", "heading": heading % 360.0, "prev_heading": prev,
            "speed": SPEED, "prev_speed": SPEED, "rules": list(rules), "why": why}


def scores(rows, events, rule):
    encs = score_encounters(tracks_from_rows(rows), events, {r[1] for r in rows})
    assert len(encs) == 1, encs
    return encs[0], {s["ship"]: s for s in encs[0]["scores"][rule]}


def test_episodes_merge_short_gaps_only():
    mask = np.array([0, 1, 1, 0, 0, 1, 0, 1, 1], dtype=bool)
    assert episodes(mask) == [(1, 2), (5, 5), (7, 8)]
    assert episodes(mask, max_gap=1) == [(1, 2), (5, 8)]


def test_near_miss_counter_counts_two_episodes_of_one_pair():
    rows = []
    for k in range(300):  # B passes A at 300 yd, goes away, comes back to 200 yd; C stays 5,000 yd off
        t = float(k)
        rows.append((t, "A", "CG", 0.0, 0.0, 0.0, 0.0))
        dy = 2000.0 * np.cos(2 * np.pi * k / 300.0)  # zero at k = 75 and 225
        rows.append((t, "B", "CV", 300.0 if k < 150 else 200.0, dy, 0.0, 10.0))
        rows.append((t, "C", "AOR", 5000.0, 0.0, 0.0, 0.0))
    found = near_misses(tracks_from_rows(rows), 500.0)
    assert len(found) == 2
    assert {(m["a"], m["b"]) for m in found} == {("A", "B")}
    assert [round(m["min_range_yd"]) for m in found] == [300, 200]


def test_long_stops_are_ten_minutes_under_one_knot_of_the_ships_asked_about():
    rows = []
    for k in range(2000):  # A: 15 kt, stopped 300-1000 s (700 s), under way, 0.5 kt 1500-1590 s;
        t = float(k)       # B: dead in the water all run (not an OOD ship: not asked about)
        a = 0.0 if 300 <= k < 1000 else (0.5 if 1500 <= k < 1590 else 15.0)
        rows.append((t, "A", "CG", 0.0, 0.0, 0.0, a))
        rows.append((t, "B", "CV", 9000.0, 0.0, 0.0, 0.0))
    tr = tracks_from_rows(rows)
    stops = long_stops(tr, ["A"], 1.0, 600.0)
    assert [(s["id"], s["t_start"], s["t_end"]) for s in stops] == [("A", 300.0, 999.0)]
    assert longest_stop_s(tr, ["A"]) == 699.0
    assert long_stops(tr, ["A"], 1.0, 700.0) == [] and len(long_stops(tr, ["A", "B"], 1.0, 600.0)) == 2


@pytest.mark.parametrize("rel_ab, rel_ba, expected", [
    (0.0, 0.0, "head-on"), (45.0, 315.0, "crossing-starboard"), (315.0, 45.0, "crossing-port"),
    (5.0, 180.0, "overtaking"), (180.0, 5.0, "overtaken"), (180.0, 180.0, "none")])
def test_classify_from_relative_bearing_and_target_angle(rel_ab, rel_ba, expected):
    assert classify(rel_ab, rel_ba) == expected


def test_named_vessel_reads_the_contact_from_why():
    assert named_vessel({"why": "meeting: ALPHA bearing 000° rel, 11,981 yd, CPA 0 yd in 11.8 min → alter"}) == "ALPHA"
    assert named_vessel({"why": "clear of CV-63: resume goal, steer 000 at 15.0 kt"}) == "CV-63"
    assert named_vessel({"why": "shore 1,000 yd ahead (limit 1,500 yd)"}) is None
    assert named_vessel({}) is None


# head-on: A north from (0, -8000), B south from (0, 8000); risk from t ~ 237 s (range < 12,000)
HEAD_ON_WHY = "meeting: {} bearing 000° rel, 11,000 yd, CPA 0 yd in 10.8 min → alter to starboard, steer {:03.0f}"


def test_rule14_head_on_starboard_passes_port_fails():
    good = sail("A", 0, -8000, 0, [(260, 30)]) + sail("B", 0, 8000, 180, [(260, 210)])
    ev = [order(260, "A", 30, 0, HEAD_ON_WHY.format("B", 30), ("colreg-meeting-detect", "colreg-avoid-steer")),
          order(260, "B", 210, 180, HEAD_ON_WHY.format("A", 210), ("colreg-meeting-detect", "colreg-avoid-steer"))]
    enc, sc = scores(good, ev, "rule14")
    assert enc["situation"] == "head-on"
    assert sc["A"]["outcome"] == "pass" and sc["B"]["outcome"] == "pass"
    bad = sail("A", 0, -8000, 0, [(260, 330)]) + sail("B", 0, 8000, 180, [(260, 210)])
    ev[0] = order(260, "A", 330, 0, HEAD_ON_WHY.format("B", 330), ("colreg-meeting-detect", "colreg-avoid-steer"))
    _, sc = scores(bad, ev, "rule14")
    assert sc["A"]["outcome"] == "fail" and "port" in sc["A"]["detail"]
    assert sc["B"]["outcome"] == "pass"


def test_rule14_shore_turn_to_port_is_excused():
    rows = sail("A", 0, -8000, 0, [(260, 330)]) + sail("B", 0, 8000, 180, [(260, 210)])
    ev = [order(260, "A", 330, 0, "shore 1,000 yd ahead (limit 1,500 yd) → steer 330", ("shore-ahead-near-flag",)),
          order(260, "B", 210, 180, HEAD_ON_WHY.format("A", 210))]
    _, sc = scores(rows, ev, "rule14")
    assert sc["A"]["outcome"] == "excused"


# crossing: G north from (0, -6000) sees S (west from (6000, 0)) on her starboard bow: G gives way
CROSS_WHY = "crossing: S bearing 045° rel, 8,000 yd, CPA 0 yd in 11.0 min → give way, steer {:03.0f} to pass astern"


def test_rule15_give_way_passing_astern_passes_crossing_ahead_fails():
    astern = sail("G", 0, -6000, 0, [(60, 90)]) + sail("S", 6000, 0, 270)
    enc, sc = scores(astern, [order(60, "G", 90, 0, CROSS_WHY.format(90))], "rule15")
    assert (enc["situation"], enc["give_way"], enc["stand_on"]) == ("crossing-starboard", "G", "S")
    assert sc["G"]["outcome"] == "pass"
    ahead = sail("G", 0, -6000, 0, [(60, 330)]) + sail("S", 6000, 0, 270)
    _, sc = scores(ahead, [order(60, "G", 330, 0, CROSS_WHY.format(330))], "rule15")
    assert sc["G"]["outcome"] == "fail" and "ahead" in sc["G"]["detail"]


def test_rule15_crossing_ahead_of_a_stand_on_ship_that_turned_is_excused():
    # the same port turn of G as above, but S turns 45° to port at t=200 s: her new course line, not
    # G, puts the crossing ahead of her
    rows = sail("G", 0, -6000, 0, [(60, 330)]) + sail("S", 6000, 0, 270, [(200, 225)])
    _, sc = scores(rows, [order(60, "G", 330, 0, CROSS_WHY.format(330))], "rule15")
    assert sc["G"]["outcome"] == "excused" and "after she had turned" in sc["G"]["detail"]


def test_rule17_stand_on_holds_or_acts_late_passes_early_or_to_port_fails():
    def case(t_act, new_heading):
        rows = sail("G", 0, -6000, 0) + sail("S", 6000, 0, 270, [(t_act, new_heading)] if t_act else [])
        ev = [] if not t_act else [order(t_act, "S", new_heading, 270,
                                         f"crossing: G bearing 315° rel, 4,000 yd, CPA 0 yd in 6.0 min → stand-on "
                                         f"vessel acts (Rule 17), steer {new_heading:03.0f} to starboard",
                                         ("colreg-crossing-port-stand-on", "colreg-stand-on-act-starboard"))]
        enc, sc = scores(rows, ev, "rule17")
        assert (enc["give_way"], enc["stand_on"]) == ("G", "S")
        return sc["S"]
    assert case(None, 0)["outcome"] == "pass"  # held course and speed
    late = case(450, 330)  # TCPA about 260 s < 420 s, G has not turned: she must act, to starboard
    assert late["outcome"] == "pass", late
    early = case(100, 330)  # TCPA about 610 s: too early
    assert early["outcome"] == "fail" and "too early" in early["detail"]
    port = case(450, 210)  # to port for a vessel on her own port side (Rule 17 c)
    assert port["outcome"] == "fail" and "port" in port["detail"]


def test_rule17_stand_on_acting_after_give_way_acted_fails():
    rows = sail("G", 0, -6000, 0, [(60, 90)]) + sail("S", 6000, 0, 270, [(300, 330)])
    ev = [order(60, "G", 90, 0, CROSS_WHY.format(90)),
          order(300, "S", 330, 270, "crossing: G bearing 315° rel, 3,000 yd, CPA 100 yd in 4 min → stand-on acts")]
    encs = score_encounters(tracks_from_rows(rows), ev, {"G", "S"})
    r17 = [s for e in encs for s in e["scores"]["rule17"]]
    assert r17 and r17[0]["outcome"] == "fail"
    t = tally(encs)
    assert t["rule17"]["fail"] == 1 and t["rule15"]["pass"] == 1


def test_rule17_an_early_action_while_she_gives_way_to_a_third_vessel_is_excused():
    # S stands on for G (G on her port side, CPA at 778 s) and gives way to H (H crossing from her
    # starboard bow, CPA at 389 s).  Her turn at 100 s is too early for G alone, but Rule 17 does not
    # relieve her of her duty to H: excused, naming H; without H the same turn fails.
    why = "crossing: G bearing 315° rel, 8,000 yd, CPA 0 yd in 11 min → plan: 30° to starboard"
    gs = sail("G", 0, -6000, 0) + sail("S", 6000, 0, 270, [(100, 300)])
    ev = [order(100, "S", 300, 270, why, ("colreg-crossing-starboard-give-way", "colreg-plan"))]
    _, alone = scores(gs, ev, "rule17")
    assert alone["S"]["outcome"] == "fail" and "too early" in alone["S"]["detail"]
    encs = score_encounters(tracks_from_rows(gs + sail("H", 3000, 3000, 180)), ev, {"G", "S", "H"})
    r17 = {(e["stand_on"], e["give_way"]): s for e in encs for s in e["scores"]["rule17"]}
    assert r17[("S", "G")]["outcome"] == "excused", r17
    assert "giving way to H" in r17[("S", "G")]["detail"]


def test_risk_that_returns_before_the_closest_approach_continues_the_encounter():
    # G gives way to S (60° to starboard at 30 s: CPA ~4,000 yd, no risk), comes back to her course
    # at 250 s while the two still close: the risk returns (CPA ~1,800 yd) after a lapse of minutes.
    # One encounter from the first onset (the roles and the give-way ship's first order are those
    # of then), not a second one read afresh from the geometry her turns made.
    rows = sail("G", 0, -6000, 0, [(30, 60), (250, 0)]) + sail("S", 6000, 0, 270)
    ev = [order(30, "G", 60, 0, CROSS_WHY.format(60)), order(250, "G", 0, 60, CROSS_WHY.format(0))]
    enc, sc = scores(rows, ev, "rule8")
    assert enc["t_onset"] == 0.0 and (enc["give_way"], enc["stand_on"]) == ("G", "S")
    assert sc["G"]["outcome"] == "pass" and sc["G"]["t"] == 30.0


def test_a_plan_order_belongs_to_every_encounter_its_why_lists():
    # G meets S head-on; her plan weighs a third vessel H too and names H first ("crossing: H (hold);
    # meeting: S (head-on) → plan: ...").  The plan's 60° starboard turn is her first alteration in
    # the meeting (Rule 14 pass), not a later transit turn to port (imazu-13).
    rows = sail("G", 0, -6000, 0, [(60, 60), (400, 320)]) + sail("S", 0, 6000, 180)
    plan = order(60, "G", 60, 0, "crossing: H (hold); meeting: S (head-on) → plan: 60° to starboard, steer 060",
                 ("colreg-crossing-port-stand-on", "colreg-meeting-detect", "colreg-plan"))
    transit = order(400, "G", 320, 60, "transit: goal bears 320, 9,000 yd → steer 320", ("transit-goal-steer",))
    enc, sc = scores(rows, [plan, transit], "rule14")
    assert enc["situation"] == "head-on"
    assert sc["G"]["outcome"] == "pass" and sc["G"]["t"] == 60.0, sc


@pytest.mark.parametrize("x0, outcome", [(-500.0, "excused"), (-1500.0, "fail")])
def test_rule15_a_give_way_ship_already_on_the_stand_on_ships_course_line_may_cross_it(x0, outcome):
    # G (a carrier, tactical diameter ~1,400 yd) is 4,000 yd ahead of S and crosses S's course line
    # from her port side, S on G's starboard quarter.  500 yd off that line at the onset, no turn of
    # hers keeps her off it (Rule 15: "if the circumstances of the case admit"); 1,500 yd off, one does.
    rows = sail("G", x0, 0, 100, speed=10.0, cls="CV") + sail("S", 0, -4000, 0)
    enc, sc = scores(rows, [], "rule15")
    assert (enc["give_way"], enc["stand_on"]) == ("G", "S")
    assert sc["G"]["outcome"] == outcome and "ahead of her" in sc["G"]["detail"], sc
