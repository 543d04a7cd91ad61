"""Frame builders: chart and box geometry for drawing, CPA lines, entity rows and statuses, replay interpolation."""

import json

import numpy as np
import pytest

from oodsim.sensing.contacts import contacts
from oodsim.sim.simulation import Simulation
from oodsim.viewer import frames
from oodsim.viewer.sources import ReplaySource
from oodsim.world.chart import load_chart
from oodsim.world.scenario import load_scenario


def test_chart_message_has_shore_island_zones_and_beacons_in_yards():
    chart = load_chart("roys_lake")
    d = frames.chart_dict(chart)
    json.dumps(d)  # wire-ready
    assert len(d["shore"]) == len(chart.shore) and len(d["islands"]) == len(chart.islands) >= 1
    assert {z["name"] for z in d["zones"]} == set(chart.zones)
    assert {b["name"] for b in d["beacons"]} == set(chart.beacons)
    assert any(z["water"] == "restricted" for z in d["zones"])


def test_box_edges_tile_the_border_of_the_area():
    """Eight edge boxes margin deep; together with the inner box they cover the area exactly."""
    area, margin = (-6000.0, -5000.0, 6000.0, 5000.0), 1500.0
    box = frames.box_dict(area, margin)
    assert len(box["edges"]) == 8
    inner = (12000 - 2 * margin) * (10000 - 2 * margin)
    edges = sum((x1 - x0) * (y1 - y0) for x0, y0, x1, y1 in (e["rect"] for e in box["edges"]))
    assert edges + inner == pytest.approx(12000 * 10000)
    ne = next(e for e in box["edges"] if e["name"] == "NE")["rect"]
    assert ne == [6000 - margin, 5000 - margin, 6000, 5000]


def test_cpa_line_joins_the_two_ships_cpa_points():
    """Head-on at 20 kt each, 4000 yd apart, 200 yd offset: CPA 200 yd after 4000 / (2 x 20 kt) s."""
    x, y, hdg, spd = [0.0, 200.0], [0.0, 4000.0], [0.0, 180.0], [20.0, 20.0]
    lines = frames.cpa_lines(contacts(x, y, hdg, spd), ["A", "B"], x, y, hdg, spd)
    assert len(lines) == 1
    ln = lines[0]
    tc = 4000.0 / (2 * 20.0 * 0.5626)
    assert ln["cpa_yd"] == pytest.approx(200.0, abs=0.5) and ln["tcpa_s"] == pytest.approx(tc, rel=1e-3)
    assert ln["own_cpa"][1] == pytest.approx(ln["other_cpa"][1], abs=1.0)
    assert np.hypot(ln["own_cpa"][0] - ln["other_cpa"][0], ln["own_cpa"][1] - ln["other_cpa"][1]) \
        == pytest.approx(200.0, abs=1.0)
    # opening or distant contacts draw nothing
    assert frames.cpa_lines(contacts(x, y, [180.0, 0.0], spd), ["A", "B"], x, y, [180.0, 0.0], spd) == []


def test_box_simulation_rows_carry_air_entities_with_status():
    sim = Simulation(load_scenario("box"))
    status = frames.EventStatus()
    rows = {r["id"]: r for r in frames.sim_entities(sim, status)}
    assert rows["CG-52"]["cls"] == "CG" and rows["CV-63"]["status"] == "underway"
    assert rows["HELO-1"]["cls"] == "HELO" and rows["HELO-1"]["z"] == pytest.approx(150.0)
    assert rows["HELO-1"]["status"] == "airborne"
    air = [r for r in rows.values() if r["cls"] == "AIR"]
    assert air and all(r["side"] == "hostile" for r in air)
    json.dumps(list(rows.values()))


def test_trails_sample_every_few_seconds_and_forget_the_departed():
    tr = frames.Trails(dt=5.0, points=3)
    for k in range(20):
        rows = [{"id": "A", "x": float(k), "y": 0.0, "z": 0.0}] + ([{"id": "B", "x": 0.0, "y": 0.0, "z": 0.0}] if k < 10 else [])
        tr.update(float(k), rows)
    d = tr.as_dict()
    assert set(d) == {"A"} and [p[0] for p in d["A"]] == [5.0, 10.0, 15.0]
    tr.update(1.0, [{"id": "A", "x": 1.0, "y": 0.0, "z": 0.0}])  # time went back (replay seek): start over
    assert tr.as_dict() == {"A": [[1.0, 0.0, 0.0]]}


def test_replay_interpolates_positions_and_turns_the_short_way(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    (run / "tracks.csv").write_text(
        "t,id,class,x,y,z,heading,speed\n0,CG-1,CG,0,0,0,350,10\n10,CG-1,CG,100,0,0,10,20\n")
    (run / "events.jsonl").write_text('{"t": 5, "entity": "CG-1", "kind": "order", "why": "x", "rules": []}\n')
    src = ReplaySource(run)
    (row,) = src.rows_at(5.0)
    assert row["x"] == pytest.approx(50.0) and row["speed"] == pytest.approx(15.0)
    assert row["heading"] == pytest.approx(0.0, abs=1e-6) or row["heading"] == pytest.approx(360.0)
    assert src.rows_at(100.0) == []  # long after its last row: gone
