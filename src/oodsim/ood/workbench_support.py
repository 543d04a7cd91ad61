"""What the workbench asks of an engine besides decisions: facts and rules to read, tracing, a console.

`WorkbenchSupport` is a part of `OODEngine` (it reads the engine's `env`, capture `_cap`, fact
tables `sync` and `rule_files`); none of it runs in a decision cycle unless a person asked for it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Iterable

import clips

from ..errors import UserError
from .clipsapi import release

@dataclass(frozen=True)
class RuleInfo:
    """One rule as `oodsim rules list` shows it."""

    name: str
    file: str
    module: str
    salience: int | None  # evaluated; None if the expression cannot be evaluated now
    salience_expr: str  # as written, e.g. ?*assess*
    comment: str  # the defrule's doc string, on one line


_DEFRULE_RE = re.compile(r'\(defrule\s+\S+\s*(?:"((?:[^"\\]|\\.)*)")?', re.S)
_FIRE_RE = re.compile(r"FIRE\s+\d+\s+(\S+?):\s*(.*)")


def _salience_expr(text: str) -> str | None:
    """The expression after `(declare (salience` in a rule's text, parentheses balanced."""
    m = re.search(r"\(declare\s+\(salience\s+", text)
    if m is None:
        return None
    i, depth = m.end(), 0
    for j in range(i, len(text)):
        c = text[j]
        if c == "(":
            depth += 1
        elif c == ")":
            if depth == 0:
                return text[i:j].strip()
            depth -= 1
        elif c.isspace() and depth == 0:
            return text[i:j].strip()
    return None


def _clips_text(value) -> str:
    """A Python value from clipspy as the CLIPS prompt prints it."""
    if isinstance(value, clips.Symbol):
        return str(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple)):
        return "(" + " ".join(_clips_text(v) for v in value) + ")"
    if isinstance(value, clips.facts.Fact):
        return f"<Fact-{value.index}>"
    return str(value)


class WorkbenchSupport:
    """Inspection, tracing and console methods of `OODEngine` (oodsim rules, oodsim why, the console)."""

    def facts(self, template: str | None = None) -> list[str]:
        """Current facts as CLIPS text, optionally of one template."""
        self.flush_quiet()
        facts = self.env.facts() if template is None else self.env.find_template(template).facts()
        out = []
        for f in facts:
            out.append(str(f))
            if not self.sync.owns(f):
                release(f)  # a wrapper of our own for printing only
        return out

    def rules(self) -> list[tuple[str, str]]:
        """(rule name, file that defined it) for every rule, in definition order."""
        return [(r.name, self.rule_files.get(r.name, "?")) for r in self.env.rules()]

    def drain_output(self) -> list[str]:
        """What rules printed to stdout since the last call."""
        out, self._cap.output[:] = "".join(self._cap.output), []
        return out.splitlines()

    def rule_table(self) -> list["RuleInfo"]:
        """Every rule with its file, module, salience (value and expression) and doc string."""
        out = []
        for r in self.env.rules():
            text = str(r)
            m = _DEFRULE_RE.match(text)
            comment = " ".join(m.group(1).replace('\\"', '"').split()) if m and m.group(1) is not None else ""
            expr = _salience_expr(text[m.end():] if m else text)
            try:
                value = int(self.env.eval(expr)) if expr else 0
            except (clips.CLIPSError, TypeError, ValueError):
                value = None
            self._cap.errors.clear()
            out.append(RuleInfo(r.name, self.rule_files.get(r.name, "?"), str(r.module.name), value,
                                expr or "0", comment))
        return out

    def trace(self, rules: Iterable[str], on_fire) -> list[str]:
        """Watch firings of `rules` (names, or "all"): `on_fire(rule, [(fact index, fact text)...])` is
        called at each firing, before its actions run, with the facts its patterns matched."""
        wanted = list(rules)
        known = [n for n, _ in self.rules()]
        if "all" in wanted:
            self.env.eval("(watch rules)")  # rules loaded later are watched too
            names = known
        else:
            missing = [r for r in wanted if r not in known]
            if missing:
                raise UserError(f"trace: no rule named {missing[0]!r} (see `oodsim rules list`)")
            names = list(dict.fromkeys(wanted))
            for r in names:
                self.env.find_rule(r).watch_firings = True
        self._cap.fire_hook = lambda line: self._fired(line, on_fire)
        return names

    def _fired(self, line: str, on_fire) -> None:
        m = _FIRE_RE.match(line)
        if m is None:
            return
        facts = []
        for tok in m.group(2).split(","):
            tok = tok.strip()
            if tok.startswith("f-") and tok[2:].isdigit():
                text = self.env.eval(f'(if (fact-existp {tok[2:]}) then (ppfact {tok[2:]} nil) else "")')
                facts.append((int(tok[2:]), " ".join(str(text).split())))
        on_fire(m.group(1).split("::")[-1], facts)

    def untrace(self) -> None:
        """Stop tracing (see `trace`)."""
        self.env.eval("(unwatch rules)")
        self._cap.fire_hook = None
        if self._cap._line:
            self._cap.output.append(self._cap._line)
            self._cap._line = ""

    def console_eval(self, expression: str) -> tuple[str, bool]:
        """Evaluate one expression as the CLIPS prompt does: (what it printed and its value, or
        CLIPS's error message; True if it worked).  Facts Python owns that it retracted come back
        next cycle."""
        self._touched = True
        self.flush_quiet()
        self._cap.errors.clear()
        ok, value = True, None
        try:
            value = self.env.eval(expression)
        except clips.CLIPSError as exc:
            ok, value = False, exc
        text = "".join(self._cap.output)
        self._cap.output[:] = []
        if not ok:
            err = "".join(self._cap.errors).strip() or str(value)
            text += ("\n" if text and not text.endswith("\n") else "") + err
        elif value is not None:
            text += _clips_text(value)
            if isinstance(value, clips.facts.Fact) and not self.sync.owns(value):
                release(value)
        self._cap.errors.clear()
        for tbl in self.sync.tables:  # a Python-owned fact retracted (or replaced) at the prompt
            if any(not f.exists for f in tbl.facts):
                tbl.retract_all()
        return text.rstrip("\n"), ok
