"""The stress families' geometry: Imazu cases rebuilt, rotated and randomised, the non-cooperating
target, the port-turn behaviour, the lake-N and abreast starts."""

import numpy as np
import pytest

from oodsim.errors import UserError
from oodsim.evaluate.families import family, noncoop
from oodsim.evaluate.families.imazu_random import imazu_plan, place_case
from oodsim.evaluate.families.lake import SHORE_AHEAD_YD, open_water
from oodsim.evaluate.families.plan import cpa_tcpa, rotate
from oodsim.sensing.shore import shore_ahead
from oodsim.sim.simulation import Simulation
from oodsim.units import norm180
from oodsim.world.scenario import MIN_START_SEPARATION_YD, MIN_START_SHORE_YD, load_scenario


def load_built(tmp_path, name, seed, variant=None, seconds=3600.0, own_behavior="ood"):
    text, plan = family(name).build(variant, seed, seconds, own_behavior)
    path = tmp_path / f"{name}-{seed}.toml"
    path.write_text(text)
    return load_scenario(str(path)), plan


def test_imazu_plan_placed_unrotated_reproduces_every_published_case():
    for case in range(1, 23):
        plan = imazu_plan(case)
        own = plan["own"]
        _, targets = place_case(plan, own["speed"], [t["speed"] for t in plan["targets"]],
                                [t["t_cpa"] for t in plan["targets"]], 0.0, (own["x"], own["y"]))
        published = [e for e in load_scenario(f"imazu-{case:02d}").entities if e.id != plan["own_id"]]
        for t, e in zip(targets, published):
            assert (t["x"], t["y"], t["heading"]) == pytest.approx((e.x, e.y, e.heading), abs=0.2), (case, e.id)


@pytest.mark.parametrize("case, rotation, offset", [(6, 137.0, (5000.0, -3000.0)), (13, 251.5, (-12000.0, 800.0)),
                                                    (21, 33.3, (0.0, 19000.0))])
def test_rotated_geometry_keeps_relative_bearings_and_is_the_rotated_picture(case, rotation, offset):
    plan = imazu_plan(case)
    speeds, times = [t["speed"] for t in plan["targets"]], [t["t_cpa"] for t in plan["targets"]]
    own0, base = place_case(plan, 15.0, speeds, times, 0.0, (0.0, 0.0))
    own1, turned = place_case(plan, 15.0, speeds, times, rotation, offset)
    assert own1["heading"] == pytest.approx(rotation)
    for a, b in zip(base, turned):
        assert b["rel_bearing"] == pytest.approx(a["rel_bearing"], abs=0.02)
        assert b["target_angle"] == pytest.approx(a["target_angle"], abs=0.02)
        assert b["situation"] == a["situation"]
        rx, ry = rotate(a["x"], a["y"], rotation)
        assert (b["x"], b["y"]) == pytest.approx((rx + offset[0], ry + offset[1]), abs=0.01)
        assert norm180(b["heading"] - a["heading"] - rotation) == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("seed", [3, 17])
def test_random_imazu_targets_reach_the_planned_cpa_point_at_the_planned_time_when_nobody_manoeuvres(tmp_path, seed):
    case = 12  # three targets: head-on and two crossing from starboard
    sc, plan = load_built(tmp_path, "imazu-random", seed, variant=case, own_behavior="fixed")
    published = imazu_plan(case)["targets"]
    assert [t["situation"] for t in plan["targets"]] == [t["situation"] for t in published]
    assert {e.behavior for e in sc.entities} == {"fixed"}
    for t in plan["targets"]:
        assert 600 <= t["t_cpa"] <= 1800 and 10.0 <= t["speed"] <= 25.0
    sim = Simulation(sc)
    ids = sim.fleet.ids
    s = sim.fleet.state
    for t in sorted(plan["targets"], key=lambda t: t["t_cpa"]):
        sim.run(t["t_cpa"] - sim.t)
        i, k = ids.index("OWN"), ids.index(t["id"])
        assert np.hypot(s.x[k] - t["meet"][0], s.y[k] - t["meet"][1]) < 5.0, t["id"]
        assert np.hypot(s.x[k] - s.x[i], s.y[k] - s.y[i]) < 5.0, t["id"]  # CPA 0 at the planned time
    assert sim.stats.collisions >= 1  # unaltered, own ship runs into them


@pytest.mark.parametrize("kind, own_view", [("hold-crossing", "crossing-port"), ("hold-overtaking", "overtaken"),
                                            ("port-turn-head-on", "head-on"), ("port-turn-crossing", "crossing-starboard")])
def test_noncoop_target_is_on_a_collision_course_in_the_intended_situation(kind, own_view):
    for seed in range(1, 9):
        plan = noncoop.draw(kind, seed)
        own, tgt = plan["own"], plan["targets"][0]
        assert tgt["situation"] == own_view
        cpa, tcpa = cpa_tcpa(own, tgt)
        assert cpa < 1.0 and tcpa == pytest.approx(tgt["t_cpa"], abs=0.5)
        if kind.startswith("port-turn"):
            assert tgt["behavior"] == "port-turn" and 180 <= tgt["t_cpa"] - tgt["turn_at"] <= 480
            assert 20 <= tgt["turn_deg"] <= 60
        else:
            assert tgt["behavior"] == "fixed"


