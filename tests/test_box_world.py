"""Box world: edge boxes turn ships left toward the centre, the crude collision table outranks them,
ships stay inside the area grown by one tactical diameter for an hour, bad commands explain."""

import json
import subprocess

import numpy as np
import pytest

from oodsim.errors import UserError
from oodsim.ood import OODEngine
from oodsim.shipclass import load_class
from oodsim.sim.simulation import SimOptions, Simulation
from oodsim.world.scenario import load_scenario

AREA = (-6000.0, -5000.0, 6000.0, 5000.0)


def ship(ids, x, y, heading, speed=15.0, cls="CG"):
    n = len(ids)
    return {"id": ids, "cls": [cls] * n, "x": x, "y": y, "heading": heading, "speed": [speed] * n}


def boxes(ids, cells, heading):
    return {"own": ids, "kind": "ship", "cell": cells, "heading": heading, "ordered_heading": heading}


@pytest.mark.parametrize("cell,heading,expect", [
    ("N", 0.0, 210.0),     # 180 deg to the centre: left, in a first stage of 150
    ("S", 150.0, 0.0),     # 150 deg left reaches the inward heading at once
    ("E", 330.0, 270.0),   # 60 deg left (30 would be within box-tolerance)
    ("NW", 200.0, 135.0),  # corner: inward 135, 65 deg left
])
def test_edge_box_turns_left_toward_the_centre(cell, heading, expect):
    eng = OODEngine("box")
    orders = eng.decide(0.0, ship(["A"], [0.0], [0.0], [heading]), boxes=boxes(["A"], [cell], [heading]))
    assert len(orders) == 1 and orders[0].heading == pytest.approx(expect)
    assert orders[0].rules == ["box-edge-turn-left", "box-ship-steer"]
    left = (heading - orders[0].heading) % 360.0
    assert 0.0 < left <= 150.0  # a left turn, the short way for the helmsman


def test_on_station_in_the_middle_or_already_heading_in_gets_no_order():
    eng = OODEngine("box")
    s = ship(["A", "B"], [0.0, 0.0], [0.0, 0.0], [0.0, 170.0])
    assert eng.decide(0.0, s, boxes=boxes(["A", "B"], ["none", "N"], [0.0, 170.0])) == []


def contact_pair(rel_a, rng, tcpa=100.0):
    """A at the origin heading north; B ahead-ish at relative bearing rel_a, range rng."""
    ang = np.radians(rel_a)
    bx, by = rng * np.sin(ang), rng * np.cos(ang)
    s = ship(["A", "B"], [0.0, bx], [0.0, by], [0.0, 180.0])
    c = {"own": [0, 1], "other": [1, 0], "range": [rng, rng], "true_bearing": [rel_a, (rel_a + 180) % 360],
         "rel_bearing": [rel_a, (rel_a + 180 - 180) % 360], "target_angle": [0.0, 0.0], "cpa": [50.0, 50.0],
         "tcpa": [tcpa, tcpa]}
    return s, c


def test_collision_table_outranks_station_keeping():
    eng = OODEngine("box")
    s, c = contact_pair(345.0, 2000.0)  # 340-020 sector: flag inside 3,000 yd
    o = {x.ship: x for x in eng.decide(0.0, s, c, boxes=boxes(["A", "B"], ["N", "none"], [0.0, 180.0]))}
    assert o["A"].rules[-1] == "box-collision-turn-away" and o["A"].priority == 400
    # contact on the port bow: turn to starboard, by the table's turn
    assert o["A"].heading == pytest.approx(eng.params["box_avoid_turn"])


@pytest.mark.parametrize("rel,rng,flag", [(300.0, 2100.0, True), (300.0, 2300.0, False),  # 0.74 x 3,000
                                          (90.0, 1400.0, True), (90.0, 1600.0, False), (180.0, 300.0, False)])
def test_collision_table_ranges_by_relative_bearing(rel, rng, flag):
    s, c = contact_pair(rel, rng)
    o = [x for x in OODEngine("box").decide(0.0, s, c) if x.ship == "A"]
    assert bool(o and o[0].rules[-1] == "box-collision-turn-away") == flag


def test_opening_contact_raises_no_flag_and_colreg_is_selectable():
    s, c = contact_pair(0.0, 1000.0, tcpa=-10.0)
    assert OODEngine("box").decide(0.0, s, c) == []
    eng = OODEngine("box", avoidance="colreg")
    assert "collision.clp" in eng.loaded_files and eng.params["box_table"] == 0.0
    s, c = contact_pair(0.0, 6000.0, tcpa=190.0)
    c["target_angle"] = [0.0, 0.0]
    o = {x.ship: x for x in eng.decide(0.0, s, c)}
    assert o["A"].rules[0] == "colreg-meeting-detect"
    assert eng.params["alter"] <= o["A"].heading < 180.0  # to starboard, at least the smallest alteration


def write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


