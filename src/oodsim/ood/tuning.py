"""What may go unwritten, decided from the rules loaded now: ship positions no rule reads, quiet contacts.

Both tunings leave facts unrewritten only where no loaded rule or function could tell the
difference; they are made again whenever anything but a decision cycle touched CLIPS.
"""

from __future__ import annotations

import itertools
import re
from typing import Mapping

from .native import PairReader
from .quiet import READ_BACK, QuietContacts, soundness
from .sync import FactSync

# A rule or function reads a position when it names slot x or y in a pattern, `?f:x`, or calls
# fact-slot-value (any slot: counted as a read).  No built-in rule does.
_READS_POSITION = re.compile(r"\((?:x|y)[\s)]|\?[\w-]+:(?:x|y)\b|fact-slot-value")
UNREAD_POSITION_YD = 500.0  # ship x/y that no loaded rule reads are rewritten only this far apart
QUIET_LIMITS = ("act-range", "cpa-risk", "tcpa-act", "goal-slow-range")  # the globals the gate's test uses


def tune_unread_positions(env, sync: FactSync, resolution: Mapping[str, float], positions_given: bool) -> bool:
    """Ship x/y deadband: the resolution's when a loaded rule or function reads a position or the
    caller gave x/y a resolution (or one number for all), else UNREAD_POSITION_YD; True in the first
    case.  A ship fact rewritten for a 25-yd move re-fires every rule that matches it
    (transit-goal-steer's intent and the choice among intents): a fifth of a 1,000-ship fleet's CPU time."""
    text = "\n".join(str(c) for c in itertools.chain(env.rules(), env.functions()))
    read = positions_given or _READS_POSITION.search(text) is not None
    tab = sync.ships
    for slot in ("x", "y"):
        c = tab.num_slots.index(slot)
        tab.tol[0, c] = resolution.get(slot, 0.0) if read else max(UNREAD_POSITION_YD, resolution.get(slot, 0.0))
    return read


def tune_quiet_contacts(env, cenv, sync: FactSync, enabled: bool, builtin_rules: Mapping[str, str]) -> str | None:
    """Turn the quiet-contact gate (`sync.quiet`) on when the loaded rules allow it (quiet.soundness),
    with the risk flag's limits as CLIPS has them now; None, or why the gate is off."""
    sync.quiet = None
    tab = sync.contacts
    if not enabled:
        return "turned off"
    if tab.writer is None:
        return "no compiled fact writer"
    reason = soundness({r.name: str(r) for r in env.rules()}, {f.name: str(f) for f in env.functions()},
                       builtin_rules)
    if reason is not None:
        return reason
    limits = {}
    for name in QUIET_LIMITS:
        g = env.find_global(name)
        if g is None or not isinstance(g.value, (int, float)):
            return f"no number ?*{name}*"
        limits[name] = float(g.value)
    goal_tol = float(sync.ships.tol[0, sync.ships.num_slots.index("goal-range")])
    sync.quiet = QuietContacts(PairReader(cenv, tab.writer, READ_BACK), limits, tab.tol, goal_tol)
    return None
