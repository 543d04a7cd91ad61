"""Quiet contacts (ood/quiet.py): contacts no rule can match are not rewritten, and nothing the rules
decide changes; rules that read contacts some other way turn the gate off."""

import re

import numpy as np
import pytest

from oodsim.ood import OODEngine
from oodsim.ood.engine import RULES_DIR
from oodsim.ood.quiet import PAIR_TEMPLATES, soundness
from test_ood_support import contacts, run, ships


def write(tmp_path, text):
    p = tmp_path / "user.clp"
    p.write_text(text)
    return p


@pytest.mark.parametrize("world", ["open", "lake"])
def test_the_builtin_colreg_rules_allow_quiet_contacts(world):
    assert OODEngine(world).quiet_reason is None


def test_the_box_worlds_crude_table_reads_every_contact_so_the_gate_is_off():
    assert "box-collision" in OODEngine("box").quiet_reason


@pytest.mark.parametrize("body, words", [
    ("(defrule my-watch (contact (own ?o) (other ?c) (range ?r&:(< ?r 3000.0))) => (printout t ?o crlf))",
     "my-watch reads a contact without a fact about the pair"),
    ("(defrule my-any (encounter (own ?o)) (contact (own ?o) (other ?c)) => )",
     "my-any reads a contact without a fact about the pair"),
    ("(defrule my-risk (ship (id ?o)) (ship (id ?c&~?o)) => (assert (risk (own ?o) (other ?c))))",
     "my-risk asserts or changes risk facts"),
    ("(deffunction my-scan (?o) (do-for-all-facts ((?k contact)) (eq ?k:own ?o) (printout t ?k:range)))\n"
     "(defrule my-scan-rule (ship (id ?o)) => (my-scan ?o))", "my-scan-rule reads contacts through a fact query"),
    ("(defrule my-limit (ship (id ?o)) => (bind ?*cpa-risk* 9000.0))", "sets a global"),
    ("(deffunction my-near (?o) (any-factp ((?s ship) (?k contact)) (and (eq ?k:own ?o) (< ?k:range 500.0))))\n"
     "(defrule my-near-rule (ship (id ?o)) (test (my-near ?o)) => )",
     "my-near-rule reads contacts through a fact query"),
])
def test_a_user_rule_that_reads_contacts_another_way_turns_the_gate_off(tmp_path, body, words):
    eng = OODEngine("open", extra_rule_files=[write(tmp_path, body)])
    assert words in eng.quiet_reason


def test_a_user_rule_joining_the_contact_with_its_encounter_keeps_the_gate_on(tmp_path):
    body = "(defrule my-enc (encounter (own ?o) (other ?c)) (contact (own ?o) (other ?c) (range ?r)) => )"
    assert OODEngine("open", extra_rule_files=[write(tmp_path, body)]).quiet_reason is None


def test_every_builtin_rule_reading_contacts_is_paired_or_one_of_the_gated_three():
    # The gate's premise, on the rule files themselves: a change to a rule that breaks it turns the
    # gate off (quiet_reason), and this test names the rule.
    eng = OODEngine("lake")
    rules = {r.name: str(r) for r in eng.env.rules()}
    assert soundness(rules, {f.name: str(f) for f in eng.env.functions()}, rules) is None
    paired = [n for n, t in rules.items() if re.search(r"\(contact \(own", t.split("=>")[0])
              and any(f"({p} (own" in t for p in PAIR_TEMPLATES)]
    # the COLREG rules that read contacts: risk, detect, act, hold, clear (the manoeuvre itself is
    # colav-plan's, which reads the cycle's contact frame, quiet contacts included, not the facts)
    colreg = {"colreg-contact-risk-flag", "colreg-contact-risk-clear", "colreg-meeting-detect",
              "colreg-overtaking-detect", "colreg-overtaken-detect", "colreg-crossing-starboard-give-way",
              "colreg-crossing-port-stand-on", "colreg-crossing-both-starboard-stand-on",
              "colreg-close-quarters-detect", "colreg-stand-on-act", "colreg-stand-on-hold",
              "colreg-encounter-past-clear", "colreg-encounter-far-clear", "colreg-encounter-lost-clear",
              "colreg-stand-on-released-clear"}
    assert colreg <= set(paired), colreg - set(paired)


