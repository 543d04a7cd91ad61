"""The decision panel's look inside the OOD engine: one entity's current CLIPS facts and the agenda.

Called only from the simulation's own thread, between steps (a `{"cmd": "inspect", "entity": ID}`
browser message, validated by `protocol.parse`, answered by `LiveSource.apply`).  The entity id is
matched against the simulation's entities before anything is read; no browser text reaches CLIPS.
Facts are selected in Python by their entity slots (`id`, `own`, `other`, ...) so the cost is one pass
over the facts of those templates, not a query per fact.
"""

from __future__ import annotations

import re
import time

from ..ood.engine import _release

# slots that name an entity: a fact "mentions" entity X when one of these holds the symbol X
ENTITY_SLOTS = ("id", "own", "other", "ship", "helo", "entity", "on", "shooter", "target")
PRIMARY_SLOTS = ("id", "own", "ship", "helo", "entity", "shooter")  # X is the fact's subject
MAX_FACTS = 200  # a message stays small; the rest are counted in "more"
MAX_AGENDA = 100
MIN_INTERVAL_S = 0.25  # wall seconds: inspects of one entity more often than this share one answer
_ACTIVATION = re.compile(r"^\s*(-?\d+)\s+(\S+?):\s*(.*)$")


class Inspector:
    """Reads `sim.engine` for one entity at a time; remembers the engine's entity-slot templates."""

    def __init__(self, sim):
        self.sim = sim
        self._templates: list | None = None
        self._cache: dict[str, tuple[float, float, dict]] = {}  # id -> (wall time, sim t, answer)

    def _entity_templates(self) -> list:
        """[(template, entity slots in it)] in definition order (templates with no entity slot skipped)."""
        if self._templates is None:
            out = []
            for tpl in self.sim.engine.env.templates():
                if getattr(tpl, "implied", False):
                    continue
                slots = [s.name for s in tpl.slots]
                keys = tuple(k for k in ENTITY_SLOTS if k in slots)
                if keys:
                    out.append((tpl, keys))
            self._templates = out
        return self._templates

    def inspect(self, ident: str) -> dict:
        now = time.perf_counter()
        hit = self._cache.get(ident)
        if hit is not None and (hit[1] == self.sim.t or now - hit[0] < MIN_INTERVAL_S):
            return hit[2]
        answer = self._read(ident)
        self._cache = {k: v for k, v in self._cache.items() if now - v[0] < 5.0}
        self._cache[ident] = (now, self.sim.t, answer)
        return answer

    def _read(self, ident: str) -> dict:
        own, others = [], []  # (fact index, text): ident as subject, ident as the other party
        for tpl, keys in self._entity_templates():
            for f in tpl.facts():
                try:
                    hit = [k for k in keys if str(f[k]) == ident]
                    if hit:
                        subject = any(k in PRIMARY_SLOTS for k in hit)
                        (own if subject else others).append((f.index, str(f)))
                finally:
                    _release(f)  # a wrapper of ours: drop its hold on the fact
        found = own + others
        n_own = min(len(own), MAX_FACTS)
        mine = {i for i, _ in found}
        eng = self.sim.engine
        eng.drain_output()  # nothing in a serve session reads rule printouts; keep them out of the agenda text
        text, ok = eng.console_eval("(agenda)")
        agenda = []
        for line in text.splitlines() if ok else []:
            m = _ACTIVATION.match(line)
            if m is None:
                continue
            idx = {int(tok[2:]) for tok in re.findall(r"f-\d+", m.group(3))}
            agenda.append({"salience": int(m.group(1)), "rule": m.group(2), "facts": m.group(3),
                           "mentions": bool(idx & mine)})
        return {"entity": ident, "t": round(self.sim.t, 2),
                "facts": [t for _, t in found[:MAX_FACTS]], "indices": [i for i, _ in found[:MAX_FACTS]],
                "subject": n_own,  # the first `subject` facts are about the entity itself, the rest name it
                "more_facts": max(0, len(found) - MAX_FACTS),
                "agenda": agenda[:MAX_AGENDA], "more_agenda": max(0, len(agenda) - MAX_AGENDA)}
