"""Independent minds: `oodsim run --engines per-ship` (one CLIPS environment per OOD-driven ship)
gives the shared environment's orders and tracks, and each ship's engine holds only her own facts."""

import dataclasses
import json

import pytest

from conftest import ROOT, EventLog
from oodsim.cli import main
from oodsim.errors import UserError
from oodsim.ood.facts import contact_frame, ship_frame
from oodsim.ood.split import FrameSplitter
from oodsim.sim.simulation import SimOptions, Simulation
from oodsim.world.scenario import load_scenario

DATA = ROOT / "tests" / "data"


def run(tmp_path, capsys, name, engines, *args):
    """`oodsim run NAME --engines ENGINES ...` in this process: (run folder, summary)."""
    out = tmp_path / engines
    assert main(["run", name, "--quiet", "--engines", engines, "--out", str(out), *args]) == 0
    return out, json.loads(capsys.readouterr().out.strip().splitlines()[-1])


def orders(out):
    """The order records of events.jsonl: (t, entity, heading, speed), in time order."""
    events = [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines()]
    return sorted((e["t"], e["entity"], e["heading"], e["speed"]) for e in events if e["kind"] == "order")


def assert_same_decisions(tmp_path, capsys, name, *args):
    """The shared and the per-ship run of a scenario: the same orders, tracks and rule firings."""
    a, sa = run(tmp_path, capsys, name, "shared", *args)
    b, sb = run(tmp_path, capsys, name, "per-ship", *args)
    assert (sa["engines"], sb["engines"]) == ("shared", "per-ship")
    assert orders(a), "no orders: nothing was compared"
    assert orders(b) == orders(a)
    assert (b / "tracks.csv").read_bytes() == (a / "tracks.csv").read_bytes()
    assert sb["rule_firings"] == sa["rule_firings"]


def test_a_lake_run_decides_the_same_per_ship(tmp_path, capsys):
    assert_same_decisions(tmp_path, capsys, "lake", "--seed", "1", "--duration", "1500")


def test_an_open_water_four_ship_run_decides_the_same_per_ship(tmp_path, capsys):
    assert_same_decisions(tmp_path, capsys, str(DATA / "four_ships_ood.toml"), "--duration", "1500")


def test_lake_seed_3_decides_the_same_per_ship(tmp_path, capsys):
    """Fails with today's collision.clp: at t = 1990.9 s the cruiser and the carrier, each giving way
    with her turn blocked by the shore, both meet colreg-close-quarters-blocked-stop.  In one shared
    environment the cruiser stops first, and the carrier's rule, which also reads the cruiser's
    encounter (`(not (encounter (own ?c) (other ?o) ... (speed 0)))`), lets her go on; each in her
    own environment, both stop."""
    assert_same_decisions(tmp_path, capsys, "lake", "--seed", "3", "--duration", "2100")


def test_the_carrier_giving_way_to_the_stopping_oiler_decides_the_same_per_ship(tmp_path, capsys):
    """Fails with today's collision.clp: at t = 543.3 s the oiler stops for the carrier
    (colreg-close-quarters-blocked-stop); in one shared environment the carrier, her turn blocked,
    stops too (colreg-give-way-blocked-stop-for-stopping reads the oiler's encounter: `(encounter
    (own ?c) (other ?o) ... (speed 0))`, 755 yd apart at the closest); each in her own environment,
    the carrier cannot know of the oiler's stop, goes on at 7.5 kt and passes 378 yd off."""
    assert_same_decisions(tmp_path, capsys, "lake-giveway-stopping-aor", "--duration", "700")


def lake(engines, seconds, **changes):
    scenario = load_scenario("lake", seed=3)
    if changes:
        scenario = dataclasses.replace(scenario, entities=[dataclasses.replace(e, **changes.get(e.id, {}))
                                                           for e in scenario.entities])
    sim = Simulation(scenario, SimOptions(engines=engines))
    sim.run(seconds)
    return sim


def test_each_ship_decides_from_her_own_facts_and_contacts_only():
    sim = lake("per-ship", 30.0)
    assert sorted(sim.engine.engines) == sorted(sim.fleet.ids)
    for sid, eng in sim.engine.engines.items():
        assert [f.split()[2] for f in eng.facts("ship")] == [f"{sid})"]
        contacts = eng.facts("contact")
        assert len(contacts) == len(sim.fleet) - 1  # the other two, as she perceives them
        assert all(f"(own {sid})" in c for c in contacts)
        assert all(f"(own {sid})" in f for f in eng.facts("shore") + eng.facts("zone"))


