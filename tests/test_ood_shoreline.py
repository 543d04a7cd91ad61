"""Shoreline and zone rules (shoreline.clp, zones.clp): turn away from the shore, toward open water."""

import numpy as np
import pytest

from oodsim.ood import BIG, DEFAULT_PARAMS, OODEngine
from test_ood_support import ships

LIMIT = DEFAULT_PARAMS["gnct_factor"] * 1000.0  # get-no-closer-than of a ship with a 1,000-yd tactical diameter


@pytest.fixture
def eng():
    return OODEngine("lake")


def one(heading=0.0, ordered=None, td=1000.0):
    return ships(["CG-52"], [0.0], [0.0], [heading], [15.0],
                 ordered_heading=[heading if ordered is None else ordered], tactical_diameter=[td])


def shore(ahead=1000.0, port=BIG, stbd=BIG, fwd=None):
    """Shore ahead at `ahead` yd; clear ranges on the port/starboard rays (same at 30/60/90)."""
    clear = np.array([[port, port, port, stbd, stbd, stbd]], dtype=float)
    return dict(ahead_range=[ahead], fwd_range=[ahead if fwd is None else fwd], fwd_rel_bearing=[0.0],
                clear=clear, nearest_range=[min(ahead, port, stbd)])


def turn(old, new):
    """Signed turn old -> new, deg (+ = starboard)."""
    return (new - old + 180.0) % 360.0 - 180.0


def zone(name, rel=0.0, d=0.0, f=0.0):
    return dict(name=[name], center_rel_bearing=[rel], beacon_d_true_bearing=[d],
                beacon_f_true_bearing=[f])


def test_shore_ahead_turns_toward_the_open_side(eng):
    o = eng.decide(0.0, one(), shore=shore(ahead=1000.0, port=300.0))
    assert [(x.ship, x.heading) for x in o] == [("CG-52", 30.0)]
    assert o[0].rules == ["shore-ahead-near-flag", "shore-near-steer-open-side"]
    assert f"shore 1,000 yd ahead (limit {LIMIT:,.0f} yd)" in o[0].why
    o = OODEngine("lake").decide(0.0, one(), shore=shore(ahead=1000.0, stbd=300.0))
    assert o[0].heading == 330.0  # starboard side blocked: port


def test_open_side_turns_wider_when_the_30_degree_ray_is_blocked(eng):
    sh = shore(ahead=900.0, port=200.0)
    sh["clear"][0, 3] = 1600.0  # 030 rel not clear beyond the need (3,000 yd), 060 open
    assert eng.decide(0.0, one(), shore=sh)[0].heading == 60.0
    # 030 rel blocked inside where her path turned 60 crosses it (1.3 x 1.2 TD): her path does not
    # reach the 60-degree ray, however open; the least turn
    sh["clear"][0, 3] = 800.0
    assert OODEngine("lake").decide(0.0, one(), shore=sh)[0].heading == 30.0


def test_no_order_when_the_shore_is_beyond_get_no_closer_than(eng):
    assert eng.decide(0.0, one(), shore=shore(ahead=1.05 * LIMIT), zones=zone("I", rel=90.0)) == []
    assert eng.facts("shore-near") == []


def test_get_no_closer_than_scales_with_tactical_diameter(eng):
    assert eng.decide(0.0, one(td=1000.0), shore=shore(ahead=1.05 * LIMIT)) == []
    assert OODEngine("lake").decide(0.0, one(td=1600.0), shore=shore(ahead=1.05 * LIMIT)) != []  # 1.6 x LIMIT


def test_zone_one_turns_a_third_of_the_centre_relative_bearing(eng):
    o = eng.decide(0.0, one(heading=100.0), shore=shore(), zones=zone("I", rel=-90.0))
    assert o[0].heading == pytest.approx(70.0)  # 100 + (-90)/3
    assert o[0].rules == ["shore-ahead-near-flag", "zone-open-water-propose-centre",
                          "shore-near-steer-proposal"]
    assert "zone I centre 270° rel, turn 30° left" in o[0].why


def test_zone_turn_into_land_takes_the_open_side_instead(eng):
    o = eng.decide(0.0, one(), shore=shore(port=400.0), zones=zone("II", rel=-120.0))
    assert turn(0.0, o[0].heading) > 0.0  # the zone said 320 (port), but port is land: starboard
    assert o[0].rules[-1] == "shore-near-steer-open-side"


def test_channel_zone_four_heading_000_steers_at_beacon_d(eng):
    o = eng.decide(0.0, one(heading=0.0), shore=shore(port=1.2 * LIMIT, stbd=1.2 * LIMIT),
                   zones=zone("IV", d=20.0, f=200.0))
    assert o[0].heading == pytest.approx(20.0)
    assert "zone-channel-propose-beacon-d" in o[0].rules
    assert "beacon D bears 020" in o[0].why


def test_channel_zone_five_heading_200_steers_at_beacon_f(eng):
    o = eng.decide(0.0, one(heading=200.0), shore=shore(), zones=zone("V", d=20.0, f=215.0))
    assert o[0].heading == pytest.approx(215.0)
    assert "zone-channel-propose-beacon-f" in o[0].rules


def test_already_turning_toward_open_water_gives_no_new_order(eng):
    # ordered 040 while heading 000: she is turning to starboard already
    assert eng.decide(0.0, one(heading=0.0, ordered=40.0), shore=shore(port=300.0)) == []


def test_collision_outranks_the_shore(eng):
    s = ships(["A", "B"], [0, 6000], [0, 6000], [0, 270], [15, 15], ood=[True, False])
    from test_ood_support import contacts
    sh = dict(ahead_range=[1000.0, BIG], fwd_range=[1000.0, BIG], fwd_rel_bearing=[0.0, 0.0])
    o = eng.decide(0.0, s, contacts(s), shore=sh)
    assert o[0].rules[-1] == "colreg-avoid-steer"


