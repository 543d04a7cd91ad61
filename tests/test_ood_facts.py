"""Fact frames: the deadband test, quantisation, and the simulation's compiled frames against the
general dict-of-arrays path (both must write the same facts)."""

import re

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from oodsim.ood import OODEngine
from oodsim.ood.facts import BIG, CONTACT, changed_cells, contact_frame, ship_frame, shore_frame, zone_frame
from oodsim.ood.params import DEFAULT_RANGE_RESOLUTION
from oodsim.sim.simulation import Simulation, SimOptions
from oodsim.sim.situation import FAR, FLOOR_YD, REL_STEP, quantise
from oodsim.world.scenario import load_scenario


def test_deadband_rewrites_only_cells_that_moved_beyond_their_tolerance():
    last = np.array([[100.0, 359.5], [200.0, 10.0]])
    tol = np.array([2.0, 1.0])
    angle = np.array([False, True])
    new = np.array([[101.5, 0.3],    # 1.5 yd and 0.8 deg the short way round: both inside
                    [203.0, 11.5]])  # 3 yd and 1.5 deg: both beyond
    cells = changed_cells(new, last, tol, angle)
    assert cells.tolist() == [2, 3]
    assert last[0].tolist() == [100.0, 359.5]  # unchanged cells keep the value last written
    assert last[1].tolist() == [203.0, 11.5]
    # creeping by less than the tolerance each cycle still gets written once it adds up
    row = np.array([[100.0, 0.0]])
    lastc = row.copy()
    written = 0
    for k in range(1, 11):
        written += len(changed_cells(np.array([[100.0 + 0.5 * k, 0.0]]), lastc, tol, angle))
    assert written == 2 and abs(lastc[0, 0] - 105.0) <= 2.0


def test_contact_deadband_widens_with_her_range():
    # columns range, cpa, tcpa: 2 yd / 5 yd / 0.5 s plus 0.0005 / 0.002 yd and 0.001 s per yd of range
    tol = np.array([[2.0, 5.0, 0.5], [0.0005, 0.002, 0.001]])
    angle = np.zeros(3, dtype=bool)
    last = np.array([[10000.0, 3000.0, 600.0], [1000.0, 3000.0, 600.0]])
    new = last + np.array([[6.0, 20.0, 8.0], [6.0, 20.0, 8.0]])  # the same moves at 10,000 and 1,000 yd
    assert changed_cells(new, last, tol, angle).tolist() == [3, 4, 5]  # written only for the near one
    eng = OODEngine("open")
    contact = next(t for t in eng._tables if t.layout is CONTACT)
    cpa = CONTACT.num_slots.index("cpa")
    assert contact.tol[1, cpa] == DEFAULT_RANGE_RESOLUTION["cpa"] > 0.0
    exact = OODEngine("open", resolution=0.0)
    assert not next(t for t in exact._tables if t.layout is CONTACT).tol.any()  # 0 = every slot exact


@settings(max_examples=300, deadline=None)
@given(st.floats(min_value=-1e7, max_value=1e7, allow_nan=False))
def test_quantise_is_within_one_percent_of_the_value_or_of_the_floor(v):
    q = quantise(v, FLOOR_YD)
    if abs(v) >= FLOOR_YD:
        assert abs(q - v) <= 0.5 * REL_STEP * abs(v) * 1.0001
    else:
        assert abs(q - v) <= 0.5 * REL_STEP * FLOOR_YD * 1.0001


def test_quantise_turns_non_finite_values_into_none():
    assert quantise(np.inf, FLOOR_YD) == FAR and quantise(np.nan, FLOOR_YD) == FAR
    assert quantise(-np.inf, FLOOR_YD) == FAR


