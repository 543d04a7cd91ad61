"""Independent minds (DESIGN.md): find rules and deffunctions that join the facts of two own ships.

Every fact an OOD sees belongs to one own ship, named by its *owner slot*: her mind (`ship` id, and
`risk`, `encounter`, `resume`, `course-blocked`, `shore-near`, `shore-turn`, `proposal`, `arrived`,
`slow-risk`, `intent`, `order`, `command` ...) or her perception (`contact`, `shore`, `zone`, `box`,
`threat`).  A contact's `other` (and the `other` of the pair facts) names a *perceived* ship: what
own ship sees of her, never her mind.  A rule may bind all owner slots to one ship only; one that
binds an owner slot to a second variable, or to a perceived ship, or calls a deffunction whose
fact-set query reads the facts of the ship it is given with a perceived one, reads another ship's
mind: it works only while both share one CLIPS environment (`oodsim run --engines shared`).  User
templates with an `own` slot count as owned by it, their `other` slot as a perceived ship.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from .sexpr import SList, Text, read, walk

OWNER_SLOT = {"ship": "id", "order": "ship", "command": "entity", **{t: "own" for t in (
    "contact", "shore", "zone", "box", "threat", "risk", "encounter", "resume", "shore-near", "shore-turn",
    "course-blocked", "proposal", "arrived", "slow-risk", "intent")}}
PERCEIVED_SLOT = {t: "other" for t in ("contact", "threat", "risk", "encounter", "resume", "course-blocked",
                                       "slow-risk")}
PERCEPTION = ("contact", "shore", "zone", "box", "threat")  # own ship's sensors; the rest: her mind
QUERIES = ("any-factp", "find-fact", "find-all-facts", "do-for-fact", "do-for-all-facts",
           "delayed-do-for-all-facts")
_CE_WORDS = ("not", "and", "or", "logical", "exists", "forall")
_VAR = re.compile(r"^\?[A-Za-z][\w\-]*")


@dataclass(frozen=True)
class MindWarning:
    """A rule or deffunction that reads another own ship's facts."""

    file: str
    line: int
    kind: str  # rule | deffunction
    name: str
    message: str

    def __str__(self) -> str:
        return f"{self.file}, line {self.line}: warning: {self.kind} {self.name} {self.message}"


def _value(item) -> str | None:
    """The variable or constant a slot is bound to (None: unbound, a wildcard or a negation)."""
    if not isinstance(item, str) or isinstance(item, Text):
        return None
    m = _VAR.match(item)
    if m:
        return m.group(0)
    return None if item[0] in "?$~" else item


@dataclass
class _Pattern:
    template: str
    owner: str | None
    perceived: str | None
    line: int


def _patterns(ces, templates, out: list) -> None:
    """The fact patterns on owned templates in a rule's conditional elements (in not, logical ...)."""
    for ce in ces:
        if not isinstance(ce, SList) or ce.head in (None, "test", "declare"):
            continue
        if ce.head in _CE_WORDS:
            _patterns(ce[1:], templates, out)
        elif ce.head in templates:
            owner_slot, perceived_slot = templates[ce.head]
            slots = {s.head: (s[1] if len(s) > 1 else None) for s in ce[1:] if isinstance(s, SList)}
            out.append(_Pattern(ce.head, _value(slots.get(owner_slot)),
                                _value(slots.get(perceived_slot)) if perceived_slot else None, ce.line))


def _calls(node) -> list[SList]:
    """Function calls in a node (nested ones too)."""
    return [x for x in walk(node) if x.head is not None]


def _members(q: SList, templates) -> dict[str, str]:
    """A fact-set query's owned members: variable -> template."""
    members = {}
    if len(q) > 1 and isinstance(q[1], SList):
        for m in q[1]:
            if isinstance(m, SList) and len(m) > 1 and m[1] in templates:
                members[m[0]] = m[1]
    return members


def _open_members(q: SList, templates) -> list[tuple[str, str]]:
    """(member, template) of a query's owned members whose owner slot no (eq ...) test binds: every
    own ship's facts."""
    bound = {m for m, _, _ in _query_owners(q, templates)}
    return [(m, t) for m, t in _members(q, templates).items() if m not in bound]


