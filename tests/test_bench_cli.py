"""`oodsim bench`: the JSON contract, the baseline slice, and the DIS-split fleet seeing itself whole."""

import json
import subprocess

import pytest


def bench(cmd, *args):
    res = subprocess.run([*cmd, "bench", "--quiet", *args], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout.strip().splitlines()[-1])


def test_bench_reports_throughput_and_the_baseline(oodsim_cmd):
    out = bench(oodsim_cmd, "--ships", "30", "--duration", "5", "--baseline-seconds", "1")
    for key in ("ships", "sim_seconds", "wall_seconds", "realtime_factor", "physics_hz", "decision_hz",
                "ship_decisions_per_s", "baseline_ship_decisions_per_s", "speedup_vs_baseline", "peak_rss_mb"):
        assert out[key] is not None, key
    assert out["ships"] == 30 and out["sim_seconds"] == 5.0 and out["physics_hz"] >= 30
    assert out["ship_decisions_per_s"] * out["wall_seconds"] == pytest.approx(30 * 50, rel=1e-2)  # 10 Hz x 5 s
    assert out["baseline_ship_decisions_per_s"] > 0


def test_split_fleet_sees_the_other_half_over_dis(oodsim_cmd):
    # 6 s: past one 5-s heartbeat, so a first datagram lost on a loaded machine is sent again
    out = bench(oodsim_cmd, "--ships", "40", "--duration", "6", "--processes", "2")
    assert out["processes"] == 2 and len(out["workers"]) == 2
    for w in out["workers"]:
        assert w["ships"] == 20
        assert w["remote_seen"] == 20  # every ship of the other process, heard as Entity State PDUs


def test_bad_ship_count_exits_2(oodsim_cmd):
    res = subprocess.run([*oodsim_cmd, "bench", "--ships", "0"], capture_output=True, text=True)
    assert res.returncode == 2 and "--ships" in res.stderr and "Traceback" not in res.stderr


def test_scenario_bench_runs_the_lake_and_accounts_for_the_time(oodsim_cmd, tmp_path):
    out = bench(oodsim_cmd, "--scenario", "lake", "--duration", "60", "--phases")
    assert out["scenario"] == "lake" and out["ships"] == 3 and out["sim_seconds"] == 60.0
    assert out["physics_hz"] == 10.0 and out["decision_hz"] == 10.0  # the run defaults, not traffic's 30 Hz
    assert out["ship_decisions_per_s"] * out["wall_seconds"] == pytest.approx(3 * 600, rel=1e-2)
    ph = out["phases_us_per_cycle"]
    parts = ph["sense"] + ph["ood_facts"] + ph["clips_run"] + ph["incidents"] + ph["physics_and_rest"]
    assert parts == pytest.approx(ph["total"], abs=0.5)  # every microsecond of the wall time is in one phase
    assert min(ph["sense"], ph["ood_facts"], ph["clips_run"], ph["incidents"]) > 0
    assert ph["total"] == pytest.approx(out["wall_seconds"] / 600 * 1e6, rel=0.01)


def test_scenario_bench_general_path_decides_the_same(oodsim_cmd):
    fused = bench(oodsim_cmd, "--scenario", "lake", "--duration", "120")
    general = bench(oodsim_cmd, "--scenario", "lake", "--duration", "120", "--general")
    assert (fused["cycle"], general["cycle"]) == ("fused", "general")
    for key in ("orders", "rule_firings", "facts_written", "min_separation_yd", "collisions", "groundings"):
        assert fused[key] == general[key], key


def test_scenario_bench_shared_and_per_ship_engines_side_by_side(oodsim_cmd):
    out = bench(oodsim_cmd, "--scenario", "lake", "--duration", "120", "--engines", "both")
    shared, per_ship = out["engines"]["shared"], out["engines"]["per-ship"]
    assert (shared["engines"], per_ship["engines"]) == ("shared", "per-ship")
    for key in ("orders", "rule_firings", "facts_written", "min_separation_yd"):
        assert shared[key] == per_ship[key], key
    assert out["per_ship_slowdown"] == pytest.approx(shared["realtime_factor"] / per_ship["realtime_factor"], abs=0.01)


def test_phases_of_per_ship_engines_exit_2(oodsim_cmd):
    res = subprocess.run([*oodsim_cmd, "bench", "--scenario", "lake", "--phases", "--engines", "per-ship"],
                         capture_output=True, text=True)
    assert res.returncode == 2 and res.stderr.strip().startswith("oodsim: error: --phases: with --engines shared")


def test_unknown_scenario_exits_2(oodsim_cmd):
    res = subprocess.run([*oodsim_cmd, "bench", "--scenario", "no-such-sea"], capture_output=True, text=True)
    assert res.returncode == 2 and "no-such-sea" in res.stderr and "Traceback" not in res.stderr
