"""`oodsim run --trace RULE|all`: each firing of the named rules with the facts it matched, into trace.log."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

from ..errors import UserError


class RuleTrace:
    """Logs firings of `rules` (names or "all") of a simulation's engine; off unless asked for."""

    def __init__(self, sim, rules):
        self.sim = sim
        self.count = 0
        self.by_rule: Counter = Counter()
        self._fh = None
        try:
            self.rules = sim.engine.trace(list(rules), self._fired)
        except UserError as exc:  # an unknown rule name
            raise UserError(f"--{exc}") from None

    def open(self, path: Path) -> None:
        """Start writing to `path` (the run folder's trace.log)."""
        self._fh = open(path, "w", encoding="utf-8")
        shown = "all rules" if len(self.rules) > 12 else ", ".join(self.rules)
        self._fh.write(f"# oodsim trace: {shown}; each firing, then the facts its patterns matched\n")

    def _fired(self, rule: str, facts: list[tuple[int, str]]) -> None:
        self.count += 1
        self.by_rule[rule] += 1
        if self._fh is not None:
            lines = [f"t={self.sim.t:.1f} s  FIRE {rule}\n"]
            lines += [f"    f-{i:<6d} {text}\n" for i, text in facts]
            self._fh.write("".join(lines))

    def close(self) -> dict:
        """Stop tracing; the counts for summary.json."""
        self.sim.engine.untrace()
        if self._fh is not None:
            self._fh.close()
            self._fh = None
        return {"trace_firings": self.count, "trace_by_rule": dict(sorted(self.by_rule.items()))}
