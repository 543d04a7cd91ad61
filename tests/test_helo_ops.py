"""Helicopter operations in the loop: land on the carrier (and stay on her deck while she turns), go
around after a wrong-heading approach, launch, hover over the cruiser."""

import numpy as np
import pytest

from oodsim.dynamics.helo import deck_offset
from oodsim.sim.air_ops import DECKS
from oodsim.sim.simulation import SimOptions, Simulation
from oodsim.world.scenario import load_scenario

HZ = 5.0


def scenario(tmp_path, helo_xy, helo_heading, commands=""):
    text = f"""
[scenario]
name = "helo"
world = "open"
duration = 3600
[[entity]]
id = "CV-63"
class = "CV"
x = 0.0
y = 0.0
heading = 0.0
speed = 15.0
behavior = "fixed"
[[entity]]
id = "CG-52"
class = "CG"
x = 4000.0
y = 0.0
heading = 0.0
speed = 15.0
behavior = "fixed"
[[entity]]
id = "HELO-1"
class = "HELO"
x = {helo_xy[0]}
y = {helo_xy[1]}
z = 100.0
heading = {helo_heading}
speed = 80.0
{commands}
"""
    p = tmp_path / "helo.toml"
    p.write_text(text)
    return load_scenario(str(p))


class Log:
    """Events, plus per-step samples of the helo's deck-frame offset from a ship's aim point."""

    def __init__(self, ship="CV-63"):
        self.events, self.samples, self.ship = [], [], ship

    def on_event(self, sim, r):
        self.events.append(r)

    def on_step(self, sim):
        f, h = sim.fleet, sim.air.helo
        j = f.ids.index(self.ship)
        d = DECKS[f.classes[j]]
        s = f.state
        ax = s.x[j] + d.aim_fwd * f.length[j] * np.sin(np.radians(s.heading[j]))
        ay = s.y[j] + d.aim_fwd * f.length[j] * np.cos(np.radians(s.heading[j]))
        fwd, stbd = deck_offset(h.x[0], h.y[0], ax, ay, s.heading[j])
        self.samples.append((sim.t, float(fwd), float(stbd), float(h.z[0]), float(s.heading[j]),
                             float(h.heading[0]), bool(h.riding[0])))

    def kind(self, k):
        return [e for e in self.events if e["kind"] == k]


def run(sc, seconds, log, until=None):
    sim = Simulation(sc, SimOptions(decision_hz=HZ, physics_hz=HZ))
    sim.observers.append(log)
    steps = int(seconds * HZ)
    for _ in range(steps):
        sim.step()
        if until is not None and until(log):
            break
    return sim


LAND = '[[command]]\nt = 0.0\nentity = "HELO-1"\norder = "land"\non = "CV-63"\n'


@pytest.mark.slow
def test_lands_within_bounded_time_and_stays_in_the_deck_footprint_while_the_carrier_turns(tmp_path):
    sc = scenario(tmp_path, (-1500.0, -2500.0), 45.0, LAND)
    log = Log()
    sim = run(sc, 400, log, until=lambda g: g.kind("land"))
    land = log.kind("land")
    assert land and land[0]["t"] < 240.0  # 2,900 yd from the deck: 3x her speed, then the deck
    deck = DECKS["CV"]
    t_land = land[0]["t"]
    # touch-down: over the footprint, at deck height, heading matched
    _, fwd, stbd, z, sh, hh, _ = log.samples[-1]
    assert abs(fwd) <= deck.half_length and abs(stbd) <= deck.half_width and z == pytest.approx(deck.z)
    assert abs((hh - sh + 180) % 360 - 180) <= 15.0
    # the carrier turns hard to starboard through 120 deg: the helo stays on the same deck spot
    sim.fleet.order(0, 120.0, None)
    log.samples.clear()
    for _ in range(int(300 * HZ)):
        sim.step()
    f = np.array([s[1] for s in log.samples])
    st = np.array([s[2] for s in log.samples])
    zz = np.array([s[3] for s in log.samples])
    turned = (log.samples[-1][4] - log.samples[0][4]) % 360.0
    assert turned == pytest.approx(120.0, abs=2.0)
    assert all(s[6] for s in log.samples)  # riding all the time
    assert np.abs(f).max() <= deck.half_length and np.abs(st).max() <= deck.half_width
    assert np.ptp(f) < 0.5 and np.ptp(st) < 0.5 and np.allclose(zz, deck.z)
    rel = np.array([(s[5] - s[4] + 180) % 360 - 180 for s in log.samples])
    assert np.ptp(rel) < 0.1  # heading turns with the deck
    assert t_land > 0 and sim.air.counts["landings"] == 1


def test_wrong_heading_approach_goes_around_then_lands(tmp_path):
    # ahead of the carrier and flying toward her: over the deck with the heading reversed
    sc = scenario(tmp_path, (0.0, 1500.0), 180.0, LAND)
    log = Log()
    run(sc, 600, log, until=lambda g: g.kind("land"))
    orders = [e for e in log.events if e["kind"] == "order" and e["entity"] == "HELO-1"]
    around = [e for e in orders if "helo-go-around-steer" in e["rules"]]
    land = log.kind("land")
    assert around and land and around[0]["t"] < land[0]["t"]
    # the go-around began over the deck with the heading off by more than helo-align
    t0 = around[0]["t"]
    s = min(log.samples, key=lambda q: abs(q[0] - t0))
    assert abs(s[1]) <= DECKS["CV"].half_length and abs((s[5] - s[4] + 180) % 360 - 180) > 15.0
    _, fwd, stbd, z, sh, hh, riding = log.samples[-1]
    assert riding and abs((hh - sh + 180) % 360 - 180) <= 15.0


@pytest.mark.slow
def test_launch_climbs_to_preset_values_then_hover_over_the_cruiser(tmp_path):
    cmds = LAND + '[[command]]\nt = 300.0\nentity = "HELO-1"\norder = "launch"\n' \
        '[[command]]\nt = 420.0\nentity = "HELO-1"\norder = "hover"\non = "CG-52"\n'
    sc = scenario(tmp_path, (-1500.0, -2500.0), 45.0, cmds)
    log = Log("CG-52")
    sim = run(sc, 1100, log, until=lambda g: g.kind("hover") and g.samples[-1][0] > g.kind("hover")[0]["t"] + 120)
    take = log.kind("takeoff")
    assert take and take[0]["t"] == pytest.approx(300.0)
    climb = [s for s in log.samples if 300.0 < s[0] < 420.0]
    assert max(s[3] for s in climb) == pytest.approx(150.0, abs=5.5)  # preset altitude reached
    orders = [e for e in log.events if e["kind"] == "order" and e["entity"] == "HELO-1" and 300 <= e["t"] < 420]
    assert orders[0]["speed"] == 100.0 and orders[0]["altitude"] == 150.0
    hover = log.kind("hover")
    assert hover and hover[0]["on"] == "CG-52" and hover[0]["t"] < 420.0 + 480.0  # ~6,700 yd out after the climb
    deck = DECKS["CG"]
    held = [s for s in log.samples if s[0] > hover[0]["t"] + 20.0]
    assert len(held) > 400
    assert max(abs(s[1]) for s in held) <= deck.half_length and max(abs(s[2]) for s in held) <= deck.half_width
    assert all(abs(s[3] - (deck.z + 15.0)) < 2.0 for s in held) and not any(s[6] for s in held)
    assert sim.air.counts["takeoffs"] == 1