def test_shore_facts_go_when_shore_data_goes(eng):
    eng.decide(0.0, one(), shore=shore(port=300.0))
    assert len(eng.facts("shore")) == 1 and len(eng.facts("shore-near")) == 1
    eng.decide(1.0, one(), shore=None)
    assert eng.facts("shore") == [] and eng.facts("shore-near") == [] and eng.facts("intent") == []


def test_imminent_grounding_outranks_collision_avoidance():
    from test_ood_support import contacts

    eng = OODEngine("lake")
    # A must give way to B (crossing from starboard, her avoiding turn is to starboard) ...
    s = ships(["A", "B"], [0, 4000], [0, 4000], [0, 270], [15, 15], ood=[True, False],
              tactical_diameter=[1000.0, 1000.0])
    c = contacts(s)
    far = shore(ahead=BIG)
    far = {k: np.concatenate([v, v]) if k != "clear" else np.vstack([v, v]) for k, v in far.items()}
    assert "colreg-crossing-starboard-give-way" in eng.decide(0.0, s, c, shore=far)[0].rules
    # ... but with the shore 0.4 x get-no-closer-than ahead and open only to port, the shore wins
    eng = OODEngine("lake")
    near = shore(ahead=0.4 * LIMIT, stbd=200.0)
    near = {k: np.concatenate([v, far[k][1:]]) if k != "clear" else np.vstack([v, far[k][1:]])
            for k, v in near.items()}
    o = eng.decide(0.0, s, c, shore=near)
    assert o[0].rules[-1] == "shore-near-steer-open-side" and turn(0.0, o[0].heading) < 0.0  # port, not COLREG's starboard


def test_a_channel_beacon_across_the_island_is_not_taken(eng):
    # zone V, heading 320: the seed steers at beacon F (bearing 290) -- but the shore on that side
    # (the island) is 400 yd off, so the ship turns to the open side instead
    o = eng.decide(0.0, one(heading=320.0), shore=shore(ahead=700.0, port=400.0),
                   zones=zone("V", d=140.0, f=290.0))
    assert o[0].rules[-1] == "shore-near-steer-open-side" and 0 < (o[0].heading - 320.0) % 360 < 180


def test_a_shore_turn_under_way_is_not_reversed(eng):
    # a shore rule turns her right (port side blocked) ...
    first = eng.decide(0.0, one(heading=0.0), shore=shore(ahead=1000.0, port=300.0))
    assert turn(0.0, first[0].heading) > 0.0
    # ... and while that turn is under way a zone proposal to the left is not taken
    o = eng.decide(1.0, one(heading=5.0, ordered=first[0].heading), shore=shore(ahead=1000.0),
                   zones=zone("I", rel=-120.0))
    assert o == []


def test_a_turn_toward_the_shore_from_another_rule_is_overridden(eng):
    # turning left (ordered 300 from 000, e.g. resuming a course) with the shore near and open to
    # starboard: the shore rules do turn her to starboard -- only their own turns are not reversed
    o = eng.decide(0.0, one(heading=0.0, ordered=300.0), shore=shore(ahead=1000.0, port=300.0))
    assert o and o[0].rules[-1] == "shore-near-steer-open-side" and turn(0.0, o[0].heading) > 0.0


def test_close_to_the_shore_the_open_side_beats_the_zone_proposal(eng):
    # shore 0.3 x limit ahead, port open far, starboard open: the zone says a big left turn
    o = eng.decide(0.0, one(heading=0.0), shore=shore(ahead=0.3 * LIMIT, port=BIG, stbd=BIG),
                   zones=zone("V", d=220.0, f=290.0))
    assert o[0].rules[-1] == "shore-near-steer-open-side"


# The oiler (tactical diameter 820 yd: limit 1,640, open beyond 2,460 yd) southbound along the west
# shore of Roy's Lake meets the island's NW tip (lake seed 4 grounded her there; scenario
# lake-island-tip).  Clear ranges (yd) at -90, -60, -30, +30, +60, +90 relative, as she saw them.
AOR_TD = 820.0


def rays(p90, p60, p30, s30, s60, s90, ahead, fwd, fwd_rel=0.0):
    return dict(ahead_range=[ahead], fwd_range=[fwd], fwd_rel_bearing=[fwd_rel],
                clear=np.array([[p90, p60, p30, s30, s60, s90]], dtype=float),
                nearest_range=[min(ahead, fwd, p90, p60, p30, s30, s60, s90)])


# The oiler's steady swing at 15 kt with the helm over: her turning circle, u / (TD / 2) (deg/s).
AOR_SWING = -np.degrees(15.0 * 0.5626 / (0.5 * AOR_TD))


def test_a_shore_turn_whose_ordered_heading_closes_on_the_shore_is_widened(eng):
    # a shore turn to port, 168 -> 078 (starboard blocked, her whole turn to port fits) ...
    first = eng.decide(0.0, one(heading=168.3, td=AOR_TD),
                       shore=rays(BIG, 1200.0, 1200.0, 300.0, 300.0, 300.0, ahead=1000.0, fwd=1000.0))
    assert first[0].heading == pytest.approx(78.3)  # the state below is built on it (the port beam: the one open ray)
    # ... half-way round (126.8), swinging on her circle, the island tip is 662 yd on the port 30-deg
    # ray and 1,248 yd on the 60 (the ray nearest 078) and 807 yd ahead: 078 leads onto it.  The old
    # rules kept 078 (turning the right way: no new order) and she grounded; now the turn is widened.
    o = eng.decide(1.0, swinging(AOR_SWING, heading=126.8, ordered=78.3, speed=15.0),
                   shore=rays(BIG, 1248.0, 662.0, 4431.0, 2923.0, 2088.0, ahead=807.0, fwd=662.0, fwd_rel=324.0))
    assert len(o) == 1 and o[0].rules[-1] == "shore-near-steer-open-side"
    # widened: on to port past 078 (keeping 078 was the grounding)
    assert turn(126.8, o[0].heading) < turn(126.8, 78.3) < 0.0


