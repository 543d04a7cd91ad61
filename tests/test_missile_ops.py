"""The cruiser's SAM in the loop: vertical rise from the VLS, short-way turns, impacts, a miss when the
target is out of reach, PN selectable."""

import numpy as np
import pytest

from oodsim.dynamics import missile as sam
from oodsim.ood import OODEngine
from oodsim.sim.simulation import SimOptions, Simulation
from oodsim.world.scenario import load_scenario

HZ = 10.0


def scenario(tmp_path, targets, commands, guidance="tail-chase"):
    text = f"""
[scenario]
name = "sam"
world = "open"
duration = 600
guidance = "{guidance}"
[[entity]]
id = "CG-52"
class = "CG"
x = 0.0
y = 0.0
heading = 0.0
speed = 15.0
behavior = "fixed"
"""
    for i, (x, y, z, hdg, spd) in enumerate(targets, 1):
        text += f'[[entity]]\nid = "AIR-{i}"\nclass = "AIR"\nx = {x}\ny = {y}\nz = {z}\nheading = {hdg}\n' \
                f'speed = {spd}\nbehavior = "fixed"\n'
    for t, target in commands:
        text += f'[[command]]\nt = {t}\nentity = "CG-52"\norder = "fire"\n' + (f'target = "{target}"\n' if target else "")
    p = tmp_path / "sam.toml"
    p.write_text(text)
    return load_scenario(str(p))


class Log:
    def __init__(self):
        self.events, self.sam = [], []

    def on_event(self, sim, r):
        self.events.append(r)

    def on_step(self, sim):
        a = sim.air
        for k, mid in enumerate(a.sam_ids):
            m = a.sam
            self.sam.append((sim.t, mid, m.x[k], m.y[k], m.z[k], m.heading[k], m.pitch[k], int(m.phase[k])))

    def kind(self, k):
        return [e for e in self.events if e["kind"] == k]


def run(sc, seconds, hz=HZ):
    sim = Simulation(sc, SimOptions(decision_hz=hz, physics_hz=hz))
    log = Log()
    sim.observers.append(log)
    sim.run(seconds)
    return sim, log


def test_missile_rises_vertically_from_the_vls_then_pitches_over(tmp_path):
    sc = scenario(tmp_path, [(0.0, 40000.0, 300.0, 180.0, 480.0)], [(1.0, "AIR-1")])
    sim, log = run(sc, 4.0, hz=50.0)
    launch = log.kind("launch")[0]
    assert launch["shooter"] == "CG-52" and launch["z"] == 8.0 and launch["y"] > 50.0  # forward VLS
    rows = [r for r in log.sam if r[1] == "SAM-1"]
    boost = [r for r in rows if r[7] == sam.BOOST]
    assert len(boost) >= 10
    for r in boost:  # straight up: pitch 90, x and y fixed
        assert r[6] == 90.0 and r[2] == pytest.approx(launch["x"]) and r[3] == pytest.approx(launch["y"])
    guided = [r for r in rows if r[7] == sam.GUIDED]
    assert guided[0][4] >= 8.0 + 40.0 - 1e-6 and guided[-1][6] < 45.0  # above 40 yd, then pitched over
    assert abs(guided[-1][5] - 0.0) < 2.0 or abs(guided[-1][5] - 360.0) < 2.0  # toward the target (north)


@pytest.mark.parametrize("bearing,sign,rule", [(320.0, 1, "missile-fly-right"), (220.0, -1, "missile-fly-left")])
def test_guided_missile_turns_the_short_way(tmp_path, bearing, sign, rule):
    # a target 20,000 yd away at `bearing` from a missile flying level on 270
    b = np.radians(bearing)
    tx, ty = 20000.0 * np.sin(b), 20000.0 * np.cos(b)
    sc = scenario(tmp_path, [(tx, ty, 500.0, 0.0, 480.0)], [])
    sim = Simulation(sc, SimOptions(decision_hz=HZ, physics_hz=HZ))
    sim.air.launch(sim, "CG-52", "AIR-1")
    m = sim.air.sam
    m.x[:], m.y[:], m.z[:], m.heading[:], m.pitch[:] = 0.0, 0.0, 500.0, 270.0, 0.0
    m.phase[:], m.speed[:] = sam.GUIDED, 2315.0
    sim.decide()
    headings = []
    rules = set()
    for _ in range(30):
        sim.step()
        if sim.air.sam_ids:
            headings.append(float(sim.air.sam.heading[0]))
        rules |= {r for o in sim.engine.air_orders for r in o.rules}
    turn = np.array([((h - 270.0 + 180) % 360) - 180 for h in headings])
    assert np.all(np.diff(turn) * sign >= -1e-9) and abs(turn[-1]) > 10.0 and np.sign(turn[-1]) == sign
    assert any(r.startswith(rule) for r in rules)