def test_the_shore_rules_that_scan_contacts_have_a_shore_or_zone_fact_of_their_ship():
    # contacts-cpa-min scans all of a ship's contacts; the gate keeps every contact of a ship with
    # shore or zone facts live, so every rule reaching it must need one of those.
    text = "".join((RULES_DIR / f).read_text() for f in ("shoreline.clp", "zones.clp"))
    callers = {"contacts-cpa-min", "turn-into-contact", "shore-side-clear-of-contacts", "shore-open-turn"}
    rules = re.findall(r"\(defrule ([\w-]+)(.*?)\n\s*=>(.*?)(?=\n\(def|\Z)", text, re.S)
    scanning = [(n, lhs) for n, lhs, rhs in rules if any(f"({c} " in lhs + rhs for c in callers)]
    assert scanning
    for name, lhs in scanning:
        assert re.search(r"\((shore|zone|shore-near|proposal) \(own \?o\)", lhs), name


def far_and_crossing():
    # A and B cross (B on A's starboard bow: risk of collision); C passes 9,000 yd off everyone
    return ships(["A", "B", "C"], [0, 6000, -9000], [-6000, 0, -20000], [0, 270, 0], [15, 15, 15])


def test_a_far_contact_is_not_rewritten_but_shows_its_current_numbers_when_read():
    written = {}
    for quiet in (True, False):
        eng = OODEngine("open", quiet_contacts=quiet)
        s = ships(["A", "C"], [0, -9000], [0, -3000], [0, 0], [15, 15.5])  # C slowly overtakes 9,000 yd abeam
        eng.decide(0.0, s, contacts(s))
        before = eng.facts_written
        s["y"] = s["y"] + np.array([0.0, 2000.0])  # C has drawn 2,000 yd further ahead
        eng.decide(1.0, s, contacts(s))
        written[quiet] = eng.facts_written - before
        text = [f for f in eng.facts("contact") if "(own A)" in f][0]
        rng = float(re.search(r"\(range ([-0-9.e]+)\)", text).group(1))
        assert rng == pytest.approx(np.hypot(9000.0, 1000.0), abs=1.0)  # read: as it is now
    assert written == {True: 1, False: 3}  # C's ship fact, and with the gate off both contacts


def test_quiet_contacts_change_no_decision():
    logs = []
    for quiet in (True, False):
        eng = OODEngine("open", quiet_contacts=quiet)
        log, sep = run(eng, far_and_crossing(), 900.0)
        logs.append(([(t, o.ship, round(o.heading, 6), round(o.speed, 6), o.rules) for t, o in log], sep,
                     eng.rule_firings))
    assert logs[0][0] and logs[0] == logs[1]  # the same orders at the same times, the same firings


class _NoPairs:
    def codes(self, space):
        return np.zeros(0, dtype=np.int64)


def test_contacts_of_ships_with_shore_facts_stay_live_and_the_check_follows_the_shore_facts():
    # two ships far apart, each a contact of the other (no risk): while both have shore facts every row
    # is live (the shore rules scan them), checked again only when the shore facts' set changes; once
    # B's shore fact is gone her contact of A is quiet
    from oodsim.ood.facts import ALL_ROWS, CONTACT, SHIP, Frame
    from oodsim.ood.quiet import QuietContacts
    nc, ns = len(CONTACT.num_slots), len(SHIP.num_slots)
    far = np.zeros((2, nc))
    far[:, CONTACT.num_slots.index("range")] = 30000.0
    far[:, CONTACT.num_slots.index("cpa")] = 30000.0
    far[:, CONTACT.num_slots.index("tcpa")] = -100.0
    con = Frame(("c", 2), lambda: [("A", "B"), ("B", "A")], far, [(), ()], own=np.array([0, 1]),
                codes=lambda: np.array([1, 2]), space="AB")
    ship_num = np.zeros((2, ns))
    ship_num[:, SHIP.num_slots.index("goal-range")] = 1.0e9
    sh = Frame(("s", 2), lambda: [("A",), ("B",)], np.zeros((2, 1)), [(), ()], own=np.array([0, 1]))
    ships_f = Frame(("ships",), lambda: [("A",), ("B",)], ship_num, [(), ()])
    q = QuietContacts(_NoPairs(), {"act-range": 12000.0, "cpa-risk": 2000.0, "tcpa-act": 900.0,
                                   "goal-slow-range": 2000.0}, np.zeros((2, nc)), 0.0)
    assert q.mark(con, far, ships_f, sh, None) is ALL_ROWS
    assert q.mark(con, far, ships_f, sh, None) is ALL_ROWS  # the same shore facts: not worked out again
    only_a = Frame(("s", 1), lambda: [("A",)], np.zeros((1, 1)), [()], own=np.array([0]))
    live = q.mark(con, far, ships_f, only_a, None)
    assert live is not ALL_ROWS and live.tolist() == [True, False]
    assert q.mark(con, far, ships_f, sh, None) is ALL_ROWS
