"""Connects a running simulation to a DIS exercise: publish our entities, hear remote ones, once per
decision cycle by default (the OOD reads remote entities only when it decides)."""

from __future__ import annotations

import numpy as np

from .link import DisLink


class DisObserver:
    """Every ``every`` physics steps: publish ships and air entities (send policy applied), then hand remote
    entities to the sim.  A SAM `launch` sends a Fire PDU, its `impact` or `miss` a Detonation PDU.

    ``every=None`` (the default) is ``sim.steps_per_decision``: the link runs after the physics step that
    ends at a decision time, so ``sim.remote`` is dead-reckoned to the very time the OOD decides and the
    incident checks run.  The send policy is applied at that rate (10 Hz by default): heartbeats stay
    5 s, a DR error above the threshold goes out at the next cycle.  ``every=1`` is every physics step.
    """

    part = "DIS link"  # its name in a live run's faults

    def __init__(self, link: DisLink, every: int | None = None):
        if every is not None and int(every) < 1:
            raise ValueError(f"every={every}: expected a whole number of physics steps >= 1")
        self.link = link
        self.every = None if every is None else int(every)

    def on_step(self, sim) -> None:
        every = self.every or getattr(sim, "steps_per_decision", 1)
        if sim.k % every:
            return
        f, s = sim.fleet, sim.fleet.state
        zeros = np.zeros(len(f))
        ids, classes = list(f.ids), list(f.classes)
        cols = {"x": s.x, "y": s.y, "z": zeros, "heading": s.heading, "speed": np.abs(f.speed_kts),
                "course": np.where(s.u < 0, s.course + 180.0, s.course), "roll": s.roll, "pitch": zeros,
                "climb": zeros}
        air = getattr(sim, "air", None)
        if air is not None and len(air):
            p = air.pose()
            ids += p["ids"]
            classes += p["classes"]
            cols = {k: np.concatenate([v, p["heading"] if k == "course" else p[k]]) for k, v in cols.items()}
        sim.remote = self.link.step(sim.t, ids, classes, cols["x"], cols["y"], cols["z"], cols["heading"],
                                    cols["speed"], course=cols["course"], roll=cols["roll"], pitch=cols["pitch"],
                                    climb=cols["climb"])

    def on_event(self, sim, record: dict) -> None:
        kind = record.get("kind")
        if kind == "launch":
            self.link.fire(record["t"], record["shooter"], record["entity"], record.get("target"),
                           x=record["x"], y=record["y"], z=record["z"])
        elif kind in ("impact", "miss"):
            self.link.detonate(record["t"], record["entity"], record.get("target") if kind == "impact" else None,
                               result=kind, x=record["x"], y=record["y"], z=record["z"])

    def close(self, sim) -> dict:
        self.link.close(sim.t)
        return self.link.summary()
