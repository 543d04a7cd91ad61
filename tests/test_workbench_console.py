"""`oodsim console`: a CLIPS prompt on a running scenario, driven through a pipe."""

import re
from pathlib import Path
import subprocess

from oodsim.workbench.console import split_expressions

MEETING_60 = (Path(__file__).parent / "data" / "meeting_60.clp").read_text()


def console(cmd, script, *extra):
    return subprocess.run(cmd + ["console", "imazu-01", "--decision-hz", "2", "--physics-hz", "2", *extra],
                          input=script, capture_output=True, text=True, timeout=120)


def test_console_answers_facts_asserts_steps_and_quits(oodsim_cmd, tmp_path):
    rules = tmp_path / "meeting60.clp"
    rules.write_text(MEETING_60)
    script = "\n".join([
        "(facts)", "step", "(facts)", "(assert (marker 7))", "(facts)", "(bogus 1)", "?*alter*",
        "(+ 1", "   2)", f'(load "{rules}")', "(retract 1)", "step 2", "(facts 1 1)", "(ppdefrule colreg-meeting-detect)",
        "orders", "run 520", "orders", "(agenda)", "status", "quit", "(facts)"]) + "\n"
    res = console(oodsim_cmd, script)
    assert res.returncode == 0, res.stderr
    out = res.stdout
    assert out.startswith("oodsim console: scenario imazu-01 (world open), 2 ships (OWN, TS1)")
    chunks = out.split("CLIPS> ")
    assert chunks[1] == ""  # no facts before the first decision cycle
    assert chunks[2].startswith("t=0.5 s (1 decision cycle)")
    assert re.search(r"^f-1\s+\(ship \(id OWN\) \(class CG\)", chunks[3], re.M)
    assert re.search(r"^f-2\s+\(ship \(id TS1\) \(class AOR\)", chunks[3], re.M)
    assert re.search(r"^f-\d+\s+\(intent \(own OWN\) \(level 100\)", chunks[3], re.M)
    assert re.match(r"<Fact-(\d+)>", chunks[4])
    assert "(marker 7)" in chunks[5]
    assert "Missing function declaration for 'bogus'" in chunks[6]
    assert chunks[7].strip() == "30.0"
    assert chunks[8].strip() == "3"  # (+ 1 2) over two lines
    assert f"loaded {rules}: 1 rule (1 replacing built-in: colreg-meeting-detect)" in chunks[9]
    assert chunks[11].startswith("t=1.5 s (2 decision cycles)")
    assert chunks[12].strip() == ""  # f-1 retracted; the ship came back under a new index
    assert "Meeting: this user turns 60 to starboard." in chunks[13]
    assert "no orders yet" in chunks[14]
    assert re.search(r"^\[t=\d+\.\d s\] OWN: steer 060\.0 \(was 000\.0\) — meeting: .*\[colreg-meeting-detect",
                     chunks[15], re.M), chunks[15]
    assert "TS1:" not in chunks[15]  # fixed behaviour: no orders for the target ship
    assert chunks[16].startswith("[t=489.5 s] OWN: steer 060.0") and chunks[16].count("\n") == 1
    assert "t=521.5 s of" in chunks[18] and "OWN" in chunks[18]
    assert out.rstrip().endswith("bye at t=521.5 s")
    assert "Traceback" not in res.stderr


def test_console_resume_pause_reset_clear_and_end_of_input(oodsim_cmd):
    res = console(oodsim_cmd, "resume\nresume\npause\n(clear)\n(rules)\n(reset)\n(facts)\nstep\nstep x\n",
                  "--rate", "20")
    assert res.returncode == 0, res.stderr
    out = res.stdout
    assert "running from t=0.0 s at 20x" in out and "running in the background; pause first" in out and "paused at t=" in out
    assert "(clear) would remove the fact templates" in out and "colreg-meeting-detect" in out
    assert "reset: facts and memory forgotten" in out
    assert "step: expected a number, got 'x'" in out
    assert re.search(r"bye at t=\d+\.\d s\s*$", out)  # end of input quits cleanly


def test_console_bad_scenario_and_rules_exit_2(oodsim_cmd, tmp_path):
    bad = tmp_path / "bad.clp"
    bad.write_text("(defrule user-x (ship (id ?o) =>\n")
    res = subprocess.run(oodsim_cmd + ["console", "imazu-01", "--rules", str(bad)], input="quit\n",
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 2 and f"{bad}, line" in res.stderr and "Traceback" not in res.stderr


def test_split_expressions_keeps_strings_comments_and_open_parentheses():
    assert split_expressions('(facts) (assert (a "x)" b)) ?*g*\n') == (['(facts)', '(assert (a "x)" b))', "?*g*"], "")
    assert split_expressions("(defrule x\n  (a)\n") == ([], "(defrule x\n  (a)\n")
    assert split_expressions("(a) ; (b\n") == (["(a)"], "")
