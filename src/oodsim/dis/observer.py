"""Connects a running simulation to a DIS exercise: publish our ships each step, hear remote ones."""

from __future__ import annotations

import numpy as np

from .link import DisLink


class DisObserver:
    """Each physics step: publish the fleet (send policy applied), then hand remote entities to the sim."""

    def __init__(self, link: DisLink):
        self.link = link

    def on_step(self, sim) -> None:
        f, s = sim.fleet, sim.fleet.state
        zeros = np.zeros(len(f))
        sim.remote = self.link.step(sim.t, f.ids, f.classes, s.x, s.y, zeros, s.heading, np.abs(f.speed_kts),
                                    course=np.where(s.u < 0, s.course + 180.0, s.course), roll=s.roll)

    def on_event(self, sim, record: dict) -> None:
        pass

    def close(self, sim) -> dict:
        self.link.close(sim.t)
        return self.link.summary()