def test_a_fixed_ship_gets_no_engine_and_the_shared_engine_sees_every_ship():
    per_ship = lake("per-ship", 5.0, **{"AOR-1": {"behavior": "fixed"}})
    assert sorted(per_ship.engine.engines) == ["CG-52", "CV-63"]
    shared = lake("shared", 5.0)
    assert len(shared.engine.facts("ship")) == 3 and len(shared.engine.facts("contact")) == 6


TWO_SHIPS = """[scenario]
world = "open"
{engines}
[[entity]]
id = "A"
class = "CG"
x = 0.0
y = -6000.0
heading = 0.0
speed = 15.0
goal = [0.0, 8000.0]

[[entity]]
id = "B"
class = "AOR"
x = 6000.0
y = 0.0
heading = 270.0
speed = 12.0
goal = [-8000.0, 0.0]
"""


def test_the_scenario_can_ask_for_per_ship_engines_and_the_option_wins(tmp_path, capsys):
    toml = tmp_path / "crossing.toml"
    toml.write_text(TWO_SHIPS.format(engines='engines = "per-ship"'))
    assert Simulation(load_scenario(str(toml))).summary()["engines"] == "per-ship"
    _, summary = run(tmp_path, capsys, str(toml), "shared", "--duration", "10")
    assert summary["engines"] == "shared"


def test_bad_engines_are_one_line_errors_exit_2(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["run", "lake", "--engines", "each", "--out", str(tmp_path / "x")])
    err = capsys.readouterr().err.strip()
    assert exc.value.code == 2 and "--engines" in err and "per-ship" in err and "\n" not in err
    toml = tmp_path / "bad.toml"
    toml.write_text(TWO_SHIPS.format(engines='engines = "each"'))
    with pytest.raises(UserError, match="engines.*shared, per-ship"):
        load_scenario(str(toml))


def box_run(engines, seconds):
    """The box world's first 15 s, its helicopter told to land at 2 s and the cruiser to fire at 5 s:
    (sim, events)."""
    scenario = load_scenario("box")
    land, fire = scenario.commands[:2]
    scenario = dataclasses.replace(scenario, commands=[dataclasses.replace(land, t=2.0),
                                                       dataclasses.replace(fire, t=5.0)])
    sim = Simulation(scenario, SimOptions(engines=engines))
    log = EventLog(sim)
    sim.run(seconds)
    return sim, sorted(log.events, key=lambda e: (e["t"], e["entity"], e["kind"]))


def test_air_entities_decide_in_one_engine_and_a_ships_fire_in_hers():
    shared, a = box_run("shared", 15.0)
    per_ship, b = box_run("per-ship", 15.0)
    assert sorted(per_ship.engine.engines) == ["CG-52", "CV-63"] and per_ship.engine._air is not None
    assert [e["shooter"] for e in b if e["kind"] == "launch"] == ["CG-52"]  # her `fire`, in her engine
    assert any(e["kind"] == "order" for e in b) and b == a
    air = per_ship.engine._air
    assert air.facts("ship") == [] and air.facts("helo") and "land" in " ".join(air.facts("helo-task"))
    assert len(per_ship.engine.engines["CG-52"].facts("threat")) == 2  # the two strike fighters she sees
    for name in ("x", "y", "heading", "u"):
        assert (getattr(per_ship.fleet.state, name) == getattr(shared.fleet.state, name)).all()


def test_a_share_is_reused_only_while_it_sees_the_frames_numbers():
    ships = ship_frame({"id": ["A", "B", "C"], "x": [0.0, 1000.0, 0.0], "y": [0.0, 0.0, 1000.0],
                        "heading": 0.0, "speed": 10.0})
    pairs = {"own": [0, 0, 1, 2], "other": [1, 2, 0, 0], "range": [1000.0, 1000.0, 1000.0, 1000.0],
             "true_bearing": 0.0, "rel_bearing": 0.0, "target_angle": 0.0, "cpa": 0.0, "tcpa": 0.0}
    contacts, splitter = contact_frame(pairs, ships), FrameSplitter()
    first = splitter.split(ships, contacts, None, None)
    assert [(sid, len(f[1])) for sid, f in first] == [("A", 2), ("B", 1), ("C", 1)]
    contacts.num[2, 0] = 1500.0  # (the fused cycle rewrites its buffers in place)
    again = splitter.split(ships, contacts, None, None)
    assert again is first and again[1][1][1].num[0, 0] == 1500.0
    mixed = contact_frame({**pairs, "own": [1, 0, 0, 2], "other": [0, 1, 2, 0]}, ships)
    shares = splitter.split(ships, mixed, None, None)
    mixed.num[0, 0] = 2500.0  # B's row: her share is a copy, so the next call must cut it again
    assert splitter.split(ships, mixed, None, None)[1][1][1].num[0, 0] == 2500.0 != shares[1][1][1].num[0, 0]