def test_a_shore_turn_toward_open_water_is_kept(eng):
    # the same turn with the ray nearest 078 (port 60) clear: no new order
    eng.decide(0.0, one(heading=168.3, td=AOR_TD),
               shore=rays(BIG, 1200.0, 1200.0, 300.0, 300.0, 300.0, ahead=1000.0, fwd=1000.0))
    o = eng.decide(1.0, swinging(AOR_SWING, heading=126.8, ordered=78.3, speed=15.0),
                   shore=rays(BIG, BIG, 662.0, 4431.0, 2923.0, 2088.0, ahead=807.0, fwd=662.0, fwd_rel=324.0))
    assert o == []


# Corners (lake seeds 3, 9, 11 with the island-tip change): the side with the longest ray may not
# hold her turning path: a run of about half a TD before the circle (advance 0.96 TD), which
# crosses the 30/60/90-degree rays at 1.1, 1.15 and 1.0 TD (turn-fits).
def test_the_open_side_is_the_one_her_turning_circle_fits(eng):
    # starboard has the longest ray (030: 3,000 yd) but is shut in at 060/090 (a corner); port
    # holds an 820-yd TD's path (rays over 1.2 x TD x 1.1/1.15/1.0): turn to port, the whole 90 degrees
    o = eng.decide(0.0, one(heading=0.0, td=AOR_TD),
                   shore=rays(1500.0, 1200.0, 1100.0, 3000.0, 600.0, 500.0, ahead=1000.0, fwd=1000.0))
    assert len(o) == 1 and o[0].rules[-1] == "shore-near-steer-open-side"
    assert turn(0.0, o[0].heading) < 0.0 and o[0].speed == 15.0  # port, not the longest ray's side; her speed kept


def test_shore_inside_her_advance_and_no_turn_fits_takes_way_off(eng):
    # 400 yd ahead (< 0.75 x TD = 615 yd) and no side holds her circle: turn 90 and stop (Rule 8 e)
    o = eng.decide(0.0, one(heading=0.0, td=AOR_TD),
                   shore=rays(700.0, 600.0, 500.0, 500.0, 600.0, 800.0, ahead=400.0, fwd=400.0))
    assert len(o) == 1 and o[0].speed == 0.0 and o[0].heading == pytest.approx(90.0)
    assert "does not fit: stop" in o[0].why
    # inside her advance but her path fits to starboard: the whole 90 degrees, no stop
    o = OODEngine("lake").decide(0.0, one(heading=0.0, td=AOR_TD),
                                 shore=rays(300.0, 300.0, 300.0, 1100.0, 1200.0, 1200.0, ahead=400.0, fwd=400.0))
    assert o[0].heading == pytest.approx(90.0) and o[0].speed == 15.0


# The island's NW corner (lake seeds 4, 6 and 28; scenario lake-island-corner): the oiler heading
# 147 between the west shore and the island, the corner 1,000 yd on her port bow (303 rel).  Both
# turning circles fit; the longest ray is the port beam's (past the corner, along the island's
# face), so the old rules turned her 90 to port, across the corner, and her advance put her on it.
def test_both_circles_fitting_she_turns_away_from_the_near_point_on_the_bow(eng):
    o = eng.decide(0.0, one(heading=146.8, td=AOR_TD),
                   shore=rays(BIG, 1200.0, 1118.0, 2981.0, 2009.0, 1259.0, ahead=5557.0, fwd=1000.0,
                              fwd_rel=303.0))
    assert len(o) == 1 and o[0].rules == ["shore-flank-near-flag", "shore-near-steer-open-side"]
    assert turn(146.8, o[0].heading) > 0.0 and "to starboard" in o[0].why  # away from the point (303 rel)


def test_a_near_point_dead_ahead_or_beyond_the_limit_leaves_the_side_to_the_rays(eng):
    # the same rays with the point within shore-away-min-rel of the bow, or beyond the limit: the
    # side with the longest ray (port), as before
    for fwd, rel in ((1000.0, 358.0), (1.05 * 2 * AOR_TD, 303.0)):
        o = OODEngine("lake").decide(0.0, one(heading=146.8, td=AOR_TD),
                                     shore=rays(BIG, 1200.0, 1118.0, 2981.0, 2009.0, 1259.0, ahead=5557.0,
                                                fwd=fwd, fwd_rel=rel))
        assert turn(146.8, o[0].heading) < 0.0  # port: the side of the longest ray


CV_TD = 1392.2  # the carrier's tactical diameter as the rules get it (get-no-closer-than 2,784 yd)


# The carrier at 7.5 kt heading 272 for the channel mouth south of the island, its SE tip 1,377 yd
# on her starboard bow (29.5 rel): the rays of lake seed 82 at t = 3,828 s.  The old test (a circle
# from where she is) called starboard open -- 0.6 TD needed on the 30-degree ray, 1,405 yd there --
# and she turned onto the tip.  Her real path needs 1.1 x 1.2 TD = 1,838 yd on that ray: neither side
# holds it, so she turns away from the tip, to port -- 30 degrees, toward her port ray with the most
# water (2,866 yd; reachable-turn), not the whole 90 onto the shore 1,582 yd on her port beam.
def test_the_carrier_does_not_turn_toward_a_point_her_advance_reaches(eng):
    o = eng.decide(0.0, one(heading=271.8, td=CV_TD),
                   shore=rays(1582.0, 1929.0, 2866.0, 1405.0, 1582.0, BIG, ahead=5191.0, fwd=1377.0,
                              fwd_rel=29.5))
    assert len(o) == 1 and o[0].rules == ["shore-bow-near-flag", "shore-near-steer-open-side"]
    assert -90.0 < turn(271.8, o[0].heading) < 0.0 and "to port" in o[0].why  # not the tip, not the whole 90


