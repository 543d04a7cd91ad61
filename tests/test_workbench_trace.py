"""`oodsim run --trace RULE|all`: each firing with the facts it matched, in trace.log and summary.json."""

import json
import re
import subprocess

from oodsim.ood import OODEngine
from test_ood_engine import contacts, meeting


def run(cmd, *argv):
    return subprocess.run(cmd + list(argv), capture_output=True, text=True, timeout=300)


def test_trace_writes_each_firing_of_a_named_rule_with_its_matched_facts(oodsim_cmd, tmp_path):
    out = tmp_path / "run"
    res = run(oodsim_cmd, "run", "imazu-01", "--duration", "520", "--decision-hz", "2", "--physics-hz", "2",
              "--quiet", "--trace", "colreg-meeting-detect", "--out", str(out))
    assert res.returncode == 0, res.stderr
    log = (out / "trace.log").read_text()
    fires = re.findall(r"^t=([0-9.]+) s  FIRE (\S+)$", log, re.M)
    assert fires and {r for _, r in fires} == {"colreg-meeting-detect"}
    block = log.split("FIRE colreg-meeting-detect\n")[1].split("\nt=")[0]
    facts = re.findall(r"^    f-\d+\s+(\(\S+.*\))$", block, re.M)
    assert any(f.startswith("(risk (own OWN) (other TS1))") for f in facts)
    assert any(f.startswith("(contact (own OWN) (other TS1) (range ") for f in facts)
    assert any(f.startswith("(ship (id OWN) ") for f in facts)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["trace_firings"] == len(fires) == summary["trace_by_rule"]["colreg-meeting-detect"]
    orders = [json.loads(ln) for ln in (out / "events.jsonl").read_text().splitlines() if '"order"' in ln]
    assert orders and "colreg-meeting-detect" in orders[0]["rules"]


def test_trace_of_an_unknown_rule_exits_2_before_writing(oodsim_cmd, tmp_path):
    res = run(oodsim_cmd, "run", "imazu-01", "--duration", "5", "--trace", "colreg-nosuch-rule",
              "--out", str(tmp_path / "o"))
    assert res.returncode == 2 and "--trace: no rule named 'colreg-nosuch-rule'" in res.stderr
    assert "Traceback" not in res.stderr and not (tmp_path / "o").exists()


def test_engine_trace_all_then_untrace_leaves_printout_alone(tmp_path):
    p = tmp_path / "say.clp"
    p.write_text('(defrule user-say-hello (ship (id ?o)) => (printout t "hello " ?o crlf))\n')
    eng = OODEngine("open", extra_rule_files=[p])
    seen = []
    names = eng.trace(["all"], lambda rule, facts: seen.append((rule, [t for _, t in facts])))
    assert "user-say-hello" in names and "colreg-meeting-detect" in names
    eng.decide(0.0, meeting(), contacts(meeting()))
    rules = [r for r, _ in seen]
    assert {"colreg-contact-risk-flag", "colreg-meeting-detect", "user-say-hello"} <= set(rules)
    assert all(facts for r, facts in seen if r == "user-say-hello")
    assert sorted(eng.drain_output()) == ["hello A", "hello B"]  # FIRE lines are not printout
    eng.untrace()
    n = len(seen)
    eng.decide(0.1, {**meeting(), "heading": [1.0, 181.0]}, contacts(meeting()))
    assert len(seen) == n and eng.last_firings > 0
