"""What the viewer shows: a live simulation, a finished run, or a DIS exercise, each in its own thread.

Each is a Source (viewer/pacing.py: the pacing loop, the command inbox, frame publishing) that adds
its own picture: stepping a Simulation, interpolating a run's tracks, or a DIS receiver's snapshot.
A fault of a part (an observer, a frame, a command) is logged and shown; only an error in the core
step stops the picture.
"""

from __future__ import annotations

import csv
import math
import time
from pathlib import Path

import numpy as np

from ..errors import CommandRefused, UserError
from ..shipclass import SHIP_CLASSES, load_class
from ..sim.faults import FaultLog
from . import frames
from .hub import Hub
from .pacing import FRAME_HZ, STEP_BUDGET_S, TRAILS_EVERY_S, Source  # noqa: F401 (importable from here)


class _ViewerObserver:
    """Simulation observer: events go to the hub (and the status words), nothing else."""

    part = "viewer feed"  # its name in the run's faults

    def __init__(self, hub: Hub, status: frames.EventStatus):
        self.hub, self.status = hub, status

    def on_event(self, sim, record: dict) -> None:
        self.status.on_event(record)
        self.hub.event(record)

    def on_step(self, sim) -> None:
        pass


def clock(t: float) -> str:
    """hh:mm:ss of a sim time, as the page's clock shows it."""
    t = max(0, int(t))
    return f"{t // 3600:02d}:{t // 60 % 60:02d}:{t % 60:02d}"