# Groundings found by `oodsim eval lake`, kept as deterministic scenarios: lake-island-tip (the old
# rules grounded her on the island's tip at t = 209 s), lake-island-corner (turned to port onto the
# NW corner at t = 214 s), lake-colreg-shoal (COLREG kept the helm, heading for the NE shore, until
# the shore was half the limit ahead: aground at t = 504 s).
@pytest.mark.parametrize("scenario", ["lake-island-tip", "lake-island-corner", "lake-colreg-shoal",
                                      "lake-cv-channel-mouth"])
def test_grounding_scenarios_found_by_eval_no_longer_ground(run_summary, scenario):
    s = run_summary(scenario)
    assert s["complete"] and s["groundings"] == 0 and s["sim_seconds"] == 600.0


# A ship already swinging is on her circle (swing-fits, turn-rate slot of the ship fact): the oiler
# swinging to starboard at 0.69 deg/s for COLREG (give way to the carrier, steer 050) past the island's
# SE tip, lake seed 48 at t = 1,582 s: the shore 815 yd ahead (inside the emergency distance), the
# nearest point 780 yd 5.5 degrees on her starboard bow, 1,220 yd on the 30-degree ray and open beyond
# on the 60 and 90.  The old rules turned her away from the point, to port, against her swing, and her
# swing carried her onto the island (aground at t = 1,703 s).
def swinging(rate, heading=335.6, ordered=50.2, speed=11.6, td=AOR_TD):
    s = one(heading=heading, ordered=ordered, td=td)
    s["speed"], s["ordered_speed"], s["turn_rate"] = np.array([speed]), np.array([speed]), np.array([rate])
    return s


SEED48_RAYS = dict(p90=2473.0, p60=4823.0, p30=2202.0, s30=1220.0, s60=BIG, s90=BIG, ahead=815.0, fwd=780.0,
                   fwd_rel=5.5)


def test_a_ship_swinging_clear_of_the_shore_is_not_turned_back(eng):
    o = eng.decide(0.0, swinging(0.69), shore=rays(**SEED48_RAYS))
    assert o == []  # she keeps swinging to 050: the shore turn on her side (60 to starboard) is inside it
    # the same picture on a steady heading (or barely swinging): away from the point, to port, as before
    for rate in (0.0, 0.1):
        o = OODEngine("lake").decide(0.0, swinging(rate), shore=rays(**SEED48_RAYS))
        assert len(o) == 1 and o[0].rules[-1] == "shore-near-steer-open-side" and "to port" in o[0].why
    # swinging to starboard while ordered to port (easing a swing the other way): not her side
    o = OODEngine("lake").decide(0.0, swinging(0.69, ordered=300.0), shore=rays(**SEED48_RAYS))
    assert o == [] or "to port" in o[0].why


def test_swing_fits_is_her_circle_from_where_she_is(eng):
    def fits(side, rate, s30, speed=11.6):
        return str(eng.eval(f"(swing-fits {side} {rate} {speed} {BIG} {BIG} {BIG} {s30} {BIG} {BIG})")) == "TRUE"
    # R = 11.6 kt * 0.5626 / 0.69 deg/s = 542 yd; the 30-degree ray must clear 1.2 * 2R * 0.5 = 650 yd
    assert fits(1, 0.69, 700.0) and not fits(1, 0.69, 600.0)
    assert not fits(-1, 0.69, 700.0)  # swinging to starboard: no port circle
    assert not fits(1, 0.2, 5000.0)  # under shore-swing-min-rate: not in her turn yet
    assert not fits(1, 0.35, 1200.0)  # half the rate, twice the radius: 1,300 yd needed


# A stale shore-turn memory (lake seed 95): the carrier's shore turn to 272 at t = 3,964 s was still
# remembered at t = 4,985 s, when she was finishing a COLREG resume to 272 (heading 278.5), the island's
# NE face 1,207 yd on her port bow.  not-reversing took the resume for that shore turn and turned her
# 90 degrees to port, onto the island.  Now any other rule's order forgets the shore turn
# (shore-turn-memory), and the open side is the one whose turn fits: starboard.
CV95_RAYS = dict(p90=5432.0, p60=1270.0, p30=1330.0, s30=BIG, s60=BIG, s90=BIG, ahead=BIG, fwd=1207.0, fwd_rel=318.0)


def test_finishing_a_resume_toward_the_island_she_turns_to_the_side_that_fits(eng):
    o = eng.decide(0.0, swinging(-0.2, heading=278.5, ordered=272.3, speed=14.8, td=CV_TD), shore=rays(**CV95_RAYS))
    assert len(o) == 1 and turn(278.5, o[0].heading) > 0.0 and "to starboard" in o[0].why  # the old: 90 to port


def test_an_order_from_another_rule_forgets_the_shore_turn(eng):
    eng.decide(0.0, one(heading=0.0, td=AOR_TD), shore=shore(ahead=1000.0, stbd=300.0))
    assert len(eng.facts("shore-turn")) == 1
    s = one(heading=270.0, ordered=270.0, td=AOR_TD)
    s.update(has_goal=np.array([True]), goal_x=np.array([10000.0]), goal_y=np.array([0.0]))
    o = eng.decide(1.0, s)  # no shore facts: the transit rules steer for the goal (east)
    assert o and o[0].rules[-1].startswith("transit-")
    assert eng.facts("shore-turn") == []


def _run_folder(oodsim_cmd, out, scenario):
    import csv
    import json
    import subprocess
    res = subprocess.run([*oodsim_cmd, "run", scenario, "--out", str(out), "--quiet"], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout.strip().splitlines()[-1])
    events = [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines() if line.strip()]
    tracks = list(csv.DictReader((out / "tracks.csv").open()))
    return summary, events, tracks


