"""The engine wrapper: loading, errors naming file and line, user overrides, params, orders out."""

import re
from pathlib import Path

import numpy as np
import pytest

from oodsim.errors import UserError
from oodsim.ood import DEFAULT_PARAMS, OODEngine, check_rule_files
from oodsim.ood.engine import RULES_DIR, WORLD_RULE_FILES
from test_ood_support import contacts, ships


def meeting():
    return ships(["A", "B"], [0, 0], [-5000, 5000], [0, 180], [15, 15])


def write(tmp_path, text, name="user.clp"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_every_param_is_a_documented_global_in_templates():
    text = (RULES_DIR / "templates.clp").read_text()
    declared = {k: float(v) for k, v in re.findall(r"\?\*([a-z0-9-]+)\* = ([-0-9.e]+)\)? +;", text)}
    for k, v in DEFAULT_PARAMS.items():
        assert declared[k.replace("_", "-")] == v, k


def test_rule_names_follow_concern_situation_action():
    eng = OODEngine("lake")
    prefix = {"collision.clp": "colreg-", "shoreline.clp": "shore-", "zones.clp": "zone-",
              "transit.clp": "transit-", "templates.clp": "ood-"}
    # colreg-plan (the call of the avoidance core, colav-plan) is the one two-part name: it is no
    # situation's rule but the planning step of every encounter that acts
    two_part = {"colreg-plan"}
    for name, fname in eng.rules():
        assert name.startswith(prefix[fname]) and (name.count("-") >= 2 or name in two_part), (name, fname)
    assert {f for _, f in eng.rules()} == {"templates.clp", *WORLD_RULE_FILES["lake"]}


@pytest.mark.parametrize("body, line, words", [
    ("(defrule my-bad-rule\n  (ship (id ?o) (colour red))\n  =>\n  (assert (x)))\n", 2, "colour"),
    ("\n\n(defrule my-fn-rule (ship (id ?o)) => (no-such-function ?o))\n", 3, "no-such-function"),
    ("(defrule my-syntax (ship (id ?o) =>\n", 1, "Syntax"),
])
def test_broken_rule_file_raises_user_error_naming_file_and_line(tmp_path, body, line, words):
    p = write(tmp_path, "; a user file\n" + body)
    with pytest.raises(UserError) as e:
        OODEngine("lake", extra_rule_files=[p])
    msg = str(e.value)
    assert msg.startswith(f"{p}, line {line + 1}:"), msg
    assert words in msg
    assert "\n" not in msg


def test_missing_rule_file_is_a_user_error(tmp_path):
    with pytest.raises(UserError, match="not found"):
        OODEngine("open", extra_rule_files=[tmp_path / "nope.clp"])


def test_check_rule_files_reports_every_problem(tmp_path):
    p = write(tmp_path, "(defrule a-b-c (ship (idd ?o)) => )\n(defrule d-e-f (zone (name XI)) => )\n"
              "(defrule g-h-i (contact (own ?o)) => (bogus))\n")
    probs = check_rule_files([p])
    assert [x.line for x in probs] == [1, 2, 3]
    assert all(x.file == str(p) for x in probs)


def test_unknown_world_and_param_are_user_errors():
    with pytest.raises(UserError, match="world"):
        OODEngine("moon")
    with pytest.raises(UserError, match="cpa_rsik"):
        OODEngine("open", params={"cpa_rsik": 1.0})


def test_params_reach_the_rules():
    o = OODEngine("open", params={"alter": 45.0}).decide(0.0, meeting(), contacts(meeting()))
    assert sorted(x.heading for x in o) == [45.0, 225.0]


def test_user_file_overrides_a_builtin_rule_by_name(tmp_path):
    # the user's colreg-avoid-steer steers 60 to starboard of the course held before, whatever the plan
    p = Path(__file__).parent / "data" / "avoid_steer_60.clp"
    eng = OODEngine("open", extra_rule_files=[p])
    assert sum(1 for n, _ in eng.rules() if n == "colreg-avoid-steer") == 1
    assert dict(eng.rules())["colreg-avoid-steer"] == str(p)
    o = eng.decide(0.0, meeting(), contacts(meeting()))
    assert sorted(x.heading for x in o) == [60.0, 240.0]
    assert all(x.why == "user turn" for x in o)


def test_user_file_overrides_a_param_global(tmp_path):
    # act-range 4,000 yd: the meeting 10,000 yd apart is not yet assessed; at 3,000 yd it is
    p = write(tmp_path, "(defglobal ?*act-range* = 4000.0)\n")
    eng = OODEngine("open", extra_rule_files=[p])
    assert eng.decide(0.0, meeting(), contacts(meeting())) == []
    s = meeting()
    s["y"] = np.array([-1500.0, 1500.0])
    assert sorted(x.ship for x in eng.decide(1.0, s, contacts(s))) == ["A", "B"]


def test_templates_only_then_a_user_order(tmp_path):
    eng = OODEngine("open", builtin=False)
    assert [n for n, _ in eng.rules()] == ["ood-select-intent", "ood-select-speed"]
    assert eng.decide(0.0, meeting(), contacts(meeting())) == []
    p = write(tmp_path, '''
(defrule user-cruiser-steer-carrier-bearing
  "The seed's first sample program: steer the other's true bearing + 30."
  (contact (own A) (other B) (true-bearing ?tb))
  =>
  (assert (order (ship A) (heading (norm360 (+ ?tb 30))) (rule user-cruiser-steer-carrier-bearing)
                 (why (format nil "B bears %s" (fmt-deg ?tb))))))
''')
    eng = OODEngine("open", builtin=False, extra_rule_files=[p])
    o = eng.decide(0.0, meeting(), contacts(meeting()))
    assert [(x.ship, x.heading, x.speed, x.rules, x.why) for x in o] == \
        [("A", 30.0, 15.0, ["user-cruiser-steer-carrier-bearing"], "B bears 000")]
    assert eng.facts("order") == []  # read and retracted


def _orders_at_speed(rule_file, speed_a):
    """Orders by ship of the meeting pair under a user rule file only, A making (and ordered) speed_a kt."""
    eng = OODEngine("open", builtin=False, extra_rule_files=[rule_file])
    s = meeting()
    s["speed"] = np.array([speed_a, 15.0])
    s["ordered_speed"] = np.array([speed_a, 15.0])
    return {x.ship: x for x in eng.decide(0.0, s, contacts(s))}


@pytest.mark.parametrize("top_speed, expect", [(-1.0, 18.0), (0.0, None)])
def test_heading_and_speed_are_chosen_apart(tmp_path, top_speed, expect):
    # A shore-like intent at 300 turns her and leaves the speed alone (-1): the speed comes from the
    # highest intent that sets one (a resume at 150 asks 18 kt) -- a ship stopped beside the shore gets
    # under way when her encounter ends.  An intent that sets the speed itself (0 kt, a hold) keeps
    # the lower one out.
    p = write(tmp_path, f'''
(defrule user-turn (ship (id A)) =>
  (assert (intent (own A) (level 300) (heading 50.0) (speed {top_speed}) (rules user-turn) (why "shore turn"))))
(defrule user-resume (ship (id A)) =>
  (assert (intent (own A) (level 150) (speed 18.0) (rules user-resume) (why "resume 18 kt"))))
''')
    o = _orders_at_speed(p, 0.0)
    assert o["A"].heading == 50.0
    if expect is None:
        assert o["A"].speed == 0.0 and o["A"].rules == ["user-turn"]
    else:
        assert o["A"].speed == expect and o["A"].rules == ["user-turn", "user-resume"]
        assert o["A"].why == "shore turn; speed: resume 18 kt"


def test_orders_that_change_nothing_are_dropped():
    eng = OODEngine("open")
    s = meeting()
    o = eng.decide(0.0, s, contacts(s))
    s["ordered_heading"] = np.array([x.heading for x in sorted(o, key=lambda x: x.ship)])
    s["y"] = s["y"] + np.array([10.0, -10.0])
    # t = 5 s: the next colav tick (colav-replan), every plan is made again -- to the same orders
    assert eng.decide(DEFAULT_PARAMS["colav_replan"], s, contacts(s)) == []
    assert eng.last_firings > 0  # the rules ran and re-asserted the same intents


def test_order_carries_previous_values_and_priority():
    o = OODEngine("open").decide(0.0, meeting(), contacts(meeting()))
    a = [x for x in o if x.ship == "A"][0]
    assert (a.prev_heading, a.prev_speed, a.priority) == (0.0, 15.0, 400)


def test_quiet_cycle_writes_no_facts():
    eng = OODEngine("open")
    s = ships(["A", "B"], [0, 50000], [0, 0], [0, 0], [15, 15])
    eng.decide(0.0, s, contacts(s))
    before = eng.facts_written
    eng.decide(0.1, s, contacts(s))
    assert eng.facts_written == before and eng.last_firings == 0


def test_runtime_error_in_a_user_rule_is_a_user_error(tmp_path):
    p = write(tmp_path, '(defrule user-div-zero (ship (id ?o)) => (assert (order (ship ?o) (heading (/ 1 0)))))\n')
    with pytest.raises(UserError, match="while running"):
        OODEngine("open", builtin=False, extra_rule_files=[p]).decide(0.0, meeting())


def test_rules_that_never_settle_are_a_user_error_not_a_hang(tmp_path, monkeypatch):
    # two user rules undoing each other's work (as colreg-course-blocked-slow and a get-under-way rule
    # once did): the cycle stops at MAX_FIRINGS_PER_CYCLE with an error naming the time
    monkeypatch.setattr("oodsim.ood.engine.MAX_FIRINGS_PER_CYCLE", 5000)
    p = write(tmp_path, '(deftemplate user-flag (slot on))\n(deffacts user-start (user-flag (on no)))\n'
                        '(defrule user-flag-up ?f <- (user-flag (on no)) => (modify ?f (on yes)))\n'
                        '(defrule user-flag-down ?f <- (user-flag (on yes)) => (modify ?f (on no)))\n')
    eng = OODEngine("open", extra_rule_files=[p])
    with pytest.raises(UserError, match=r"did not settle at t=2 s: 5,000 firings"):
        eng.decide(2.0, meeting(), contacts(meeting()))


def test_bad_entity_id_is_a_user_error():
    with pytest.raises(UserError, match="entity id"):
        OODEngine("open").decide(0.0, ships(["CG 52"], [0], [0], [0], [10]))


def _slot(eng, template, key, slot):
    """A slot of the fact whose first key slot is `key`, read back from CLIPS's own fact text."""
    for text in eng.facts(template):
        if f"(own {key})" in text or f"(id {key})" in text:
            return float(re.search(rf"\({slot} ([-0-9.e+]+)\)", text).group(1))
    raise AssertionError(f"no {template} fact for {key}")


def test_compiled_slot_writer_leaves_the_facts_python_would_write():
    # the same three cycles through the compiled C-API writer (ood/native.py) and through clipspy's
    # Python calls: every fact of every template reads back the same
    def run(compiled):
        eng = OODEngine("open")
        if not compiled:
            for t in eng._tables:
                t.writer = None
        s = meeting()
        for k in range(3):
            s["y"] = s["y"] + np.array([40.0, -40.0]) * k
            s["heading"] = np.array([0.0 + 3 * k, 180.0])
            eng.decide(0.1 * k, s, contacts(s))
        return sorted(eng.facts("contact") + eng.facts("ship")), eng.facts_written
    fast, slow = run(True), run(False)
    assert fast == slow and fast[1] > 4  # the second and third cycles rewrote facts


def test_ship_positions_no_rule_reads_are_rewritten_only_far_apart(tmp_path):
    # no built-in rule reads a ship's x or y: a 100-yd move does not rewrite (and re-fire) her fact;
    # once a loaded rule reads x, positions are written to their resolution again
    s = ships(["A", "B"], [0, 50000], [0, 0], [0, 0], [15, 15])
    eng = OODEngine("open")
    assert not eng.positions_tracked
    eng.decide(0.0, s, contacts(s))
    s["y"] = s["y"] + 100.0
    eng.decide(0.1, s, contacts(s))
    assert _slot(eng, "ship", "A", "y") == 0.0
    s["y"] = s["y"] + 500.0
    eng.decide(0.2, s, contacts(s))
    assert _slot(eng, "ship", "A", "y") == 600.0
    p = write(tmp_path, '(defrule user-north-flag (ship (id ?o) (y ?y&:(> ?y 650.0))) => '
                        '(assert (order (ship ?o) (heading 90.0))))\n')
    eng.load(p)
    s["y"] = s["y"] + 100.0
    orders = eng.decide(0.3, s, contacts(s))
    assert eng.positions_tracked and _slot(eng, "ship", "A", "y") == 700.0
    assert {o.ship for o in orders if o.heading == 90.0} == {"A", "B"}
    assert OODEngine("open", resolution=0.0).positions_tracked  # 0 = every slot exact: positions too


def test_a_speed_chosen_with_a_course_is_not_put_on_another_course(tmp_path):
    # a plan at 200 sets course 010 and 15 kt; the shore turn at 300 takes the helm (heading 050): the
    # plan's speed went with its course, so she keeps her speed (5 kt) -- in lake seed 14 the carrier
    # was sent at 15 kt on the shore's heading into the oiler her plan meant to pass at half speed.
    p = write(tmp_path, '''
(defrule user-turn (ship (id A)) =>
  (assert (intent (own A) (level 300) (heading 50.0) (rules user-turn) (why "shore turn"))))
(defrule user-plan (ship (id A)) =>
  (assert (intent (own A) (level 200) (heading 10.0) (speed 15.0) (rules user-plan) (why "plan"))))
(defrule user-resume (ship (id A)) =>
  (assert (intent (own A) (level 150) (speed 18.0) (rules user-resume) (why "resume"))))
''')
    o = _orders_at_speed(p, 5.0)
    assert o["A"].heading == 50.0 and o["A"].speed == 5.0 and o["A"].rules == ["user-turn"]
