"""Observers of a running simulation: the run recorder (tracks/events files) and its first event."""

from __future__ import annotations

from ..outputs.recorder import RunRecorder


def start_event(scenario) -> dict:
    """The `start` event of events.jsonl: scenario, seed and the entities as they start."""
    return {"t": 0.0, "entity": "", "kind": "start", "scenario": scenario.name, "seed": scenario.seed,
            "entities": [{"id": e.id, "class": e.cls, "x": e.x, "y": e.y, "heading": e.heading,
                          "speed": e.speed, "behavior": e.behavior} for e in scenario.entities]}


class RecorderObserver:
    """Writes events as they happen and a track row per entity every `track_interval` seconds."""

    part = "recorder"  # its name in a live run's faults

    def __init__(self, recorder: RunRecorder, track_interval: float):
        self.rec = recorder
        self.interval = track_interval
        self._next = 0.0

    def on_event(self, sim, record: dict) -> None:
        self.rec.event(record)

    def on_step(self, sim) -> None:
        if sim.t + 1e-9 >= self._next:
            self.write_tracks(sim)
            self._next += self.interval

    def write_tracks(self, sim) -> None:
        f, s = sim.fleet, sim.fleet.state
        self.rec.track_rows(sim.t, f.ids, f.classes,
                            {"x": s.x, "y": s.y, "z": 0.0 * s.x, "heading": s.heading, "speed": f.speed_kts,
                             "rudder": s.rudder, "rpm": s.n, "turn_rate": s.r, "roll": s.roll,
                             "pitch": 0.0 * s.x}, "local")
        air = getattr(sim, "air", None)
        if air is not None and len(air):  # helicopters, aircraft, missiles in flight: z and pitch too
            ids, classes, cols = air.track_columns()
            self.rec.track_rows(sim.t, ids, classes, cols, "local")
        r = sim.remote
        if r is not None and len(r):
            self.rec.track_rows(sim.t, r.ids, r.classes,
                                {"x": r.x, "y": r.y, "z": r.z, "heading": r.heading, "speed": r.speed,
                                 "roll": r.roll, "pitch": r.pitch}, "dis")