# Swings carried onto the island by a shore turn against them (lake seeds 48 and 69): she now completes
# the turn she is swinging into.  Both grounded with the old rules (at t = 352 s and t = 340 s).
@pytest.mark.parametrize("scenario, ship", [("lake-cv-swing-island-south", "CV-63")])
def test_a_swing_past_the_island_is_completed_not_reversed(oodsim_cmd, tmp_path, scenario, ship):
    summary, events, tracks = _run_folder(oodsim_cmd, tmp_path / "run", scenario)
    assert summary["complete"] and summary["groundings"] == 0 and summary["collisions"] == 0
    orders = [e for e in events if e["kind"] == "order" and e["entity"] == ship]
    give_way = next(e for e in orders if e["rules"][0] == "colreg-crossing-starboard-give-way"
                    and e["rules"][-1] == "colreg-avoid-steer")
    course = give_way["heading"]  # the plan's course (its weights are tuned): a give-way to starboard
    assert turn(give_way["prev_heading"], course) > 0.0
    # she swings on to the give-way course: her swing to starboard is never reversed before she is on it
    hdg = [(float(r["t"]), float(r["heading"])) for r in tracks if r["id"] == ship and float(r["t"]) >= give_way["t"]]
    on_course = next(t for t, h in hdg if abs((h - course + 180.0) % 360.0 - 180.0) < 5.0)
    steps = [(h1 - h0 + 180.0) % 360.0 - 180.0 for (t0, h0), (t1, h1) in zip(hdg, hdg[1:]) if t1 <= on_course]
    assert len(steps) > 30 and min(steps) > -0.05
    assert not [e for e in orders if give_way["t"] < e["t"] < on_course and "to port" in e["why"]]


def test_no_shore_turn_to_port_against_her_swing_to_starboard(oodsim_cmd, tmp_path):
    # lake seed 48 (scenario lake-aor-swing-island-se): the oiler, swinging to starboard past the
    # island's SE tip, was turned to port against her swing and grounded (t = 352 s).  Her give-way
    # plan (colav-plan) is weighed against the chart now; whatever she does, no order to port may
    # come while she swings to starboard faster than shore-swing-min-rate.
    summary, events, tracks = _run_folder(oodsim_cmd, tmp_path / "run", "lake-aor-swing-island-se")
    assert summary["complete"] and summary["groundings"] == 0 and summary["collisions"] == 0
    hdg = {round(float(r["t"])): float(r["heading"]) for r in tracks if r["id"] == "AOR-1"}
    rate = {t: ((hdg[t] - hdg[t - 1] + 180.0) % 360.0 - 180.0) for t in hdg if t - 1 in hdg}
    # orders that turn her to port (a COLREG why also names the best turn "the other way": not an order)
    ports = [e for e in events if e["kind"] == "order" and e["entity"] == "AOR-1"
             and (e["heading"] - e["prev_heading"] + 180.0) % 360.0 - 180.0 < -1.0]
    assert ports and len(rate) > 400  # (she does turn to port for the shore, when not swinging)
    assert all(rate.get(int(e["t"]), 0.0) <= DEFAULT_PARAMS["shore_swing_min_rate"] for e in ports)


def test_a_shore_turn_ending_is_reversed_to_the_side_that_fits(eng):
    # shore-turn-ending (lake seed 36, scenario lake-aor-channel-west-pocket with the rules before
    # open-turn-most): a shore turn to starboard (153 -> 183) with 10 degrees to go, her starboard rays
    # now too short for her turn and the port side's long enough, is reversed to port at once; with
    # 20 degrees to go it is kept (not-reversing)
    def start(e):
        o = e.decide(0.0, swinging(0.0, heading=153.0, ordered=153.0, speed=12.0),
                     shore=rays(500.0, 500.0, 500.0, 2600.0, 2000.0, 1500.0, ahead=1500.0, fwd=1500.0))
        assert o[0].heading == pytest.approx(183.0) and len(e.facts("shore-turn")) == 1
    pocket = dict(p90=1500.0, p60=2000.0, p30=2600.0, s30=900.0, s60=900.0, s90=900.0, ahead=1200.0, fwd=1200.0)
    start(eng)
    o = eng.decide(1.0, swinging(0.1, heading=183.0 - 10.0, ordered=183.0, speed=12.0), shore=rays(**pocket))
    assert len(o) == 1 and "to port" in o[0].why and turn(173.0, o[0].heading) < 0.0
    e2 = OODEngine("lake")
    start(e2)
    o = e2.decide(1.0, swinging(0.1, heading=183.0 - 20.0, ordered=183.0, speed=12.0), shore=rays(**pocket))
    assert o == [] or "to starboard" in o[0].why


