"""`oodsim eval` end to end: a small lake Monte Carlo, two Imazu cases, bad input."""

import json
import subprocess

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
])
def test_eval_bad_input_is_one_line_and_exit_2(oodsim_cmd, tmp_path, args, needle):
    p = run_eval(oodsim_cmd, *args, "--out", str(tmp_path / "x"), timeout=60)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in p.stderr
    assert not (tmp_path / "x").exists()