def port_turn_scenario(tmp_path, trigger: str) -> str:
    path = tmp_path / "pt.toml"
    path.write_text(f"""
[scenario]
name = "pt"
world = "open"
duration = 600
[[entity]]
id = "A"
class = "CG"
x = 0.0
y = 0.0
heading = 90.0
speed = 15.0
behavior = "port-turn"
{trigger}
turn_deg = 40.0
[[entity]]
id = "B"
class = "AOR"
x = 12000.0
y = 0.0
heading = 270.0
speed = 15.0
behavior = "fixed"
""")
    return str(path)


def test_port_turn_holds_until_the_set_time_then_turns_forty_degrees_to_port(tmp_path):
    sim = Simulation(load_scenario(port_turn_scenario(tmp_path, "turn_at = 100.0")))
    events = []
    sim.observers.append(type("Obs", (), {"on_event": lambda self, s, r: events.append(r),
                                          "on_step": lambda self, s: None})())
    s = sim.fleet.state
    sim.run(99.9)
    assert s.heading[0] == pytest.approx(90.0) and not events
    sim.run(5.0)
    assert [(e["kind"], e["t"]) for e in events] == [("scripted-turn", 100.0)]
    assert s.heading[0] < 90.0  # already swinging to port
    sim.run(300.0)
    assert s.heading[0] == pytest.approx(50.0, abs=1.0) and s.heading[1] == pytest.approx(270.0)


def test_port_turn_by_range_turns_when_the_other_ship_comes_that_close(tmp_path):
    sim = Simulation(load_scenario(port_turn_scenario(tmp_path, "turn_range = 6000.0")))
    events = []
    sim.observers.append(type("Obs", (), {"on_event": lambda self, s, r: events.append(r),
                                          "on_step": lambda self, s: None})())
    sim.run(400.0)
    (ev,) = events
    closing = 2 * 15.0 * 0.5626 * 0.1  # yd per decision cycle
    assert 6000.0 - closing <= ev["range_yd"] <= 6000.0
    assert ev["t"] == pytest.approx(6000.0 / (2 * 15.0 * 0.5626), abs=0.2)
    assert ev["heading"] == pytest.approx(50.0)


@pytest.mark.parametrize("fields, needle", [('behavior = "fixed"\nturn_deg = 30.0', "turn_deg"),
                                            ('behavior = "port-turn"\nturn_deg = 30.0', "turn_at"),
                                            ('behavior = "port-turn"\nturn_at = 10.0\nturn_deg = 0.0', "turn_deg")])
def test_port_turn_fields_are_checked(tmp_path, fields, needle):
    path = tmp_path / "bad.toml"
    path.write_text(f'[scenario]\nworld = "open"\n[[entity]]\nid = "A"\nclass = "CG"\nx = 0.0\ny = 0.0\n'
                    f'heading = 0.0\nspeed = 10.0\n{fields}\n')
    with pytest.raises(UserError, match=needle):
        load_scenario(str(path))


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_five_ship_lake_starts_all_in_open_water_and_apart(tmp_path, seed):
    sc, _ = load_built(tmp_path, "lake-5", seed)
    ships = sc.entities
    assert len(ships) == 5 and {e.cls for e in ships} == {"CG", "CV", "AOR"}
    assert all(e.behavior == "ood" and 10.0 <= e.speed <= 18.0 for e in ships)
    x, y = np.array([e.x for e in ships]), np.array([e.y for e in ships])
    assert open_water(sc.chart, x, y).all()
    sh = shore_ahead(x, y, np.array([e.heading for e in ships]), sc.chart)
    assert (sh.nearest_yd >= MIN_START_SHORE_YD).all()
    d = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :])
    assert d[np.triu_indices(5, 1)].min() >= MIN_START_SEPARATION_YD


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_abreast_pair_starts_abreast_at_the_set_spacing_heading_for_the_shore(tmp_path, seed):
    sc, plan = load_built(tmp_path, "abreast", seed)
    a, b = sc.entities
    assert a.heading == b.heading == plan["heading"] and a.speed == b.speed
    assert 200.0 <= plan["spacing_yd"] <= 600.0
    dx, dy = a.x - b.x, a.y - b.y
    e, n = np.sin(np.radians(a.heading)), np.cos(np.radians(a.heading))
    assert abs(dx * e + dy * n) < 0.5  # side by side: nothing along the course
    assert dx * n - dy * e == pytest.approx(plan["spacing_yd"], abs=0.5)  # a on b's starboard side
    sh = shore_ahead(np.array([a.x, b.x]), np.array([a.y, b.y]), np.array([a.heading] * 2), sc.chart)
    assert ((sh.ahead_range_yd >= SHORE_AHEAD_YD[0] - 1) & (sh.ahead_range_yd <= SHORE_AHEAD_YD[1] + 1)).all()
    assert sh.ahead_range_yd[0] == pytest.approx(plan["targets"][0]["shore_ahead_yd"], abs=1.0)


def test_family_names():
    assert family("lake") is None and family("lake-parallel") is None
    assert family("lake-5").variants == (None,) and len(family("imazu-random").variants) == 22
    with pytest.raises(UserError, match="lake-9"):
        family("lake-9")
    assert family("noncoop").with_variants("hold-crossing").variants == ("hold-crossing",)
    assert family("imazu-random").with_variants("2,5-6").variants == (2, 5, 6)
