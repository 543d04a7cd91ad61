"""Every example in examples/ runs and does what its rule file says (2 Hz decisions to stay fast)."""

import dataclasses
import math

import numpy as np

from conftest import ROOT
from oodsim.sensing.shore import shore_ahead
from oodsim.sim.simulation import SimOptions, Simulation
from oodsim.world.scenario import load_scenario

EXAMPLES = ROOT / "examples"


class Log:
    """Observer: orders with the fleet's positions at the moment they are given; a track per ship."""

    def __init__(self):
        self.orders, self.track = [], []

    def on_event(self, sim, rec):
        if rec["kind"] == "order":
            s = sim.fleet.state
            self.orders.append((rec, {i: (float(s.x[k]), float(s.y[k]), float(s.heading[k]))
                                      for k, i in enumerate(sim.fleet.ids)}))

    def on_step(self, sim):
        if sim.k % 2 == 0:  # every simulated second
            s = sim.fleet.state
            self.track.append((sim.t, s.x.copy(), s.y.copy(), s.heading.copy(), sim.fleet.speed_kts.copy()))


def run(scenario, duration, builtin=True, rules=None):
    sc = load_scenario(str(scenario), duration=duration)
    if rules is not None:
        sc = dataclasses.replace(sc, rules=rules)
    sim = Simulation(sc, SimOptions(decision_hz=2.0, physics_hz=2.0, builtin_rules=builtin))
    log = Log()
    sim.observers.append(log)
    sim.run(sc.duration)
    return sim, log


def bearing(a, b):
    return math.degrees(math.atan2(b[0] - a[0], b[1] - a[1])) % 360.0


def test_seed_sample_cruiser_steers_carrier_bearing_plus_30_carrier_holds():
    sim, log = run(EXAMPLES / "seed_sample" / "scenario.toml", 600.0, builtin=False)
    assert [n for n, _ in sim.engine.rules()] == ["ood-select-intent", "ood-select-speed", "seed-cruiser-steer-carrier-bearing"]
    assert len(log.orders) > 10 and {r["entity"] for r, _ in log.orders} == {"CG-52"}
    for rec, pos in log.orders:  # each order: the carrier's true bearing at that moment + 30
        want = (bearing(pos["CG-52"], pos["CV-63"]) + 30.0) % 360.0
        assert abs((rec["heading"] - want + 180.0) % 360.0 - 180.0) < 0.5, (rec, want)
        assert rec["rules"] == ["seed-cruiser-steer-carrier-bearing"] and "bears" in rec["why"]
    cv = sim.fleet.ids.index("CV-63")
    headings = np.array([h[cv] for _, _, _, h, _ in log.track])
    speeds = np.array([v[cv] for _, _, _, _, v in log.track])
    assert np.allclose(headings, 270.0, atol=1e-6) and np.allclose(speeds, 20.0, atol=0.01)
    cg = np.degrees(np.unwrap(np.radians([h[sim.fleet.ids.index("CG-52")] for _, _, _, h, _ in log.track])))
    assert cg.max() - cg.min() > 90.0  # the cruiser swings round as the carrier passes


def test_station_keeping_settles_at_2000_yd_on_the_guides_port_beam():
    sim, log = run(EXAMPLES / "station_keeping" / "scenario.toml", 1200.0, builtin=False)
    g, c = sim.fleet.ids.index("CV-63"), sim.fleet.ids.index("CG-52")
    late = [(t, x, y, h) for t, x, y, h, _ in log.track if t >= 900.0]
    ranges = [math.hypot(x[c] - x[g], y[c] - y[g]) for _, x, y, _ in late]
    rel = [(bearing((x[g], y[g]), (x[c], y[c])) - h[g]) % 360.0 for _, x, y, h in late]
    assert math.hypot(log.track[0][1][c] - log.track[0][1][g], log.track[0][2][c] - log.track[0][2][g]) > 4500
    assert all(abs(r - 2000.0) < 60.0 for r in ranges), (min(ranges), max(ranges))
    assert all(abs(b - 270.0) < 2.0 for b in rel), (min(rel), max(rel))
    assert all(r["rules"] == ["station-keep-steer"] for r, _ in log.orders)
    assert {r["entity"] for r, _ in log.orders} == {"CG-52"}  # the guide holds course and speed
    assert sim.stats.collisions == 0


def test_lake_wider_berth_turns_farther_from_the_shore():
    scenario = EXAMPLES / "lake_wider_berth" / "scenario.toml"
    results = {}
    for label, rules in (("builtin", []), ("user", None)):
        sim, log = run(scenario, 700.0, rules=rules)
        shore_orders = [r for r, _ in log.orders if any(n.startswith("shore-") for n in r["rules"])]
        assert shore_orders, label
        first, pos = next((r, p) for r, p in log.orders if r is shore_orders[0])
        x, y, h = pos["CG-52"]
        ahead = float(shore_ahead([x], [y], [h], sim.scenario.chart).ahead_range_yd[0])
        xs = np.array([p[1][0] for p in log.track])
        ys = np.array([p[2][0] for p in log.track])
        hs = np.array([p[3][0] for p in log.track])
        nearest = float(shore_ahead(xs, ys, hs, sim.scenario.chart).nearest_yd.min())
        results[label] = (first, ahead, nearest, sim.stats.groundings)
    (b_first, b_ahead, b_near, b_gr), (u_first, u_ahead, u_near, u_gr) = results["builtin"], results["user"]
    assert "(limit 2,500 yd)" in u_first["why"] and "(limit 2,500 yd)" not in b_first["why"]
    assert 2300.0 < u_ahead < 2700.0 and b_ahead < 1700.0  # the first shore turn, yd of shore ahead
    assert u_near > b_near + 400.0  # and she stays farther off all run
    assert b_gr == u_gr == 0