def test_a_shore_turn_is_the_smallest_clear_turn_her_path_reaches_else_the_ray_with_most_water(eng):
    def most(side, r30, r60, r90, need=2460.0, td=100.0):
        other = 100.0
        rs = (r90, r60, r30, other, other, other) if side < 0 else (other, other, other, r30, r60, r90)
        return float(eng.eval(f"(reachable-turn {side} {' '.join(str(r) for r in rs)} {need} {td})"))
    # a small ship (TD 100 yd) reaches every turn: the rays alone decide
    assert most(1, 2500.0, 3000.0, 3000.0) == 30.0  # the smallest turn whose ray is clear beyond the need
    assert most(-1, 1000.0, 2500.0, 3000.0) == -60.0
    assert most(1, 2314.0, 1475.0, 1238.0) == 30.0  # none clear: the ray with the most water (lake seed 21)
    assert most(-1, 1000.0, 1500.0, 1200.0) == -60.0
    assert most(1, 1000.0, 1000.0, 1200.0) == 90.0
    assert most(1, 1000.0, 1000.0, 1000.0) == 90.0  # a tie: the wider turn
    # the carrier: a ray clear beyond the need counts only where her turning path reaches it -- the
    # 90 when her whole turn fits (turn-fits), the 60 when her 30-degree ray clears her path turned
    # 60 (clears-turned-60); the 30 always (lake-5 seed 10427: 90 to port onto the island's NW corner)
    assert most(-1, 1809.0, 1396.0, BIG, need=3 * CV_TD, td=CV_TD) == -30.0
    assert most(1, 2154.0, 1317.0, BIG, need=3 * CV_TD, td=CV_TD) == 30.0
    assert most(1, 2500.0, BIG, 1000.0, need=3 * CV_TD, td=CV_TD) == 60.0  # her 30 ray clears her path turned 60
    assert most(1, 2000.0, 2000.0, BIG, need=3 * CV_TD, td=CV_TD) == 90.0  # her whole turn fits


# Lake seed 21 at t = 3,270 s (scenario lake-aor-channel-west-face-south at t = 120 s): the oiler at
# 12 kt steering 179 down the channel west of the island, its west face 807 yd on her port bow, 3,289 yd
# of water ahead.  Only the starboard turn fits (the port 60-degree ray has 893 yd), no starboard ray is
# clear beyond 1.5 x the limit (2,460 yd).  The old rules turned her the whole 90 degrees, onto the
# west shore 1,238 yd on her beam; the 30-degree ray has 2,314 yd.
SEED21_RAYS = dict(p90=1022.0, p60=893.0, p30=5786.0, s30=2314.0, s60=1475.0, s90=1238.0, ahead=3289.0, fwd=807.0,
                   fwd_rel=287.5)


def test_the_oiler_off_the_island_face_turns_toward_the_most_water_not_onto_the_far_shore(eng):
    o = eng.decide(0.0, swinging(0.0, heading=179.1, ordered=179.1, speed=12.0), shore=rays(**SEED21_RAYS))
    assert len(o) == 1 and o[0].rules == ["shore-bow-near-flag", "shore-near-steer-open-side"]
    most = max((SEED21_RAYS[f"s{a}"], float(a)) for a in (30, 60, 90))[1]  # no ray clear of the need: the most water
    assert "to starboard" in o[0].why and turn(179.1, o[0].heading) == pytest.approx(most) and most < 90.0
    assert o[0].speed == pytest.approx(12.0)  # no stop: a turn fits


# Lake seeds 21, 24 and 36 (the oiler in the channel west of the island): each grounded with the old
# open-side turn of 90 degrees toward the far shore.  She now turns toward the ray with the most water,
# is never told to stop (a turn always fits), and keeps at least her transfer (0.46 TD) off the shore.
@pytest.mark.parametrize("scenario", ["lake-aor-channel-west-face-south", "lake-aor-channel-west-face-north",
                                      "lake-aor-channel-west-pocket"])
def test_the_oiler_in_the_west_channel_keeps_room_to_turn(oodsim_cmd, tmp_path, scenario):
    from oodsim.sensing.shore import shore_ahead
    from oodsim.world.chart import load_chart
    summary, events, tracks = _run_folder(oodsim_cmd, tmp_path / "run", scenario)
    assert summary["complete"] and summary["groundings"] == 0 and summary["collisions"] == 0
    orders = [e for e in events if e["kind"] == "order" and e["entity"] == "AOR-1"]
    first = orders[0]
    assert first["rules"] == ["shore-bow-near-flag", "shore-near-steer-open-side"] and "turn 30°" in first["why"]
    # the shore rules never stop her (a turn always fits); the COLREG plan may take way off for a contact
    assert not any(e["speed"] == 0.0 for e in orders if e["rules"][-1].startswith("shore-"))
    aor = [r for r in tracks if r["id"] == "AOR-1"]
    near = shore_ahead(np.array([float(r["x"]) for r in aor]), np.array([float(r["y"]) for r in aor]),
                       np.array([float(r["heading"]) for r in aor]), load_chart("roys_lake")).nearest_yd
    assert near.min() > 0.46 * AOR_TD


# Lake seed 111 at t = 3,100 s (scenario lake-cv-bay-island-south-face at t = 700 s): the carrier
# swinging to starboard at 0.58 deg/s toward an ordered 082, the island's south face 624 yd ahead
# (inside her advance, 0.75 TD = 1,044 yd) and on her port bow, her starboard 30-degree ray (085)
# clear past the face's SE corner.  The old rules kept 082 -- the ray nearest it was clear -- and she
# steadied on it, converging on the face.  Inside her advance the whole 90 degrees stays on.
SEED111_RAYS = dict(p90=1223.1, p60=649.0, p30=553.9, s30=BIG, s60=4989.7, s90=2647.7, ahead=623.8, fwd=823.1,
                    fwd_rel=19.5)


def test_inside_her_advance_a_swing_is_not_eased_onto_a_shore_face(eng):
    s = swinging(0.58, heading=55.4, ordered=82.2, speed=13.1, td=CV_TD)
    o = eng.decide(0.0, s, shore=rays(**SEED111_RAYS))
    assert len(o) == 1 and o[0].rules[-1] == "shore-near-steer-open-side" and "to starboard" in o[0].why
    assert o[0].heading == pytest.approx(145.4)  # 55.4 + 90
    # the same picture with the shore ahead beyond her advance: the turn to 082 is kept, as before
    far = dict(SEED111_RAYS, ahead=1200.0, fwd=1200.0)
    assert OODEngine("lake").decide(0.0, swinging(0.58, heading=55.4, ordered=82.2, speed=13.1, td=CV_TD),
                                    shore=rays(**far)) == []


