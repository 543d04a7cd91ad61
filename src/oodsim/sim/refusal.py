"""Why a user command cannot be carried out now: an unknown or gone entity, a helicopter already on that deck.

A scenario's commands are checked against its entities when it loads (exit 2); these are the checks of
the moment a command falls due, whose failure is a `refused` event (`reason`) and never stops a run.
"""

from __future__ import annotations

from ..world.scenario import check_command


def why_refused(sim, entity, order, on=None, target=None) -> str | None:
    """The one-line reason `order` cannot be carried out now (None if it can)."""
    air = sim.air
    known = {**dict(zip(sim.fleet.ids, sim.fleet.classes)), **air.classes()}
    problem = check_command(known, entity, order, on, target)
    if problem:
        for ref in (entity, on, target):
            if ref is not None and ref not in known and ref in air.gone:
                return f"{ref} is gone ({air.gone[ref]})"
        return problem
    if order == "land" and on is not None and entity in air.helo_ids:
        k = air.helo_ids.index(entity)
        if air.h_mode[k] == "ride" and air.h_on[k] == on:
            return f"{entity} is already on {on}'s deck"
    return None