def _open_message(q: SList, templates) -> str | None:
    found = _open_members(q, templates)
    return None if not found else "queries every own ship's facts: " + ", ".join(
        f"({m} {t}) with no (eq {m}:{templates[t][0]} ...) test" for m, t in found)


def _query_owners(q: SList, templates) -> list[tuple[str, str, str]]:
    """(member, template, owner value) of a fact-set query's owned members, owner value from the
    (eq ?m:slot X) tests anywhere in the query call (X a variable, ?k:slot or a constant)."""
    members = _members(q, templates)
    out = []
    for test in walk(q):
        if test.head not in ("eq", "=") or len(test) != 3:
            continue
        for a, b in ((test[1], test[2]), (test[2], test[1])):
            if isinstance(a, str) and ":" in a and isinstance(b, str):
                var, slot = a.split(":", 1)
                if var in members and slot == templates[members[var]][0]:
                    out.append((var, members[var], b))
    return out


class _Source:
    """The rules, deffunctions and owned templates of some rule files."""

    def __init__(self, files: list[tuple[str, str]]):
        self.templates = {t: (OWNER_SLOT[t], PERCEIVED_SLOT.get(t)) for t in OWNER_SLOT}
        self.rules: list[tuple[str, SList]] = []
        self.functions: dict[str, tuple[str, SList]] = {}
        for shown, text in files:
            for c in read(text):
                name = c[1] if len(c) > 1 and isinstance(c[1], str) else None
                if c.head == "deftemplate" and name not in self.templates:
                    slots = {s[1] for s in c[2:] if isinstance(s, SList) and s.head in ("slot", "multislot")}
                    if "own" in slots:
                        self.templates[name] = ("own", "other" if "other" in slots else None)
                elif c.head == "defrule":
                    self.rules = [r for r in self.rules if r[1][1] != name] + [(shown, c)]
                elif c.head == "deffunction":
                    self.functions[name] = (shown, c)

    def owner_params(self) -> dict[str, dict[int, set]]:
        """For each deffunction, the argument positions whose ship's owned facts it reads (through
        a fact-set query, or by passing the argument on to such a function): position -> what."""
        params = {n: _params(c) for n, (_, c) in self.functions.items()}
        found: dict[str, dict[int, set]] = {n: {} for n in self.functions}
        for n, (_, c) in self.functions.items():
            for q in _calls(c):
                if q.head in QUERIES:
                    for _, tpl, value in _query_owners(q, self.templates):
                        if value in params[n]:
                            found[n].setdefault(params[n].index(value), set()).add(
                                f"{tpl} {self.templates[tpl][0]}")
        grew = True
        while grew:
            grew = False
            for n, (_, c) in self.functions.items():
                for call in _calls(c):
                    for pos, what in list(found.get(call.head, {}).items()):
                        arg = call[pos + 1] if pos + 1 < len(call) else None
                        if arg in params[n] and params[n].index(arg) not in found[n]:
                            found[n][params[n].index(arg)] = {f"{w} through {call.head}" for w in what}
                            grew = True
        return found


def _params(fn: SList) -> list[str]:
    """A deffunction's parameter names: (deffunction name ["comment"] (?a ?b $?rest) ...)."""
    lst = next((x for x in fn[2:] if isinstance(x, SList)), SList())
    return [p for p in lst if isinstance(p, str)]


def _principal(patterns: list[_Pattern]) -> str | None:
    """The rule's own ship: the first owner value that is never a perceived ship."""
    seen = {p.perceived for p in patterns}
    owners = [p.owner for p in patterns if p.owner is not None]
    return next((o for o in owners if o not in seen), owners[0] if owners else None)