def _carrier_clear_run(oodsim_cmd, out, scenario):
    """Run `scenario` (no collision, no grounding): its events and the carrier's nearest shore (yd)."""
    from oodsim.sensing.shore import shore_ahead
    from oodsim.world.chart import load_chart
    summary, events, tracks = _run_folder(oodsim_cmd, out, scenario)
    assert summary["complete"] and summary["groundings"] == 0 and summary["collisions"] == 0
    cv = [r for r in tracks if r["id"] == "CV-63"]
    near = shore_ahead(np.array([float(r["x"]) for r in cv]), np.array([float(r["y"]) for r in cv]),
                       np.array([float(r["heading"]) for r in cv]), load_chart("roys_lake")).nearest_yd
    return events, near


def test_the_carrier_swinging_in_the_bay_clears_the_island_south_face(oodsim_cmd, tmp_path):
    # lake seed 111: aground on the island's south face at t = 775 s with the old rules
    events, near = _carrier_clear_run(oodsim_cmd, tmp_path / "run", "lake-cv-bay-island-south-face")
    assert near.min() > 100.0  # her centre; the old rules put it on the shore


# Lake seed 154 at t = 3,862 s (scenario lake-cv-bay-stop-south-shore at t = 232 s): the carrier at 15 kt
# in the channel south of the island, heading 228.5 in a shore turn to port (to 223.6), the island's
# face 1,272 yd on her starboard beam -- no 90-degree turn fits either side -- and the channel open on
# her starboard 60-degree ray (288).  The old rules turned her away from the island's face, 90 degrees
# to port onto the south shore; stopped inside her head reach, she grounded.  A 60-degree turn onto open
# water whose path fits (the 30-degree ray beyond 1.3 x 1.2 TD, the shore ahead beyond 1.2 TD) decides.
SEED154_RAYS = dict(p90=2215.5, p60=1613.9, p30=1679.1, s30=3563.5, s60=BIG, s90=1272.5, ahead=2398.1, fwd=1247.6,
                    fwd_rel=78.1)


def test_no_whole_turn_fitting_a_shorter_turn_onto_open_water_decides_the_side(eng):
    def fits(side, **kw):
        r = {**SEED154_RAYS, **kw}
        return str(eng.eval(f"(open-turn-fits {side} {r['ahead']} {r['p60']} {r['p30']} {r['s30']} {r['s60']} "
                            f"{3 * CV_TD} {CV_TD})")) == "TRUE"
    assert fits(1) and not fits(-1)
    assert not fits(1, s30=2000.0)  # her path turned 60 degrees crosses the 30-degree ray 1.3 x 1.2 TD out
    assert not fits(1, ahead=1500.0)  # her advance in the turn
    assert fits(-1, p30=3 * CV_TD)  # a 30-degree turn onto open water needs no more than the shore ahead
    # a shore turn to port under way (223.6), nearly done: reversed to the side that fits, 60 to starboard
    start = eng.decide(0.0, swinging(0.0, heading=253.6, ordered=253.6, speed=14.8, td=CV_TD),
                       shore=rays(2129.4, 2006.6, 2809.8, 1781.8, 1853.8, BIG, ahead=4258.7, fwd=1613.9,
                                  fwd_rel=50.7))
    assert start[0].heading == pytest.approx(223.6) and len(eng.facts("shore-turn")) == 1
    o = eng.decide(1.0, swinging(-0.16, heading=228.5, ordered=223.6, speed=14.7, td=CV_TD),
                   shore=rays(**SEED154_RAYS))
    assert len(o) == 1 and "to starboard" in o[0].why and 0.0 < turn(228.5, o[0].heading) < 90.0
    assert o[0].speed == pytest.approx(14.7)  # under way: nothing to stop for


def test_the_carrier_in_the_south_channel_goes_down_it_not_onto_the_south_shore(oodsim_cmd, tmp_path):
    # lake seed 154: aground on the south shore at t = 597 s with the old rules
    events, near = _carrier_clear_run(oodsim_cmd, tmp_path / "run", "lake-cv-bay-stop-south-shore")
    assert near.min() > 0.3 * CV_TD
    stops = [e for e in events if e["kind"] == "order" and e["entity"] == "CV-63" and e["speed"] < 1.0]
    assert stops == []  # she never had to take way off


def test_the_carrier_in_the_south_channel_turns_no_farther_than_her_path_reaches(oodsim_cmd, tmp_path):
    # lake seed 10062 (scenario lake-cv-channel-turn-widened): westbound in the channel south of the
    # island, a 30-degree shore turn onto the channel's axis was widened under way to the whole 90
    # onto a ray clear past the island's east end, which her turning path could not reach; aground on
    # the island's tip at t = 378 s on 5d6151b.  Outcome: no grounding or collision, room to the
    # shore all the way, and no long stop.
    from oodsim.evaluate.runner import LONG_STOP_S, STOP_KT
    from oodsim.evaluate.tracks import long_stops, read_tracks
    out = tmp_path / "run"
    events, near = _carrier_clear_run(oodsim_cmd, out, "lake-cv-channel-turn-widened")
    assert near.min() > 0.2 * CV_TD
    tr = read_tracks(out)
    assert not long_stops(tr, tr.surface_ids(), STOP_KT, LONG_STOP_S)


# Lake seed 30 at t = 5,672 s (with fitting-side; seed 76 at t = 6,941 s alike): the carrier in the
# south channel swinging to starboard at 0.28 deg/s in a shore turn for 293 (the channel's axis), the
# island's face 1,003 yd on her starboard bow (63 deg), 1,044 yd of water on her starboard 60-degree
# ray and 4,093 on the 30 (the need, 1.5 x get-no-closer-than, is 4,176).  The open-side turn went to
# port, away from the face; not reversing her turn, the rules turned her on to starboard -- the whole
# 90 degrees, onto the face (aground at t = 5,863 s).  Now 30: 304, and her ordered 293 is kept.
SEED30_RAYS = dict(p90=1433.1, p60=1817.5, p30=2305.0, s30=4093.3, s60=1043.9, s90=BIG, ahead=4258.7, fwd=1003.4,
                   fwd_rel=63.2)


