"""`oodsim rules check` warns about rules and deffunctions that read another own ship's facts."""

import re

import pytest

from oodsim.cli import main

PEEK = '''; copies what the other ship has decided: her mind, not what own ship sees of her
(defrule user-copy-her-intent
  "Steer what the contact intends to steer."
  (contact (own ?o) (other ?c) (range ?r&:(< ?r 3000.0)))
  (intent (own ?c) (heading ?h))
  =>
  (assert (intent (own ?o) (level ?*transit*) (heading ?h) (why "copy"))))
'''
QUERY = '''(deffunction user-her-order-heading "The heading ?s was ordered." (?s)
  (bind ?h -1.0)
  (do-for-fact ((?f ship)) (eq ?f:id ?s) (bind ?h ?f:ordered-heading))
  ?h)

(defrule user-follow-her-order
  "Steer the contact's ordered heading."
  (contact (own ?o) (other ?c) (range ?r&:(< ?r 3000.0)))
  (test (>= (user-her-order-heading ?c) 0.0))
  =>
  (assert (intent (own ?o) (level ?*transit*) (heading (user-her-order-heading ?c)) (why "follow"))))
'''
ANY_QUERY = '''(deffunction user-anyone-stopped "TRUE if any ship's encounter has her stopped." ()
  (any-factp ((?e encounter)) (< ?e:speed 0.05)))

(defrule user-wait-while-anyone-stopped
  "Slow down while any ship at all is stopped for someone."
  (ship (id ?o) (ordered-heading ?oh))
  (test (user-anyone-stopped))
  =>
  (assert (intent (own ?o) (level ?*hold*) (speed 5.0) (why "someone stopped"))))
'''
OPEN_OWNER = '''(defrule user-anyone-stand-on
  "Hold while any ship at all stands on."
  (ship (id ?o) (ordered-heading ?oh))
  (encounter (action hold))
  =>
  (assert (intent (own ?o) (level ?*hold*) (heading ?oh) (why "someone stands on"))))
'''
CLEAN = '''(deftemplate user-watch "A contact own ship keeps an eye on." (slot own) (slot other) (slot since))

(deffunction user-my-intents "Number of own ship ?o's intents." (?o)
  (length$ (find-all-facts ((?i intent)) (eq ?i:own ?o))))

(defrule user-watch-close-contacts
  "Watch every contact inside 2,000 yd (own ship's facts and her contacts only)."
  (contact (own ?o) (other ?c) (range ?r&:(< ?r 2000.0)))
  (ship (id ?o) (ordered-heading ?oh))
  (not (user-watch (own ?o) (other ?c)))
  (test (>= (user-my-intents ?o) 0))
  =>
  (assert (user-watch (own ?o) (other ?c) (since ?*now*))))
'''
FOREIGN_WATCH = '''(deftemplate user-watch "A contact own ship keeps an eye on." (slot own) (slot other))

(defrule user-watch-hers
  "Reads the contact's own watch list: her mind."
  (contact (own ?o) (other ?c))
  (user-watch (own ?c) (other ?o))
  =>)
'''


def check(tmp_path, capsys, *texts, args=()):
    files = []
    for i, text in enumerate(texts):
        files.append(tmp_path / f"user{i}.clp")
        files[-1].write_text(text)
    rc = main(["rules", "check", *map(str, files), *args])
    return rc, capsys.readouterr().out.splitlines(), [str(f) for f in files]


def warnings(lines):
    return [ln for ln in lines if ": warning: " in ln]


def test_a_rule_reading_the_contacts_intent_gets_a_warning_naming_file_line_rule_and_join(tmp_path, capsys):
    rc, out, (path,) = check(tmp_path, capsys, PEEK)
    assert rc == 0 and out[-1] == f"ok: 1 rule in {path}"
    (w,) = warnings(out)
    assert w.startswith(f"{path}, line 5: warning: rule user-copy-her-intent joins private facts of two own ships")
    assert "(intent (own ?c) ...) is ?c's, the rule's own ship is ?o" in w
    assert "?c is a perceived ship (contact other, line 4)" in w


def test_a_deffunction_queried_with_a_perceived_ship_warns_at_the_call_and_the_function(tmp_path, capsys):
    rc, out, (path,) = check(tmp_path, capsys, QUERY)
    found = warnings(out)
    assert rc == 0 and len(found) == 3, found
    assert f"{path}, line 1: warning: deffunction user-her-order-heading reads the facts (ship id)" in found[0]
    assert "rule user-follow-her-order" in found[0]
    assert all(w.startswith(f"{path}, line {n}: warning: rule user-follow-her-order passes ?c, not its own ship ?o, "
                            "to user-her-order-heading") for w, n in zip(found[1:], (9, 11)))


def test_a_pattern_with_its_owner_slot_open_matches_every_ships_facts(tmp_path, capsys):
    _, out, (path,) = check(tmp_path, capsys, OPEN_OWNER)
    (w,) = warnings(out)
    assert w.startswith(f"{path}, line 4: warning: rule user-anyone-stand-on leaves the owner slot own of "
                        "(encounter ...) open")


def test_a_query_that_tests_no_owner_reads_every_ships_facts(tmp_path, capsys):
    _, out, (path,) = check(tmp_path, capsys, ANY_QUERY)
    (w,) = warnings(out)
    assert w == (f"{path}, line 2: warning: deffunction user-anyone-stopped queries every own ship's facts: "
                 "(?e encounter) with no (eq ?e:own ...) test")


def test_a_user_template_with_an_own_slot_is_private_to_it(tmp_path, capsys):
    _, out, (path,) = check(tmp_path, capsys, FOREIGN_WATCH)
    (w,) = warnings(out)
    assert w.startswith(f"{path}, line 6: warning: rule user-watch-hers joins private facts")


def test_rules_reading_own_facts_and_contacts_only_get_no_warning(tmp_path, capsys):
    rc, out, (path,) = check(tmp_path, capsys, CLEAN, args=("--world", "open"))
    assert rc == 0 and out == [f"ok: 1 rule in {path}"]
    rc = main(["rules", "check", "examples/station_keeping/port_beam_station.clp", "--world", "open",
               "--no-builtin-rules"])
    assert rc == 0 and not warnings(capsys.readouterr().out.splitlines())


# The built-in rules and functions that read another ship's facts today (docs/rules.md, "Independent
# minds"); the rewrite of collision.clp empties it.
BUILTIN_TODAY: set = set()  # no built-in rule reads another ship's private facts (issue 18)


@pytest.mark.parametrize("world", ["lake", "open"])
def test_the_builtin_rules_that_read_another_ships_facts_today(capsys, world):
    rc = main(["rules", "check", "--builtin", "--world", world])
    out = capsys.readouterr().out.splitlines()
    found = {re.match(r"collision\.clp, line \d+: warning: (rule|deffunction) (\S+) ", w).groups()
             for w in warnings(out)}
    assert rc == 0 and found == BUILTIN_TODAY
    assert out[-1] == f"ok: built-in rules of the {world} world; {len(warnings(out))} independent-minds warnings"


def test_box_world_table_rules_read_own_facts_only(capsys):
    assert main(["rules", "check", "--builtin", "--world", "box", "--air"]) == 0
    assert not warnings(capsys.readouterr().out.splitlines())


def test_check_without_files_or_builtin_is_a_one_line_error(capsys):
    assert main(["rules", "check"]) == 2
    assert capsys.readouterr().err.strip() == "oodsim: error: rules check: expected FILE.clp ... or --builtin"