def _rule_warnings(shown: str, rule: SList, src: _Source, owner_params, foreign_calls: dict) -> list[MindWarning]:
    name = str(rule[1])
    arrow = next((i for i, x in enumerate(rule) if x == "=>"), len(rule))
    pats: list[_Pattern] = []
    _patterns(rule[2:arrow], src.templates, pats)
    own = _principal(pats)
    perceived = {p.perceived: p for p in pats if p.perceived is not None}
    out = []

    def why(var: str) -> str:
        p = perceived.get(var)
        return f"; {var} is a perceived ship ({p.template} {src.templates[p.template][1]}, line {p.line})" if p else ""

    for p in pats:
        slot = src.templates[p.template][0]
        if p.owner is not None and own is not None and p.owner != own:
            out.append(MindWarning(shown, p.line, "rule", name,
                                   f"joins private facts of two own ships: ({p.template} ({slot} {p.owner}) ...) "
                                   f"is {p.owner}'s, the rule's own ship is {own}{why(p.owner)}"))
        elif p.owner is None and len(pats) > 1:
            out.append(MindWarning(shown, p.line, "rule", name,
                                   f"leaves the owner slot {slot} of ({p.template} ...) open: it matches every "
                                   f"own ship's {p.template} facts"))
    for call in [c for x in rule[2:] for c in _calls(x) if c.head not in src.templates]:
        if call.head in QUERIES:
            if _open_message(call, src.templates):
                out.append(MindWarning(shown, call.line, "rule", name, _open_message(call, src.templates)))
            for _, tpl, value in _query_owners(call, src.templates):
                if _VAR.fullmatch(value or "") and own is not None and value != own:
                    out.append(MindWarning(shown, call.line, "rule", name,
                                           f"queries {tpl} facts of {value}, not of its own ship {own}{why(value)}"))
        for pos, what in owner_params.get(call.head, {}).items():
            arg = call[pos + 1] if pos + 1 < len(call) else None
            if isinstance(arg, str) and _VAR.fullmatch(arg) and own is not None and arg != own \
                    and (arg in perceived or any(p.owner == arg for p in pats)):
                out.append(MindWarning(shown, call.line, "rule", name,
                                       f"passes {arg}, not its own ship {own}, to {call.head}, which reads the "
                                       f"facts ({', '.join(sorted(what))}) of its argument {pos + 1}{why(arg)}"))
                foreign_calls.setdefault(call.head, (name, shown, rule.line))
    return out


def check_minds(files: list[tuple[str, str]], report: set[str] | None = None) -> list[MindWarning]:
    """Warnings for the rules and deffunctions of `files` ((shown name, CLIPS text), in load order)
    that read another own ship's facts; only those of files in `report` (None: all)."""
    src = _Source(files)
    owner_params = src.owner_params()
    foreign: dict[str, tuple] = {}
    out = []
    for shown, rule in src.rules:
        out += _rule_warnings(shown, rule, src, owner_params, foreign)
    called = {c.head for _, r in src.rules for c in _calls(r)}
    called |= {c.head for _, f in src.functions.values() for c in _calls(f)[1:]}
    for fname, (shown, fn) in src.functions.items():
        for q in (c for c in _calls(fn) if c.head in QUERIES):
            if fname in called and _open_message(q, src.templates):  # (Python's ood-take-orders: not called)
                out.append(MindWarning(shown, q.line, "deffunction", fname, _open_message(q, src.templates)))
            owners = _query_owners(q, src.templates)
            if len({v for _, _, v in owners}) > 1:
                out.append(MindWarning(shown, q.line, "deffunction", fname,
                                       "joins facts of two own ships in one query: "
                                       + ", ".join(f"{m}:{src.templates[t][0]} = {v}" for m, t, v in owners)))
        if fname in foreign:
            rule, rfile, rline = foreign[fname]
            reads = ", ".join(sorted(set().union(*owner_params[fname].values())))
            out.append(MindWarning(shown, fn.line, "deffunction", fname,
                                   f"reads the facts ({reads}) of the ship it is given, and rule {rule} "
                                   f"({rfile}, line {rline}) gives it another own ship"))
    keep = [w for w in out if report is None or w.file in report]
    return sorted(set(keep), key=lambda w: (w.file, w.line, w.name, w.message))


def check_minds_files(paths: list[str], builtin: list[Path], report_builtin: bool = False) -> list[MindWarning]:
    """check_minds on the built-in files (paths) then the user files, reporting the user files'
    warnings (and the built-ins' with report_builtin)."""
    files = [(p.name, p.read_text(errors="replace")) for p in builtin]
    files += [(str(p), Path(p).read_text(errors="replace")) for p in paths]
    report = {str(p) for p in paths} | ({p.name for p in builtin} if report_builtin else set())
    return check_minds(files, report)
