"""Quiet contacts: contact facts no loaded rule can match this cycle, so left as they were.

In a big fleet most contacts are far from any risk of collision, yet their TCPA, bearings and CPA
drift past the deadbands every few seconds, and each rewrite costs CLIPS 15-19 us of pattern matching
(a modify re-matches every contact pattern, whichever slot changed).  Of a 10,000-ship split fleet's
contact writes, 85 % were of such contacts (docs/benchmarks.md, "2026-12-17 14:36–15:38 UTC, 2241738 and 79b0ea6").

Every built-in rule that reads a contact either joins it with a fact about the same pair (`risk`,
`encounter`, `resume`, `slow-risk`), or is gated by the contact's own numbers
(`colreg-contact-risk-flag` and its clear: range < act-range, CPA < cpa-risk, 0 < TCPA < tcpa-act) or
by her ship's (`transit-goal-slow-risk-flag`: inside goal-slow-range of her goal).  The shore and zone
rules scan all of a ship's contacts (`contacts-cpa-min`), but only for ships with shore or zone
facts, and `colreg-both-stopped-get-under-way` reads the other ship's contact of her own active
encounter (`other-under-way-margin`), a paired one.  So a contact is *live*, and written as before,
when its pair has such a fact, when its own ship has a shore or zone fact or is near her goal, or
when its numbers are within twice their deadband of the risk flag's limits; the others are *quiet*:
not written.

A quiet contact's facts stay as last written, and those did not flag a risk (else the risk fact
would make it live), so no rule fires on them; once live, everything that moved beyond its
deadband is written.  `soundness` checks the loaded rules for exactly this shape (a user rule or
function that reads contacts any other way turns the gate off), and is run again whenever a file
or console changes the rules.
"""

from __future__ import annotations

import re

import numpy as np
from ..kernels import jit

from .facts import ALL_ROWS, CONTACT, SHIP, Frame

PAIR_TEMPLATES = ("risk", "encounter", "resume", "slow-risk")
# A risk fact exists exactly while the contact as written meets the flag's limits (the flag asserts it,
# colreg-contact-risk-clear retracts it), so that test is made on the written numbers instead of
# reading the risk facts back; the others are read back (PairReader).
READ_BACK = tuple(t for t in PAIR_TEMPLATES if t != "risk")
RISK_FLAG, RISK_CLEAR = "colreg-contact-risk-flag", "colreg-contact-risk-clear"
SLOW_RISK_FLAG = "transit-goal-slow-risk-flag"
GOAL_MARGIN_YD = 100.0  # near her goal: within goal-slow-range + this (+ twice goal-range's deadband)
MARGIN = 2.0  # live within this many deadbands of the risk flag's limits

_RANGE, _CPA, _TCPA = (CONTACT.num_slots.index(s) for s in ("range", "cpa", "tcpa"))
_GOAL_RANGE = SHIP.num_slots.index("goal-range")
_CONTACT_PATTERN = re.compile(r"\(contact\s")
_PAIRED_CONTACT = re.compile(r"(\(not\s+)?\(contact \(own (\?[\w-]+)\) \(other (\?[\w-]+)\)")
_FACT_QUERY = re.compile(r"\(\?[\w-]+ contact\)|fact-slot-value")  # a fact-set member (?k contact)
_STRING = re.compile(r'"(?:[^"\\]|\\.)*"')


def _enclosing(text: str, pos: int) -> list[str]:
    """The head words of the lists enclosing `pos` (strings blanked), outermost first."""
    stack: list[str] = []
    for m in re.finditer(r"\(\s*([^\s()]*)|\)", text[:pos]):
        if m.group(0) == ")":
            if stack:
                stack.pop()
        else:
            stack.append(m.group(1))
    return stack


def _paired(lhs: str, own: str, other: str) -> bool:
    """A conjunctive pattern (top level, or in a logical CE) on one of PAIR_TEMPLATES with these
    own and other variables."""
    pat = re.compile(r"\((?:" + "|".join(PAIR_TEMPLATES) + r") \(own " + re.escape(own) + r"\) \(other "
                     + re.escape(other) + r"\)")
    return any(_enclosing(lhs, m.start())[1:] in ([], ["logical"]) for m in pat.finditer(lhs))


def _calls(text: str, names: set[str]) -> bool:
    return any(f"({n} " in text or f"({n})" in text for n in names)


def soundness(rules: dict[str, str], functions: dict[str, str], builtin: dict[str, str]) -> str | None:
    """None if quiet contacts cannot change what these rules do, else why not.  `rules` and
    `functions`: name -> CLIPS text; `builtin`: the built-in rules' texts as loaded (the rules
    that are not plainly paired must be exactly those)."""
    blank = {n: _STRING.sub('""', t) for n, t in builtin.items()}
    rules = {n: _STRING.sub('""', t) for n, t in rules.items()}
    functions = {n: _STRING.sub('""', t) for n, t in functions.items()}
    scanning = {n for n, t in functions.items() if _FACT_QUERY.search(t)}
    grew = True
    while grew:  # ... and every function that calls one of them
        more = {n for n, t in functions.items() if n not in scanning and _calls(t, scanning)}
        grew, scanning = bool(more), scanning | more
    for name, text in rules.items():
        lhs = text.split("=>", 1)[0]
        if _FACT_QUERY.search(text) or _calls(text, scanning):
            if blank.get(name) != text:
                return f"rule {name} reads contacts through a fact query"
            continue  # built in: a shore or zone rule (its ships' contacts all live) or reading paired ones
        if name in (RISK_FLAG, RISK_CLEAR, SLOW_RISK_FLAG):
            if blank.get(name) != text:
                return f"rule {name} is not the built-in one"
            continue
        if blank.get(name) != text and "(risk " in text.split("=>", 1)[-1]:
            return f"rule {name} asserts or changes risk facts"
        found = _PAIRED_CONTACT.findall(lhs)
        if len(found) != len(_CONTACT_PATTERN.findall(lhs)):
            return f"rule {name} matches contacts in a form the gate does not read"
        for _, own, other in found:
            if not _paired(lhs, own, other):
                return f"rule {name} reads a contact without a fact about the pair"
    if RISK_FLAG not in rules or RISK_CLEAR not in rules:
        return "the risk flag's rules are not loaded"
    if any("(risk " in t for t in functions.values()):
        return "a function asserts or changes risk facts"
    if any("(bind ?*" in t for n, t in rules.items() if blank.get(n) != t) \
            or any("(bind ?*" in t for t in functions.values()):
        return "a rule or function sets a global (the risk flag's limits could move)"
    return None


