"""`oodsim eval` end to end: a small lake Monte Carlo, two Imazu cases, bad input."""

import json
import subprocess

import numpy as np
import pytest


def run_eval(oodsim_cmd, *args, timeout=240):
    return subprocess.run(oodsim_cmd + ["eval", *args], capture_output=True, text=True, timeout=timeout)


def test_eval_lake_two_runs_writes_runs_report_and_json(oodsim_cmd, tmp_path):
    out = tmp_path / "ev"
    p = run_eval(oodsim_cmd, "lake", "--runs", "2", "--hours", "0.05", "--out", str(out))
    assert p.returncode == 0, p.stderr
    res = json.loads(p.stdout.strip().splitlines()[-1])
    assert res["runs"] == 2 and res["seeds"] == [1, 2]
    assert res["ship_hours"] == pytest.approx(2 * 3 * 0.05, rel=1e-3)  # 3 ships x 180 s x 2 runs
    for key in ("collisions", "groundings", "near_misses"):
        assert isinstance(res[key], int) and res[key] >= 0
    assert 0 < res["min_separation_yd"] < 20000
    assert set(res["colreg"]) == {"rule8", "rule14", "rule15", "rule17"}
    report = (out / "report.md").read_text(encoding="utf-8")
    for run in ("run-001", "run-002"):
        assert f"]({run}/)" in report
        for name in ("tracks.csv", "events.jsonl", "summary.json", "tracks.png"):
            assert (out / run / name).is_file(), (run, name)
        assert json.loads((out / run / "summary.json").read_text())["sim_seconds"] == pytest.approx(180.0)
    seeds = {json.loads((out / r / "summary.json").read_text())["seed"] for r in ("run-001", "run-002")}
    assert seeds == {1, 2}
    assert (out / "closest_approach.png").is_file() and (out / "min_separation.png").is_file()


def test_eval_imazu_two_cases_table_rows(oodsim_cmd, tmp_path):
    out = tmp_path / "im"  # a 21-min cap: past both closest approaches, short of the goals
    p = run_eval(oodsim_cmd, "imazu", "--cases", "1,2", "--hours", "0.35", "--out", str(out), "--quiet")
    assert p.returncode == 0, p.stderr
    res = json.loads(p.stdout.strip().splitlines()[-1])
    rows = {r["case"]: r for r in res["cases"]}
    assert sorted(rows) == [1, 2]
    for case, situation in ((1, "head-on"), (2, "crossing-starboard")):
        row = rows[case]
        assert [t["situation"] for t in row["targets"]] == [situation]
        assert row["first_change_check"] == "starboard"
        assert row["first_change_dir"] == "starboard" and row["first_change_ok"] is True
        assert row["first_change_deg"] >= 30 and row["first_change_rules"][0].startswith("colreg-")
        assert row["min_distance_yd"] >= 1000 and row["collisions"] == 0
        assert row["sim_seconds"] == pytest.approx(0.35 * 3600) and row["arrived"] is False and not row["pass"]
    assert res["failed"] == [1, 2] and res["colreg"]["rule14"]["pass"] == 1
    assert (out / "imazu_grid.png").is_file()
    report = (out / "report.md").read_text(encoding="utf-8")
    assert "| [01](imazu-01/)" in report and "| [02](imazu-02/)" in report


@pytest.mark.parametrize("args, needle", [
    (["lake", "--runs", "0"], "--runs"),
    (["lake", "--hours", "-1"], "--hours"),
    (["no-such-scenario", "--runs", "1"], "no-such-scenario"),
    (["imazu", "--cases", "23"], "--cases"),
    (["lake-9", "--runs", "1"], "lake-9"),
    (["noncoop", "--cases", "ram"], "--cases"),
    (["abreast", "--cases", "1"], "--cases"),
])
def test_eval_bad_input_is_one_line_and_exit_2(oodsim_cmd, tmp_path, args, needle):
    p = run_eval(oodsim_cmd, *args, "--out", str(tmp_path / "x"), timeout=60)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in p.stderr
    assert not (tmp_path / "x").exists()


def last_json(p):
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout.strip().splitlines()[-1])


def test_eval_noncoop_family_scores_own_ship_against_the_target_from_the_tracks(oodsim_cmd, tmp_path):
    import csv

    out = tmp_path / "nc"
    res = last_json(run_eval(oodsim_cmd, "noncoop", "--runs", "2", "--cases", "port-turn-head-on,hold-crossing",
                             "--hours", "0.5", "--seed", "5", "--out", str(out), "--quiet"))
    assert res["family"] == "noncoop" and res["seeds"] == [5, 6] and res["runs"] == 2
    assert [c["variant"] for c in res["cases"]] == ["port-turn-head-on", "hold-crossing"]
    for case, run in zip(res["cases"], ("run-001", "run-002")):
        text = (out / run / "scenario.toml").read_text()
        assert "seed = " + str(case["seed"]) in text
        xy = {}
        with open(out / run / "tracks.csv", newline="") as f:
            for row in csv.DictReader(f):
                xy.setdefault(row["id"], []).append((float(row["x"]), float(row["y"])))
        own, tgt = np.array(xy["OWN"]), np.array(xy["TGT"])
        assert case["min_distance_yd"] == pytest.approx(np.hypot(*(own - tgt).T).min(), abs=0.2)
        assert case["pass"] == (case["min_distance_yd"] >= 500 and case["collisions"] == 0)
    turned = res["cases"][0]["targets"][0]
    assert 'behavior = "port-turn"' in (out / "run-001" / "scenario.toml").read_text()
    assert turned["t_turn"] == pytest.approx(turned["turn_at"], abs=0.11)
    assert res["cases"][1]["targets"][0]["t_turn"] is None
    assert res["passed"] + len(res["failed_seeds"]) == 2 and set(res["by_variant"]) == {"port-turn-head-on", "hold-crossing"}
    assert (out / "worst_cases.png").is_file() and "## Family `noncoop`" in (out / "report.md").read_text()


def test_eval_abreast_family_is_a_lake_monte_carlo_with_family_fields(oodsim_cmd, tmp_path):
    out = tmp_path / "ab"
    res = last_json(run_eval(oodsim_cmd, "abreast", "--runs", "2", "--hours", "0.05", "--out", str(out), "--quiet"))
    assert res["family"] == "abreast" and res["ship_hours"] == pytest.approx(2 * 2 * 0.05, rel=1e-3)
    for key in ("collisions", "groundings", "near_misses", "colreg", "incident_runs", "min_separation_yd"):
        assert key in res
    for case in res["cases"]:
        assert 200 <= case["spacing_yd"] <= 600 and case["pass"] == (case["collisions"] == case["groundings"] == 0)
        assert case["min_separation_yd"] <= case["spacing_yd"] + 1.0  # they start that close
    assert res["collision_runs"] == [c["seed"] for c in res["cases"] if c["collisions"]]
    assert (out / "worst_cases.png").is_file()