def test_a_shore_turn_under_way_goes_on_30_not_90_when_the_whole_turn_sweeps_toward_nearer_shore(eng):
    def within(**kw):
        r = {**SEED30_RAYS, **kw}
        return float(eng.eval(f"(reachable-turn 1 {r['p90']} {r['p60']} {r['p30']} {r['s30']} {r['s60']} "
                              f"{r['s90']} {3 * CV_TD} {CV_TD})"))
    assert within() == 30.0
    assert within(s60=4100.0) == 90.0  # the 60-degree ray clear farther than the 30: as before
    assert within(s60=2000.0, s30=2100.0) == 90.0  # her whole turn fits that side: as before
    # the 30-degree ray inside her path turned 60 (1.3 x 1.2 TD) and her whole turn not fitting: her
    # path reaches only the 30, however clear the 90-degree ray (lake seeds 10062, 10243, lake-5 10410)
    assert within(s30=2000.0) == 30.0
    eng.env.assert_string("(shore-turn (own CG-52) (heading 293.0))")
    o = eng.decide(0.0, swinging(0.28, heading=273.9, ordered=293.0, speed=14.6, td=CV_TD),
                   shore=rays(**SEED30_RAYS))
    assert o == []  # her turn to 293 goes on; the old rules ordered 003.9


# Shore stops (docs/incidents.md, 'Shore and zone rules': stopped inside her head reach and never
# under way again).  Lake seed 11345: the carrier, ordered to stop at 0.75 TD (1,044 yd) ahead from
# 13 kt with a head reach of 1,400 yd, slid ashore; lake seeds 11486, 11601, 11722 (lake-5): stopped
# by the shore with her bow swung to open water, no rule got her under way again.
def _carrier(heading=0.0, speed=15.0, ordered_speed=None):
    return ships(["CV-63"], [0.0], [0.0], [heading], [speed], cls=["CV"], length=[364.0],
                 ordered_speed=[speed if ordered_speed is None else ordered_speed], tactical_diameter=[1392.0])


def test_a_shore_stop_is_ordered_at_her_stopping_distance_and_released_once_not_needed(eng):
    reach = float(eng.eval("(head-reach CV 15.0)"))
    assert reach == pytest.approx(169.0 * 15.0 * 0.5626, rel=1e-3)  # her class's crash stop
    # the shore ahead beyond 0.75 TD (1,044 yd) but inside her head reach + length, no turn fits:
    # take way off now, not at her advance
    blocked = shore(ahead=1500.0, port=900.0, stbd=900.0)
    o = eng.decide(0.0, _carrier(), shore=blocked)
    assert o and o[0].speed == 0.0 and "stop" in o[0].why
    # lying stopped, her bow still on the shore: the stop holds
    assert all(x.speed <= 0.0 for x in eng.decide(10.0, _carrier(speed=0.2, ordered_speed=0.0), shore=blocked))
    # her bow swung to open water (the shore far and abeam): under way again at the speed she was
    # stopped from, whether or not the shore is still near
    o = eng.decide(20.0, _carrier(heading=90.0, speed=0.2, ordered_speed=0.0), shore=shore(ahead=BIG, port=600.0))
    assert [(x.speed, x.rules[-1]) for x in o] == [(15.0, "shore-stop-release")]
    assert "under way again at 15.0 kt" in o[0].why
    # under way again, the stop is forgotten: a later stop for another reason is not released by it
    assert "(stopped-from -1.0)" in eng.facts("shore-turn")[0]


RAISE_STOPPED = """
(defrule test-shore-helm  (ship (id ?o))  =>
  (assert (intent (own ?o) (level 440) (heading 45.0) (speed -1.0) (rules test-shore-helm) (why "shore"))))
(defrule test-plan-goes  (ship (id ?o))  =>
  (assert (intent (own ?o) (level 400) (heading 90.0) (speed 10.0) (rules test-plan-goes) (why "plan"))))
"""


def test_a_ship_lying_stopped_takes_way_on_from_a_plan_though_a_shore_turn_holds_the_helm(tmp_path):
    # lake seed 11384: the carrier, stopped by her plan beside the shore, was held on a shore turn's
    # heading (emergency level, speed left alone); the plan's speed to go on was set with its course
    # and so never ordered, and she lay stopped for the rest of the run
    p = tmp_path / "helm.clp"
    p.write_text(RAISE_STOPPED)
    o = OODEngine("lake", extra_rule_files=[p]).decide(0.0, _carrier(speed=0.0))
    assert [(x.heading, x.speed) for x in o] == [(45.0, 10.0)]  # the shore's heading, the plan's way on
    # under way, a plan's speed stays with its course
    o = OODEngine("lake", extra_rule_files=[p]).decide(0.0, _carrier(speed=15.0))
    assert [(x.heading, x.speed) for x in o] == [(45.0, 15.0)]  # (the speed she is ordered)


def test_the_carrier_stopped_by_the_north_shore_gets_under_way_and_does_not_ground(oodsim_cmd, tmp_path):
    # lake seed 11345 (scenario lake-cv-shore-stop-north): on d8f900b aground at t = 567 s of the
    # scenario and stopped to its end
    from oodsim.evaluate.runner import LONG_STOP_S, STOP_KT
    from oodsim.evaluate.tracks import long_stops, read_tracks
    out = tmp_path / "run"
    _carrier_clear_run(oodsim_cmd, out, "lake-cv-shore-stop-north")
    tr = read_tracks(out)
    assert not long_stops(tr, tr.surface_ids(), STOP_KT, LONG_STOP_S)