@jit(inline="always")
def _near_risk(rg, cpa, tcpa, act_range, cpa_risk, tcpa_act, tr, tc, tt):
    """The risk flag's test on one contact's range, CPA and TCPA, widened by tr, tc, tt."""
    return rg < act_range + tr and cpa < cpa_risk + tc and -tt <= tcpa < tcpa_act + tt


@jit
def _mark_live(codes, own, num, last, own_all, pairs, act_range, cpa_risk, tcpa_act, tol, margin, live):
    """live[r]: contact row r must be kept up to date (see the module docstring).  `last`: the rows
    as written (a risk fact exists where they meet the flag's limits)."""
    npairs = pairs.shape[0]
    r0, r1, c0, c1, t0, t1 = (tol[0, _RANGE], tol[1, _RANGE], tol[0, _CPA], tol[1, _CPA], tol[0, _TCPA],
                              tol[1, _TCPA])
    j = 0
    for r in range(codes.shape[0]):  # codes and pairs both increase: one merge pass
        while j < npairs and pairs[j] < codes[r]:
            j += 1
        rg = num[r, _RANGE]
        a = abs(rg)
        live[r] = ((j < npairs and pairs[j] == codes[r]) or own_all[own[r]]
                   or _near_risk(last[r, _RANGE], last[r, _CPA], last[r, _TCPA], act_range, cpa_risk, tcpa_act,
                                 0.0, 0.0, 0.0)
                   or _near_risk(rg, num[r, _CPA], num[r, _TCPA], act_range, cpa_risk, tcpa_act,
                                 margin * (r0 + r1 * a), margin * (c0 + c1 * a), margin * (t0 + t1 * a)))


def load() -> None:
    """Compile (or load from the cache) the kernel now, not in the first decision cycle."""
    i, f = np.zeros(0, dtype=np.int64), np.zeros((0, len(CONTACT.num_slots)))
    _mark_live(i, i, f, f, np.zeros(1, dtype=np.bool_), i, 1.0, 1.0, 1.0, np.zeros((2, f.shape[1])), MARGIN,
               np.zeros(0, dtype=np.bool_))


class QuietContacts:
    """Marks this cycle's live contact rows, given the pairs with facts (a `PairReader`)."""

    def __init__(self, reader, limits: dict[str, float], tol: np.ndarray, goal_tol: float):
        self.reader = reader
        self.act_range, self.cpa_risk = limits["act-range"], limits["cpa-risk"]
        self.tcpa_act = limits["tcpa-act"]
        self.near_goal = limits["goal-slow-range"] + GOAL_MARGIN_YD + MARGIN * goal_tol
        self.tol = tol
        self.live = np.ones(0, dtype=np.bool_)
        self.quiet_rows = 0  # this cycle's (a measure)
        self._covered = None  # (the shore's and contacts' sigs) when shore facts made every row live

    def mark(self, contacts: Frame, last: np.ndarray, ships: Frame, shore: Frame | None,
             zones: Frame | None) -> np.ndarray:
        """The live mask of the contact frame's rows (a kept buffer, refilled in place), `last` the
        rows as written; ALL_ROWS for a frame without pair codes or where every own ship is live."""
        if contacts.codes is None or contacts.own is None or contacts.space is None:
            self.quiet_rows = 0
            return ALL_ROWS
        covered = self._covered
        if covered is not None and shore is not None and shore.sig is covered[0] and contacts.sig is covered[1]:
            self.quiet_rows = 0
            return ALL_ROWS  # the same ships have shore facts as when every contact's own ship had some
        n = len(contacts)
        if self.live.shape[0] != n:
            self.live = np.ones(n, dtype=np.bool_)
        own_all = ships.num[:, _GOAL_RANGE] < self.near_goal
        for f in (shore, zones):
            if f is not None and len(f):
                own_all[f.own] = True
        if own_all[contacts.own].all():  # e.g. the lake: every ship has shore facts
            self.quiet_rows = 0
            if shore is not None and len(shore):
                has_shore = np.zeros(own_all.shape[0], dtype=np.bool_)
                has_shore[shore.own] = True
                if has_shore[contacts.own].all():
                    self._covered = (shore.sig, contacts.sig)
            return ALL_ROWS
        self._covered = None
        pairs = self.reader.codes(contacts.space)
        _mark_live(contacts.codes(), contacts.own, contacts.num, last, own_all, pairs, self.act_range,
                   self.cpa_risk, self.tcpa_act, self.tol, MARGIN, self.live)
        self.quiet_rows = n - int(self.live.sum())
        return self.live
