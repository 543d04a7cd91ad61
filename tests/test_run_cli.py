"""`oodsim run` and `oodsim why`: the output contract, every built-in scenario, clean failures."""

import csv
import json
import subprocess

import pytest

from oodsim.world.scenario import builtin_scenarios


def run(cmd, *args, timeout=300):
    return subprocess.run([*cmd, *args], capture_output=True, text=True, timeout=timeout)


def test_lake_run_writes_the_contract_files(oodsim_cmd, tmp_path):
    res = run(oodsim_cmd, "run", "lake", "--duration", "300", "--seed", "3", "--out", str(tmp_path), "--quiet")
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout.strip().splitlines()[-1])
    on_disk = json.loads((tmp_path / "summary.json").read_text())
    for key in ("scenario", "sim_seconds", "wall_seconds", "realtime_factor", "entities", "decision_cycles",
                "orders", "rule_firings", "collisions", "groundings", "min_separation_yd"):
        assert key in summary and key in on_disk, key
    assert summary["sim_seconds"] == 300.0 and summary["entities"] == 3
    assert summary["decision_cycles"] == 3000  # 10 Hz default
    assert summary["rule_firings"] > 0
    with open(tmp_path / "tracks.csv") as f:
        rows = list(csv.DictReader(f))
    assert {"t", "id", "class", "x", "y", "z", "heading", "speed", "rudder", "rpm", "turn_rate"} <= set(rows[0])
    assert {r["id"] for r in rows} == {"CG-52", "CV-63", "AOR-1"}
    events = [json.loads(line) for line in (tmp_path / "events.jsonl").read_text().splitlines()]
    assert all({"t", "entity", "kind"} <= set(e) for e in events)
    orders = [e for e in events if e["kind"] == "order"]
    assert len(orders) == summary["orders"]
    for o in orders:
        assert {"heading", "speed", "prev_heading", "prev_speed", "rules", "why"} <= set(o)
        assert o["rules"] and o["why"]
    assert (tmp_path / "tracks.png").stat().st_size > 20_000


@pytest.mark.parametrize("name", builtin_scenarios())
def test_every_builtin_scenario_runs(oodsim_cmd, tmp_path, name):
    res = run(oodsim_cmd, "run", name, "--duration", "120", "--seed", "1", "--out", str(tmp_path), "--quiet")
    assert res.returncode == 0, res.stderr
    s = json.loads(res.stdout.strip().splitlines()[-1])
    assert s["complete"] and s["collisions"] == 0 and s["groundings"] == 0


def test_why_prints_the_decision_timeline(oodsim_cmd, tmp_path):
    assert run(oodsim_cmd, "run", "imazu-01", "--duration", "900", "--out", str(tmp_path), "--quiet").returncode == 0
    res = run(oodsim_cmd, "why", str(tmp_path), "--entity", "OWN")
    assert res.returncode == 0
    assert "meeting" in res.stdout and "why:" in res.stdout and "rules:" in res.stdout
    assert "colreg" in res.stdout


def test_bad_scenario_exits_2_and_writes_nothing(oodsim_cmd, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[scenario]\nworld = "open"\n[[entity]]\nid = "X"\nclass = "DDG"\nx = 0.0\ny = 0.0\n'
                   'heading = 0.0\nspeed = 5.0\n')
    out = tmp_path / "out"
    res = run(oodsim_cmd, "run", str(bad), "--out", str(out))
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert str(bad) in res.stderr and "field 'class'" in res.stderr
    assert not out.exists()


def test_broken_rule_file_names_file_and_line(oodsim_cmd, tmp_path):
    clp = tmp_path / "mine.clp"
    clp.write_text("; a comment\n(defrule broken\n  (ship (id ?x)\n  =>\n  (assert (order (ship ?x))))\n"
                   "(defrule worse (nosuchtemplate (a 1)) => )\n")
    res = run(oodsim_cmd, "run", "lake", "--rules", str(clp), "--out", str(tmp_path / "o"))
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert str(clp) in res.stderr and "line" in res.stderr
    assert not (tmp_path / "o").exists()


def test_why_on_a_folder_that_is_not_a_run(oodsim_cmd, tmp_path):
    res = run(oodsim_cmd, "why", str(tmp_path))
    assert res.returncode == 2 and "not a run folder" in res.stderr
