"""`oodsim trial`: JSON contract on the last stdout line, a PNG, and clean errors for bad input."""

import json
import subprocess

import pytest


def run(cmd, *args):
    return subprocess.run([*cmd, *args], capture_output=True, text=True, timeout=120)


def test_turn_trial_prints_json_and_writes_png(oodsim_cmd, tmp_path):
    res = run(oodsim_cmd, "trial", "turn", "--class", "CV", "--speed", "20", "--out", str(tmp_path))
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout.strip().splitlines()[-1])
    for key in ("advance_yd", "transfer_yd", "tactical_diameter_yd", "steady_turn_rate_dps",
                "speed_loss_kts", "max_roll_deg"):
        assert out[key] > 0, key
    assert (tmp_path / "trial_turn_CV.png").stat().st_size > 10_000


def test_zigzag_and_stop_fields(oodsim_cmd, tmp_path):
    z = json.loads(run(oodsim_cmd, "trial", "zigzag", "--rudder", "20", "--out", str(tmp_path)).stdout.splitlines()[-1])
    assert {"first_overshoot_deg", "second_overshoot_deg", "initial_turning_time_s"} <= set(z)
    s = json.loads(run(oodsim_cmd, "trial", "stop", "--class", "AOR", "--out", str(tmp_path)).stdout.splitlines()[-1])
    assert s["track_reach_yd"] > 0 and s["time_to_stop_s"] > 0


@pytest.mark.parametrize("args,needle", [
    (["--class", "DDG"], "--class"),
    (["--speed", "-5"], "--speed"),
    (["--speed", "45"], "--speed"),
    (["--rudder", "40"], "--rudder"),
])
def test_bad_input_is_one_line_exit_2(oodsim_cmd, tmp_path, args, needle):
    res = run(oodsim_cmd, "trial", "turn", "--out", str(tmp_path), *args)
    assert res.returncode == 2
    assert "Traceback" not in res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "allowed" in lines[0] or "expected" in lines[0]