class LiveSource(Source):
    """A Simulation stepped in real time x rate; browser commands go through `Simulation.command`.

    Its observers (the viewer's feed, `extra_observers` such as DIS, the recorder of `run_dir`) are
    guarded: a fault switches that part off and the run goes on.  An error in the core step stops it;
    `restart` then starts the scenario afresh (its outputs in RUN_DIR-restartN).
    """

    mode = "live"
    controls = ("pause", "rate", "land", "hover", "launch", "fire", "inspect", "restart")

    def __init__(self, sim, hub: Hub | None = None, rate: float = 1.0, duration: float | None = None,
                 frame_hz: float = FRAME_HZ, extra_observers=(), run_dir: Path | None = None):
        super().__init__(hub, rate, frame_hz)
        self.duration = float(duration if duration is not None else sim.scenario.duration)
        self.base_dir = Path(run_dir) if run_dir is not None else None
        self.restarts = 0
        self._begin(sim, self.base_dir, list(extra_observers))

    def _begin(self, sim, run_dir: Path | None, observers: list) -> None:
        """Show `sim`: fresh status words, trails and fault log; its observers guarded, its run recorded."""
        from ..sim.recording import Recording

        self.sim = sim
        self.status = frames.EventStatus()
        self.trails = frames.Trails()
        self._owed = 0.0
        self._inspector = None  # made on the first inspect
        self.error = None
        self.faults = FaultLog(run_dir, on_fault=self._fault_event)
        self.recording = Recording(sim, self.faults, run_dir, [_ViewerObserver(self.hub, self.status), *observers])

    def describe(self) -> str:
        return f"scenario {self.sim.scenario.name}"

    @property
    def run_dir(self) -> Path | None:
        return self.recording.run_dir

    @property
    def sim_time(self) -> float:
        return self.sim.t

    @property
    def finished(self) -> bool:
        return self.sim.t >= self.duration - 1e-9

    def world(self) -> dict:
        sc = self.sim.scenario
        return frames.world_message("live", sc.name, sc.world, sc.chart, sc.area, frames.box_margin(self.sim),
                                    controls=list(self.controls),
                                    duration=self.duration, seed=sc.seed)

    def advance(self, sim_seconds: float, deadline: float) -> None:
        dt = self.sim.dt
        self._owed = min(self._owed + sim_seconds, self.duration - self.sim.t)
        while self._owed >= dt / 2 and not self.finished:
            self.sim.step()
            self._owed -= dt
            if time.perf_counter() > deadline:  # falling behind: drop the debt, report the real rate
                self._owed = 0.0
                break

    def stop_run(self, exc: Exception) -> None:
        super().stop_run(exc)
        self.error = (f"the simulation stopped at {clock(self.sim.t)}: {exc.__class__.__name__}: {exc}"
                      " (restart the scenario to go on)")
        self.recording.finish(complete=False, error=self.error)

    def frame(self, trails: bool = False) -> dict:
        rows = frames.sim_entities(self.sim, self.status)
        self.trails.update(self.sim.t, rows)
        out = {**self._frame_head(), "entities": rows, "cpa": frames.cpa_rows(self.sim)}
        if trails:
            out["trails"] = self.trails.as_dict()
        return out

    # -- commands ---------------------------------------------------------------------------------
    def _rows(self) -> list[dict]:
        return frames.sim_entities(self.sim, self.status)

    def _first(self, classes, what: str) -> str:
        for r in self._rows():
            if r["cls"] in classes and not r.get("remote"):
                return r["id"]
        raise UserError(f"no {what} ({', '.join(classes)}) in scenario {self.sim.scenario.name}")

    def _default_ship(self, order: str) -> str:
        """The first own ship of a class whose file names `order` in [air_ops] default_for."""
        return self._first([c for c in SHIP_CLASSES if order in load_class(c).default_for], f"ship for {order}")

    def nearest_hostile(self, shooter: str) -> str:
        rows = self._rows()
        me = next((r for r in rows if r["id"] == shooter), None)
        if me is None:
            raise UserError(f"unknown entity {shooter!r}")
        hostile = [r for r in rows if r["side"] == "hostile" and r["status"] != "destroyed" and r["cls"] != "SAM"]
        if not hostile:
            raise UserError(f"no hostile contact for {shooter} to fire at")
        return min(hostile, key=lambda r: math.hypot(r["x"] - me["x"], r["y"] - me["y"]))["id"]

    def apply(self, cmd: dict) -> dict:
        name = cmd["cmd"]
        if name in ("land", "hover", "launch", "fire"):
            return self.order(cmd)
        if name == "inspect":
            return self.inspect(cmd["entity"])
        if name == "restart":
            return self.restart()
        return super().apply(cmd)

    def order(self, cmd: dict) -> dict:
        """A helicopter order or fire as `Simulation.command`; one that cannot be carried out is refused
        (a `refused` event, counted) and raises CommandRefused."""
        name = cmd["cmd"]
        try:
            if name == "fire":
                entity = cmd.get("entity") or self._default_ship("fire")
                rec = self.sim.command(entity, "fire", target=cmd.get("target") or self.nearest_hostile(entity))
            else:
                entity = cmd.get("entity") or self._first(("HELO",), "helicopter")
                on = cmd.get("on")
                if on is None and name != "launch":
                    on = self._default_ship(name)
                rec = self.sim.command(entity, name, on=on)
        except CommandRefused:
            raise
        except UserError as exc:  # no such entity to default to: refused all the same
            raise self.sim.refuse(cmd.get("entity"), name, cmd.get("on") or cmd.get("target"), str(exc)) from None
        return {"command": {k: v for k, v in rec.items() if v is not None}}

    def restart(self) -> dict:
        """The scenario afresh (after the core step failed or the run finished); a new run folder."""
        from ..sim.simulation import Simulation

        if self.error is None and not self.finished:
            raise UserError("restart: the run is still going (restart is offered once it has stopped)")
        self.recording.finish(complete=self.error is None, error=self.error)
        observers = [o for o in self.recording.live_observers() if not isinstance(o, _ViewerObserver)]
        old = self.sim
        sim = Simulation(old.scenario, old.opt)
        self.restarts += 1
        base = self.base_dir
        run_dir = base.with_name(f"{base.name}-restart{self.restarts}") if base is not None else None
        self.hub.reset_events([])
        self._begin(sim, run_dir, observers)
        self.paused = False
        self.hub.publish(self.frame(trails=True))
        return {"restarts": self.restarts, "out": str(run_dir) if run_dir is not None else None}

    def inspect(self, ident: str) -> dict:
        """The entity's current facts and the engine's agenda (in this thread, between steps)."""
        from .inspection import Inspector

        if ident not in {r["id"] for r in self._rows()}:
            raise UserError(f"inspect: unknown entity {ident!r}")
        if self._inspector is None:
            self._inspector = Inspector(self.sim)
        return self._inspector.inspect(ident)

    def close(self) -> None:
        self.recording.close_observers()
        self.recording.finish(complete=self.finished and self.error is None, error=self.error)


# ------------------------------------------------------------------------------------------ replay
TRACK_FIELDS = ("t", "x", "y", "z", "heading", "speed")