def test_simulation_frames_match_the_dict_interface_in_the_lake():
    """The compiled frame builders and the engine's dict path write the same numbers."""
    sim = Simulation(load_scenario("lake", seed=2), SimOptions())
    sim.run(120.0)
    con, shore, zones = sim.sense()
    ships, contacts, shore_f, zones_f = sim.inputs.frames(con, shore, zones)
    f, s = sim.fleet, sim.fleet.state
    ref_ships = ship_frame({"id": f.ids, "cls": f.classes, "x": ships.num[:, 0], "y": ships.num[:, 1],
                            "heading": s.heading, "speed": f.speed_kts, "ordered_heading": s.ordered_heading,
                            "ordered_speed": s.ordered_speed, "max_speed": f.max_speed, "length": f.length,
                            "tactical_diameter": f.tactical_diameter, "has_goal": np.isfinite(f.goal_x),
                            "goal_x": np.nan_to_num(f.goal_x), "goal_y": np.nan_to_num(f.goal_y),
                            "goal_bearing": ships.num[:, 11], "goal_range": ships.num[:, 12]})
    np.testing.assert_allclose(ships.num, ref_ships.num, atol=1e-9)
    assert ships.sym == ref_ships.sym and list(ships.keys()) == list(ref_ships.keys())
    ref_c = contact_frame({"own": con.own, "other": con.other, "range": contacts.num[:, 0],
                           "true_bearing": con.true_bearing, "rel_bearing": con.rel_bearing,
                           "target_angle": con.target_angle, "cpa": contacts.num[:, 4], "tcpa": contacts.num[:, 5],
                           "intercept_range": contacts.num[:, 6]}, ref_ships)
    np.testing.assert_allclose(contacts.num, ref_c.num, atol=1e-9)
    assert list(contacts.keys()) == list(ref_c.keys()) and contacts.sym == ref_c.sym
    # the quantised distances are the 2 % steps of the sensed ones
    np.testing.assert_allclose(contacts.num[:, 0], con.range_yd, rtol=REL_STEP)
    clear = shore_f.num[:, 3:9]
    ref_s = shore_frame({"ahead_range": shore_f.num[:, 0], "fwd_range": shore_f.num[:, 1],
                         "fwd_rel_bearing": np.nan_to_num(shore.point_rel_bearing), "clear": clear,
                         "nearest_range": shore_f.num[:, 9]}, ref_ships)
    np.testing.assert_allclose(shore_f.num, ref_s.num, atol=1e-9)
    np.testing.assert_allclose(shore_f.num[:, 0], np.where(np.isfinite(shore.ahead_range_yd),
                                                           shore.ahead_range_yd, BIG), rtol=REL_STEP)
    ref_z = zone_frame({"name": zones.zone, "center_rel_bearing": np.nan_to_num(zones.center_rel_bearing),
                        "beacon_d_true_bearing": zones.beacon_true_bearing["D"],
                        "beacon_f_true_bearing": zones.beacon_true_bearing["F"]}, ref_ships)
    np.testing.assert_allclose(zones_f.num, ref_z.num, atol=1e-9)
    assert zones_f.sym == ref_z.sym


def _contact_facts(eng):
    """{(own, other): range} of the contact facts in CLIPS."""
    out = {}
    for line in eng.facts("contact"):
        own = re.search(r"\(own (\S+?)\)", line).group(1)
        other = re.search(r"\(other (\S+?)\)", line).group(1)
        out[own, other] = float(re.search(r"\(range ([-\d.e+]+)\)", line).group(1))
    return out


def test_contact_facts_follow_a_changing_pair_set_through_both_rekey_paths():
    """Pair frames carry codes (a sorted search re-keys them); dict frames without codes after them
    rebuild the key index from CLIPS.  Either way the facts are exactly the frame's rows."""
    from oodsim.ood import OODEngine

    eng = OODEngine("open", builtin=False)
    ids = [f"S{i}" for i in range(6)]
    ships = ship_frame({"id": ids, "cls": ["CG"] * 6, "x": np.arange(6) * 1e5, "y": np.zeros(6),
                        "heading": np.zeros(6), "speed": np.full(6, 10.0), "ordered_heading": np.zeros(6),
                        "ordered_speed": np.full(6, 10.0), "max_speed": np.full(6, 30.0), "length": np.full(6, 190.0),
                        "tactical_diameter": np.full(6, 900.0)})
    rng = np.random.default_rng(7)
    pairs_all = [(a, b) for a in range(6) for b in range(6) if a != b]
    paths = []
    for cycle in range(40):
        pick = sorted(rng.choice(len(pairs_all), size=int(rng.integers(1, 12)), replace=False).tolist())
        own = np.array([pairs_all[k][0] for k in pick])
        oth = np.array([pairs_all[k][1] for k in pick])
        data = {"own": own, "other": oth, "range": 1000.0 + 10 * cycle + own * 100 + oth, "true_bearing": 0.0,
                "rel_bearing": 0.0, "target_angle": 180.0, "cpa": 500.0, "tcpa": 100.0}
        frame = contact_frame(data, ships)
        if cycle % 7 == 6:  # now and then a frame without codes (the dict path)
            frame.codes = None
        eng.decide(0.1 * cycle, ships, frame)
        paths.append(eng._contacts.index is None)  # None: re-keyed by codes
        want = {(ids[a], ids[b]): float(r) for a, b, r in zip(own, oth, data["range"])}
        assert _contact_facts(eng) == want, cycle
    assert any(paths) and not all(paths)  # both paths ran


def test_every_fact_layout_matches_its_deftemplate_and_a_wrong_one_is_named():
    # the layouts Python writes are checked against templates.clp when an engine is made; a slot the
    # template lacks, or a number written to a SYMBOL slot, is a clear error naming both
    from oodsim.errors import UserError
    from oodsim.ood import OODEngine
    from oodsim.ood.facts import LAYOUTS, SHIP, Layout, check_layouts

    env = OODEngine("box", air=True).env
    check_layouts(env)  # all of them, as the engine does
    assert {lay.template for lay in LAYOUTS} >= {"ship", "contact", "shore", "zone", "deck", "missile"}
    missing = Layout("ship", SHIP.key_slots, SHIP.num_slots + ("draught",), SHIP.sym_slots, SHIP.angle_slots)
    with pytest.raises(UserError, match=r"deftemplate ship has no slot 'draught'"):
        check_layouts(env, (missing,))
    wrong = Layout("ship", SHIP.key_slots, SHIP.num_slots + ("class",), (), SHIP.angle_slots)
    with pytest.raises(UserError, match=r"slot 'class' is SYMBOL, ood/facts.py writes a FLOAT"):
        check_layouts(env, (wrong,))
