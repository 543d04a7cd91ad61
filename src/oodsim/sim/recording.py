"""A live run's observers and run folder, each part's faults contained (sim/faults.py).

`Recording` guards the observers it is given (DIS, the viewer's feed ...) and, with a run folder, the
recorder of tracks.csv and events.jsonl; `finish` writes summary.json and tracks.png as `oodsim run`
does, once, whatever state the parts are in (a full disk, a closed socket).
"""

from __future__ import annotations

from pathlib import Path

from ..outputs.plot_run import plot_run
from ..outputs.recorder import RunRecorder
from .faults import FaultLog, Guarded
from .observers import RecorderObserver, start_event


class Recording:
    """Guards `observers` and records the run into `run_dir` (None: nothing written) for one Simulation."""

    def __init__(self, sim, faults: FaultLog, run_dir: Path | None = None, observers=(), track_interval: float = 1.0):
        self.sim, self.faults = sim, faults
        self.run_dir = Path(run_dir) if run_dir is not None else None
        self.guards = [Guarded(o, getattr(o, "part", type(o).__name__), faults) for o in observers]
        self.recorder = None
        if self.run_dir is not None:
            try:
                self.recorder = RunRecorder(self.run_dir)
                self.recorder.event(start_event(sim.scenario))
            except OSError as exc:
                faults.record(RecorderObserver.part, exc, sim.t, off=True)
            else:
                self.guards.append(Guarded(RecorderObserver(self.recorder, track_interval), RecorderObserver.part,
                                           faults))
        sim.observers.extend(self.guards)
        self.observers_closed = False
        self.written = False
        self._closed: dict = {}  # part -> what its close(sim) returned (DIS: its counters)

    def live_observers(self) -> list:
        """The guarded observers (not the recorder) that have not failed: what a restarted run can reuse."""
        return [g.observer for g in self.guards if not g.off and g.part != RecorderObserver.part]

    def close_observers(self) -> None:
        """Close every observer but the recorder (sockets released), once."""
        if not self.observers_closed:
            self.observers_closed = True
            for g in self.guards:
                if g.part != RecorderObserver.part:
                    self._closed[g.part] = g.close(self.sim)

    def finish(self, complete: bool, error: str | None = None) -> dict:
        """Close the recorder and write summary.json and tracks.png (once); returns the summary."""
        sim = self.sim
        summary = sim.summary(complete=complete)
        if isinstance(self._closed.get("DIS link"), dict):
            summary["dis"] = self._closed["DIS link"]
        summary.update(faults=self.faults.entries(), error=error)
        if self.recorder is None or self.written:
            return summary
        self.written = True
        summary["out"] = str(self.run_dir)
        self._contained(RecorderObserver.part, self.recorder.close)
        sc = sim.scenario
        self._contained("plot", lambda: plot_run(self.run_dir, f"{sc.name} (seed {sc.seed}), {sim.t:.0f} s",
                                                 sc.chart, sc.area))
        self._contained(RecorderObserver.part, lambda: self.recorder.write_summary(summary))
        return summary

    def _contained(self, part: str, fn) -> None:
        try:
            fn()
        except Exception as exc:
            self.faults.record(part, exc, self.sim.t)
