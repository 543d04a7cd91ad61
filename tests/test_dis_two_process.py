"""End to end over DIS: two `oodsim run --dis` processes, each owning one ship on a reciprocal course,
see each other only through Entity State PDUs on loopback and both alter to starboard (Rule 14)."""

import csv
import json
import random
import subprocess
from pathlib import Path

import pytest

DATA = Path(__file__).parent / "data"
pytestmark = pytest.mark.realtime  # both processes paced with --realtime --rate 20


def _run_pair(oodsim_cmd, tmp_path, loss):
    port = random.randint(40000, 60000)
    common = ["--dis", "--dis-port", str(port), "--realtime", "--rate", "20", "--quiet", "--duration", "900",
              "--dis-loss", str(loss)]
    procs = {name: subprocess.Popen([*oodsim_cmd, "run", str(DATA / f"dis_head_on_{name}.toml"), *common,
                                     "--out", str(tmp_path / name)], stdout=subprocess.PIPE,
                                    stderr=subprocess.PIPE, text=True) for name in ("a", "b")}
    out = {}
    for name, p in procs.items():
        stdout, stderr = p.communicate(timeout=180)
        assert p.returncode == 0, stderr
        out[name] = json.loads(stdout.strip().splitlines()[-1])
    return out


@pytest.mark.parametrize("loss", [0.0, 0.2])
def test_two_processes_avoid_each_other_over_dis(oodsim_cmd, tmp_path, loss):
    summaries = _run_pair(oodsim_cmd, tmp_path, loss)
    for name, own, other in (("a", "ALPHA", "BRAVO"), ("b", "BRAVO", "ALPHA")):
        s = summaries[name]
        assert s["complete"] and s["collisions"] == 0
        # well clear: 1,000 yd with every PDU; with a fifth of them lost (tracks dead-reckoned through
        # the gaps, processes paced on a shared machine) still far from hull contact (ships < 250 yd long)
        assert s["min_separation_yd"] is not None and s["min_separation_yd"] > (1000.0 if loss == 0 else 500.0)
        assert s["dis"]["received"]["entity_state"] > 20  # the other process's ship, heard
        if loss:
            assert s["dis"]["sent"]["lost_on_purpose"] > 0
        events = [json.loads(line) for line in open(tmp_path / name / "events.jsonl")]
        first = next(e for e in events if e["kind"] == "order")
        assert first["entity"] == own and "meeting" in first["why"] and other in first["why"]
        assert 0 < (first["heading"] - first["prev_heading"]) % 360 < 180  # to starboard
        with open(tmp_path / name / "tracks.csv") as f:
            sources = {(r["id"], r["source"]) for r in csv.DictReader(f)}
        assert (own, "local") in sources and (other, "dis") in sources