BOX_SHIPS = """
[scenario]
name = "box-ships"
world = "box"
area = [-6000.0, -5000.0, 6000.0, 5000.0]
duration = 3600
[[entity]]
id = "CG-52"
class = "CG"
x = -2500.0
y = -1500.0
heading = 20.0
speed = 18.0
[[entity]]
id = "CV-63"
class = "CV"
x = 2000.0
y = -2500.0
heading = 350.0
speed = 20.0
"""


class Extent:
    """Largest excursion of every ship beyond the area, each physics step."""

    def __init__(self, area):
        self.area, self.worst = area, {}

    def on_step(self, sim):
        s = sim.fleet.state
        x0, y0, x1, y1 = self.area
        out = np.maximum.reduce([x0 - s.x, s.x - x1, y0 - s.y, s.y - y1])
        for i, sid in enumerate(sim.fleet.ids):
            self.worst[sid] = max(self.worst.get(sid, -np.inf), float(out[i]))

    def on_event(self, sim, record):
        if record["kind"] == "order":
            self.orders.append(record)

    orders: list = []


def test_ships_stay_in_the_area_grown_by_one_tactical_diameter_for_an_hour(tmp_path):
    sc = load_scenario(write(tmp_path, BOX_SHIPS))
    sim = Simulation(sc, SimOptions(decision_hz=1.0, physics_hz=1.0))
    ext = Extent(sc.area)
    ext.orders = []
    sim.observers.append(ext)
    sim.run(3600.0)
    for sid, cls in zip(sim.fleet.ids, sim.fleet.classes):
        assert ext.worst[sid] < load_class(cls).tactical_diameter_yd, (sid, ext.worst[sid])
    turns = [o for o in ext.orders if o["rules"][-1] == "box-ship-steer"]
    assert len(turns) >= 8  # both ships went to the edges and back several times
    assert sim.stats.collisions == 0


@pytest.mark.parametrize("command,needle", [
    ('entity = "HELO-9"\norder = "land"\non = "CV-63"', "command #2: field 'entity'"),
    ('entity = "HELO-1"\norder = "dance"', "command #2: field 'order'"),
    ('entity = "HELO-1"\norder = "fire"\ntarget = "AIR-1"', "command #2: order 'fire' is for a CG entity"),
    ('entity = "CG-52"\norder = "fire"\ntarget = "CV-63"', "command #2: 'fire' cannot refer to 'CV-63'"),
    ('entity = "HELO-1"\norder = "land"\non = "AIR-1"', "command #2: 'land' cannot refer to 'AIR-1'"),
])
def test_a_bad_command_in_a_scenario_names_file_and_command(tmp_path, command, needle):
    text = BOX_SHIPS + """
[[entity]]
id = "HELO-1"
class = "HELO"
x = 0.0
y = 0.0
z = 100.0
heading = 0.0
speed = 80.0
[[entity]]
id = "AIR-1"
class = "AIR"
x = 0.0
y = 60000.0
z = 100.0
heading = 180.0
speed = 480.0
[[command]]
t = 10.0
entity = "HELO-1"
order = "launch"
[[command]]
t = 20.0
""" + command + "\n"
    path = write(tmp_path, text)
    with pytest.raises(UserError) as err:
        load_scenario(path)
    assert path in str(err.value) and needle in str(err.value)


def test_sam_is_not_an_initial_entity(tmp_path):
    text = BOX_SHIPS + '[[entity]]\nid = "S"\nclass = "SAM"\nx = 0.0\ny = 0.0\nheading = 0.0\nspeed = 0.0\n'
    with pytest.raises(UserError, match="field 'class'.*fire"):
        load_scenario(write(tmp_path, text))


def test_oodsim_run_box_smoke(oodsim_cmd, tmp_path):
    res = subprocess.run([*oodsim_cmd, "run", "box", "--duration", "220", "--decision-hz", "5", "--physics-hz", "5",
                          "--out", str(tmp_path), "--quiet"], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    s = json.loads(res.stdout.strip().splitlines()[-1])
    assert s["complete"] and s["collisions"] == 0 and s["entities"] == 5
    assert s["launches"] == 2 and s["impacts"] == 2 and s["landings"] == 1
    kinds = [json.loads(line)["kind"] for line in (tmp_path / "events.jsonl").read_text().splitlines()]
    assert {"launch", "impact", "land"} <= set(kinds)
    import csv

    rows = list(csv.DictReader(open(tmp_path / "tracks.csv")))
    helo = [r for r in rows if r["id"] == "HELO-1" and float(r["t"]) > 200]
    assert helo and all(abs(float(r["z"]) - 20.0) < 0.01 for r in helo)  # on the carrier's deck
    sam = [r for r in rows if r["class"] == "SAM"]
    assert sam and float(sam[0]["z"]) > 48.0  # 1 s after launch: past the 40-yd vertical rise
    assert (tmp_path / "tracks.png").stat().st_size > 20_000