def test_heading_and_pitch_rules_give_the_four_combinations():
    eng = OODEngine("box")
    ms = {"id": ["M1", "M2", "M3", "M4"], "target": "T", "phase": "guided", "heading": [270.0, 270.0, 270.0, 270.0],
          "pitch": [10.0, 10.0, 10.0, 10.0], "speed": 2315.0, "target_bearing": [320.0, 320.0, 200.0, 200.0],
          "target_elevation": [20.0, 0.0, 20.0, 0.0], "target_range": 9000.0, "bearing_rate": 0.0,
          "elevation_rate": 0.0, "closing": 1000.0, "los_off": 50.0, "time": 10.0}
    eng.decide(0.0, {"id": ["S"], "x": [0.0], "y": [0.0], "heading": [0.0], "speed": [0.0]}, missiles=ms)
    got = {o.entity: o.rules[-1] for o in eng.air_orders}
    assert got == {"M1": "missile-fly-right-up", "M2": "missile-fly-right-down", "M3": "missile-fly-left-up",
                   "M4": "missile-fly-left-down"}
    o = {o.entity: o for o in eng.air_orders}
    assert o["M1"].heading == 320.0 and o["M1"].pitch == 20.0


def test_pn_takes_over_near_the_line_of_sight_when_selected():
    ms = {"id": ["M1", "M2"], "target": "T", "phase": "guided", "heading": 90.0, "pitch": 0.0, "speed": 2315.0,
          "target_bearing": [95.0, 150.0], "target_elevation": 0.0, "target_range": 9000.0,
          "bearing_rate": [0.5, 0.5], "elevation_rate": [-0.1, -0.1], "closing": 1000.0, "los_off": [5.0, 60.0],
          "time": 10.0}
    ship = {"id": ["S"], "x": [0.0], "y": [0.0], "heading": [0.0], "speed": [0.0]}
    eng = OODEngine("box", params={"missile_pn": 1.0})
    eng.decide(0.0, ship, missiles=ms)
    o = {o.entity: o for o in eng.air_orders}
    assert o["M1"].rules == ["missile-pn-engage-rates"]
    assert o["M1"].turn_rate == pytest.approx(2.0) and o["M1"].pitch_rate == pytest.approx(-0.4)
    assert o["M2"].rules[-1] == "missile-fly-right-up"  # far off the line of sight: tail chase first
    eng = OODEngine("box")  # tail chase only (the seed)
    eng.decide(0.0, ship, missiles=ms)
    assert all(not np.isfinite(o.turn_rate) for o in eng.air_orders)


def test_two_shots_give_two_impacts_and_the_cruiser_fires_again(tmp_path):
    targets = [(0.0, 50000.0, 200.0, 180.0, 480.0), (30000.0, 30000.0, 300.0, 225.0, 500.0)]
    sc = scenario(tmp_path, targets, [(2.0, "AIR-1"), (5.0, None)])
    sim, log = run(sc, 70.0)
    launches, impacts = log.kind("launch"), log.kind("impact")
    assert [e["target"] for e in launches] == ["AIR-1", "AIR-2"]  # the second: nearest hostile left
    assert sorted(e["target"] for e in impacts) == ["AIR-1", "AIR-2"]
    assert all(e["miss_distance_yd"] <= 15.0 for e in impacts)
    assert sim.air.air_ids == [] and sim.air.sam_ids == []  # targets destroyed, missiles gone
    assert sim.summary()["impacts"] == 2 and sim.summary()["launches"] == 2


@pytest.mark.slow
def test_a_target_out_of_reach_gives_a_miss(tmp_path):
    # 60 nmi out and running away at 800 kt: 145 s at Mach 3.5 does not catch it
    sc = scenario(tmp_path, [(0.0, 121500.0, 300.0, 0.0, 800.0)], [(1.0, "AIR-1")])
    sim, log = run(sc, 150.0, hz=5.0)
    miss = log.kind("miss")
    assert len(miss) == 1 and miss[0]["reason"] == "flight time" and miss[0]["flight_time_s"] == pytest.approx(145.0)
    assert not log.kind("impact") and sim.air.air_ids == ["AIR-1"] and sim.air.sam_ids == []


def test_fire_without_a_hostile_is_refused(tmp_path):
    sc = scenario(tmp_path, [(0.0, 50000.0, 200.0, 180.0, 480.0)], [(1.0, None)])
    sim = Simulation(sc, SimOptions(decision_hz=HZ, physics_hz=HZ))
    sim.air.air_ids, sim.air.air_home = [], sim.air.air_home[:0]
    from oodsim.dynamics.air import take

    sim.air.air, sim.air.air_p = take(sim.air.air, []), take(sim.air.air_p, [])
    log = Log()
    sim.observers.append(log)
    sim.run(2.0)
    assert log.kind("refused") and not log.kind("launch") and sim.stats.refused == 1
