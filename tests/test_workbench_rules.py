"""`oodsim rules check` and `oodsim rules list`; a user rule replaces a built-in of the same name."""

from pathlib import Path
import json
import subprocess

import pytest

from oodsim.cli import main
from oodsim.ood import OODEngine

GOOD = '''; a user file
(defrule user-cruiser-steer-carrier
  "Steer the carrier's true bearing + 30."
  (declare (salience ?*transit*))
  (contact (own ?o) (other ?c) (other-class CV) (true-bearing ?tb))
  =>
  (assert (order (ship ?o) (heading (norm360 (+ ?tb 30))) (rule user-cruiser-steer-carrier))))
'''
MEETING_60 = (Path(__file__).parent / "data" / "meeting_60.clp").read_text()


def clp(tmp_path, text, name="user.clp"):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def cli(capsys, *argv):
    rc = main(list(argv))
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_check_good_file_exits_0_with_rule_count(tmp_path, capsys):
    rc, out, _ = cli(capsys, "rules", "check", clp(tmp_path, GOOD))
    assert rc == 0 and out.strip() == f"ok: 1 rule in {tmp_path / 'user.clp'}"


def test_check_names_the_builtin_an_override_replaces(tmp_path, capsys):
    rc, out, _ = cli(capsys, "rules", "check", "--world", "open", clp(tmp_path, MEETING_60))
    assert rc == 0 and "replacing built-in colreg-meeting-detect (collision.clp)" in out


@pytest.mark.parametrize("body, line, words", [
    ("(defrule user-bad-syntax\n  (ship (id ?o)\n  =>\n  (assert (order (ship ?o))))\n", 4, "Syntax Error"),
    ("\n(defrule user-bad-slot (ship (id ?o) (colour red)) => )\n", 3, "Invalid slot 'colour'"),
    ("\n\n(defrule user-bad-fn (ship (id ?o)) => (steer-now ?o))\n", 4, "Missing function declaration for 'steer-now'"),
    ("(defrule user-bad-template (shipp (id ?o)) => )\n", 2, "shipp"),
])
def test_check_reports_file_line_and_clips_message_exit_2(tmp_path, capsys, body, line, words):
    path = clp(tmp_path, "; user rules\n" + body)
    rc, out, _ = cli(capsys, "rules", "check", path)
    first = out.splitlines()[0]
    assert rc == 2
    assert first.startswith(f"{path}, line {line}: ") and words in first, first
    assert out.splitlines()[-1] == "1 problem in 1 of 1 file"


def test_check_reports_every_problem_in_every_file(tmp_path, capsys):
    a = clp(tmp_path, "(defrule a-b-c (ship (idd ?o)) => )\n(defrule d-e-f (ship (id ?o)) => (bogus))\n", "a.clp")
    b = clp(tmp_path, GOOD, "b.clp")
    c = clp(tmp_path, "(defrule g-h-i (zone (nam I)) => )\n", "c.clp")
    rc, out, _ = cli(capsys, "rules", "check", a, b, c)
    lines = out.splitlines()
    assert rc == 2 and [ln.split(":")[0] for ln in lines[:3]] == [f"{a}, line 1", f"{a}, line 2", f"{c}, line 1"]
    assert lines[-1] == "3 problems in 2 of 3 files"
    rc, out, _ = cli(capsys, "rules", "check", str(tmp_path / "missing.clp"))
    assert rc == 2 and "missing.clp: rule file not found" in out


def test_list_shows_builtin_rules_with_file_salience_and_comment(capsys):
    rc, out, _ = cli(capsys, "rules", "list", "--world", "lake")
    rows = {ln.split()[0]: ln for ln in out.splitlines()[1:]}
    assert rc == 0 and out.splitlines()[0].split() == ["RULE", "FILE", "SALIENCE", "COMMENT"]
    row = rows["colreg-meeting-detect"].split(None, 4)
    assert row[1:4] == ["collision.clp", "1000", "(?*assess*)"] and row[4].startswith("Head-on (Rule 14)")
    assert rows["ood-select-intent"].split()[1:4] == ["templates.clp", "-1000", "(?*select*)"]
    assert rows["transit-goal-steer"].split()[1:4] == ["transit.clp", "100", "(?*transit*)"]


def test_list_json_with_a_user_file_loaded_last(tmp_path, capsys):
    path = clp(tmp_path, GOOD + MEETING_60)
    rc, out, _ = cli(capsys, "rules", "list", "--world", "open", "--json", path)
    rules = {r["rule"]: r for r in json.loads(out)}
    assert rc == 0
    assert rules["user-cruiser-steer-carrier"] == {
        "rule": "user-cruiser-steer-carrier", "file": path, "module": "MAIN", "salience": 100,
        "salience_expr": "?*transit*", "comment": "Steer the carrier's true bearing + 30."}
    assert rules["colreg-meeting-detect"]["file"] == path  # replaced, not doubled
    assert sum(1 for r in json.loads(out) if r["rule"] == "colreg-meeting-detect") == 1


def test_user_rule_of_the_same_name_replaces_the_builtin_in_a_run(tmp_path, oodsim_cmd):
    """Scenario `rules = [...]` and --rules both load after the built-ins; the meeting turn becomes 60°."""
    over = clp(tmp_path, MEETING_60, "meeting60.clp")
    scen = tmp_path / "meet.toml"
    scen.write_text('[scenario]\nworld = "open"\nduration = 60\nrules = ["meeting60.clp"]\n'
                    '[[entity]]\nid = "A"\nclass = "CG"\nx = 0.0\ny = -5000.0\nheading = 0.0\nspeed = 15.0\n'
                    '[[entity]]\nid = "B"\nclass = "CG"\nx = 0.0\ny = 5000.0\nheading = 180.0\nspeed = 15.0\n')
    for argv in ([str(scen)], [str(scen).replace("meet.toml", "plain.toml"), "--rules", over]):
        if "--rules" in argv:
            (tmp_path / "plain.toml").write_text(scen.read_text().replace('rules = ["meeting60.clp"]\n', ""))
        out = tmp_path / ("o" + str(len(argv)))
        res = subprocess.run(oodsim_cmd + ["run", *argv, "--duration", "5", "--decision-hz", "2",
                                           "--physics-hz", "2", "--quiet", "--out", str(out)],
                             capture_output=True, text=True, timeout=120)
        assert res.returncode == 0, res.stderr
        orders = [json.loads(ln) for ln in (out / "events.jsonl").read_text().splitlines()
                  if '"order"' in ln]
        assert sorted(o["heading"] for o in orders) == [60.0, 240.0]
        assert all(o["rules"][0] == "colreg-meeting-detect" for o in orders)


def test_rule_table_of_the_engine_names_the_overriding_file(tmp_path):
    path = clp(tmp_path, MEETING_60)
    table = {r.name: r for r in OODEngine("open", extra_rule_files=[path]).rule_table()}
    assert table["colreg-meeting-detect"].file == path
    assert table["colreg-meeting-detect"].comment == "Meeting: this user turns 60 to starboard."
    assert table["colreg-contact-risk-flag"].file == "collision.clp"