def read_run_tracks(run_dir: Path) -> dict:
    """tracks.csv -> {id: {"class": str, "t", "x", "y", "z", "heading", "speed": arrays}} (bad rows skipped)."""
    cols: dict = {}
    with open(Path(run_dir) / "tracks.csv", newline="", encoding="utf-8") as f:
        for row in csv.DictReader(f):
            try:
                vals = [float(row.get(k) or 0.0) if k in ("z", "speed") else float(row[k]) for k in TRACK_FIELDS]
            except (TypeError, ValueError, KeyError):
                continue
            c = cols.setdefault(row.get("id", "?"), {"class": row.get("class", "?"), **{k: [] for k in TRACK_FIELDS}})
            for k, v in zip(TRACK_FIELDS, vals):
                c[k].append(v)
    return {i: {"class": c["class"], **{k: np.array(c[k]) for k in TRACK_FIELDS}} for i, c in cols.items()}


class ReplaySource(Source):
    """A finished run (tracks.csv + events.jsonl) played back with pause, rate and a time slider."""

    mode = "replay"
    controls = ("pause", "rate", "seek")

    def __init__(self, run_dir: Path, hub: Hub | None = None, rate: float = 1.0, frame_hz: float = FRAME_HZ,
                 scenario=None):
        from ..outputs.recorder import read_events

        super().__init__(hub, rate, frame_hz)
        self.run_dir = Path(run_dir)
        if not (self.run_dir / "tracks.csv").exists() or not (self.run_dir / "events.jsonl").exists():
            raise UserError(f"--replay {run_dir}: not a run folder (expected tracks.csv and events.jsonl "
                            "written by `oodsim run --out`)")
        self.tracks = read_run_tracks(self.run_dir)
        if not self.tracks:
            raise UserError(f"--replay {run_dir}: tracks.csv has no track rows")
        self.events = sorted((e for e in read_events(self.run_dir) if isinstance(e.get("t"), (int, float))),
                             key=lambda e: e["t"])
        self.t0 = min(float(tr["t"][0]) for tr in self.tracks.values())
        self.t1 = max(float(tr["t"][-1]) for tr in self.tracks.values())
        self.scenario = scenario if scenario is not None else self._scenario_of_run()
        self.t = self.t0
        self._ev_next = 0
        self.status = frames.EventStatus()
        self.trails = frames.Trails()
        self._interval = self._track_interval()
        self._seek(self.t0)

    def describe(self) -> str:
        return f"the replay of {self.run_dir}"

    def _scenario_of_run(self):
        """The run's scenario (for its chart or box), if it can still be loaded; None otherwise."""
        from ..world.scenario import load_scenario

        start = next((e for e in self.events if e.get("kind") == "start"), None)
        name = start.get("scenario") if start else None
        if not name:
            return None
        try:
            return load_scenario(str(name))
        except UserError:
            return None

    def _track_interval(self) -> float:
        d = [np.diff(tr["t"]) for tr in self.tracks.values() if len(tr["t"]) > 1]
        d = np.concatenate(d) if d else np.array([1.0])
        d = d[d > 0]
        return float(np.median(d)) if len(d) else 1.0

    @property
    def sim_time(self) -> float:
        return self.t

    @property
    def finished(self) -> bool:
        return self.t >= self.t1 - 1e-9

    def world(self) -> dict:
        sc = self.scenario
        name = sc.name if sc is not None else self.run_dir.name
        return frames.world_message("replay", name, sc.world if sc else None, sc.chart if sc else None,
                                    sc.area if sc else None, controls=list(self.controls),
                                    replay={"t0": self.t0, "t1": self.t1, "run": str(self.run_dir)})

    def apply(self, cmd: dict) -> dict:
        if cmd["cmd"] == "seek":
            self._seek(min(max(float(cmd["t"]), self.t0), self.t1))
            return {"t": self.t}
        return super().apply(cmd)

    def _seek(self, t: float) -> None:
        self.t = t
        self._ev_next = int(np.searchsorted([e["t"] for e in self.events], t, side="right"))
        past = self.events[: self._ev_next]
        self.status = frames.EventStatus()
        for e in past:
            self.status.on_event(e)
        self.hub.reset_events(past)
        history = {}
        for ident, tr in self.tracks.items():
            sel = (tr["t"] <= t) & (tr["t"] >= t - frames.TRAIL_DT_S * frames.TRAIL_POINTS)
            idx = np.flatnonzero(sel)[:: max(1, int(round(frames.TRAIL_DT_S / self._interval)))]
            if len(idx) and t - tr["t"][-1] <= 2 * self._interval:
                history[ident] = [[round(float(tr[k][i]), 1) for k in ("x", "y", "z")] for i in idx]
        self.trails.reset(history)
        self.trails._next = t + frames.TRAIL_DT_S
        self._last_trails = -math.inf

    def advance(self, sim_seconds: float, deadline: float) -> None:
        self.t = min(self.t + sim_seconds, self.t1)
        while self._ev_next < len(self.events) and self.events[self._ev_next]["t"] <= self.t:
            e = self.events[self._ev_next]
            self.status.on_event(e)
            self.hub.event(e)
            self._ev_next += 1
        if self.finished:
            self.paused = True

    def rows_at(self, t: float) -> list[dict]:
        """Entities interpolated to time t (absent before their first row and after their last)."""
        rows = []
        for ident, tr in self.tracks.items():
            ts = tr["t"]
            if t < ts[0] - 1e-9 or t > ts[-1] + 1.5 * self._interval:
                continue
            vals = {k: float(np.interp(t, ts, tr[k])) for k in ("x", "y", "z", "speed")}
            k = int(np.clip(np.searchsorted(ts, t) - 1, 0, len(ts) - 1))
            k1 = min(k + 1, len(ts) - 1)
            h0, h1 = tr["heading"][k], tr["heading"][k1]
            w = 0.0 if k1 == k or ts[k1] == ts[k] else float(np.clip((t - ts[k]) / (ts[k1] - ts[k]), 0, 1))
            heading = (h0 + w * (((h1 - h0) + 180.0) % 360.0 - 180.0)) % 360.0
            cls = tr["class"]
            default = frames.surface_status(vals["speed"]) if cls in frames.SHIP_CLASSES else "airborne"
            rows.append(frames.entity_row(ident, cls, vals["x"], vals["y"], vals["z"], heading, vals["speed"],
                                          self.status.get(ident, default)))
        return rows

    def frame(self, trails: bool = False) -> dict:
        rows = self.rows_at(self.t)
        self.trails.update(self.t, rows)
        out = {**self._frame_head(), "entities": rows, "cpa": frames.cpa_from_rows(rows),
               "t0": self.t0, "t1": self.t1}
        if trails:
            out["trails"] = self.trails.as_dict()
        return out


# --------------------------------------------------------------------------------------------- DIS
class DisSource(Source):
    """Entities heard on a DIS exercise, dead-reckoned to the wall clock; pause freezes the picture."""

    mode = "dis"
    controls = ("pause",)

    def __init__(self, receiver, hub: Hub | None = None, frame_hz: float = FRAME_HZ, scenario=None,
                 label: str = "DIS"):
        super().__init__(hub, 1.0, frame_hz)
        self.receiver = receiver
        self.scenario = scenario
        self.label = label
        self.status = frames.EventStatus()
        self.trails = frames.Trails()
        self._t0 = time.perf_counter()
        self._rows: list[dict] = []

    def describe(self) -> str:
        return f"the DIS exercise ({self.label})"

    @property
    def sim_time(self) -> float:
        return time.perf_counter() - self._t0

    def world(self) -> dict:
        sc = self.scenario
        return frames.world_message("dis", self.label, sc.world if sc else "open", sc.chart if sc else None,
                                    sc.area if sc else None, controls=list(self.controls))

    def advance(self, sim_seconds: float, deadline: float) -> None:
        from ..dis.pdus import Fire

        t = self.sim_time
        self.receiver.poll(t)
        for te, pdu in self.receiver.events():
            fire = isinstance(pdu, Fire)
            who = pdu.firing_id if fire else getattr(pdu, "firing_id", pdu.munition_id)
            self.hub.event({"t": round(te, 2), "entity": f"DIS-{who}", "kind": "launch" if fire else "impact",
                            "target": f"DIS-{pdu.target_id}", "source": "dis"})
        self._rows = frames.remote_rows(self.receiver.snapshot(t))

    def frame(self, trails: bool = False) -> dict:
        t = self.sim_time
        self.trails.update(t, self._rows)
        out = {**self._frame_head(), "entities": self._rows, "cpa": frames.cpa_from_rows(self._rows),
               "dis": dict(self.receiver.counts)}
        if trails:
            out["trails"] = self.trails.as_dict()
        return out

    def close(self) -> None:
        self.receiver.close()
