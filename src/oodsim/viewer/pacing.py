"""The pacing loop every viewer source shares: pause and rate, the command inbox, frame publishing.

A Source owns its thread; browsers talk to it only through `submit(cmd)` (a validated command,
answered through a Future) and read it only through the Hub.  The thread paces itself against the
wall clock and never blocks on a client; a fault of a part is logged in `faults` and shown.
"""

from __future__ import annotations

import abc
import concurrent.futures
import math
import queue
import threading
import time

from ..errors import UserError
from ..sim.faults import FaultLog
from .hub import Hub

FRAME_HZ = 20.0  # state frames per wall second (the issue asks for >= 10)
STEP_BUDGET_S = 0.04  # wall time the loop may spend stepping before it publishes again
TRAILS_EVERY_S = 1.0  # wall seconds between frames that carry the full trails


class Source(abc.ABC):
    """Base: pacing loop, pause/rate, command inbox, frame publishing."""

    mode = "base"
    controls: tuple = ("pause", "rate")

    def __init__(self, hub: Hub | None = None, rate: float = 1.0, frame_hz: float = FRAME_HZ):
        self.hub = hub or Hub()
        self.rate = float(rate)
        self.paused = False
        self.frame_hz = float(frame_hz)
        self.error: str | None = None  # why the picture stopped (an error in the core step)
        self.faults = FaultLog(on_fault=self._fault_event)
        self.rejected = 0  # malformed browser messages answered with an error and dropped
        self.achieved_rate = 0.0
        self._inbox: queue.Queue = queue.Queue()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name=f"oodsim-{self.mode}", daemon=True)
        self._last_trails = -math.inf

    # -- life cycle -----------------------------------------------------------------------------
    def start(self) -> "Source":
        self.hub.world = self.world()
        self.hub.publish(self.frame(trails=True))
        self._thread.start()
        return self

    def stop(self, timeout: float = 5.0) -> None:
        self._stop.set()
        if self._thread.is_alive() and threading.current_thread() is not self._thread:
            self._thread.join(timeout)
        self.close()

    def close(self) -> None:
        """Release sockets and files (after the thread has stopped)."""

    def _fault_event(self, entry: dict) -> None:
        """A new fault, in the event feed of every browser."""
        t = entry["t"] if entry["t"] is not None else round(self.sim_time, 3)
        self.hub.event({"t": t, "entity": entry["part"], "kind": "fault", "error": entry["error"], "off": entry["off"]})

    def stop_run(self, exc: Exception) -> None:
        """An error in the core step: the picture stops here, saying why."""
        self.faults.record("simulation step", exc, self.sim_time, off=True)
        self.error = f"{exc.__class__.__name__}: {exc}"

    @property
    def running(self) -> bool:
        return self._thread.is_alive()

    # -- commands (called from the server's event loop) -------------------------------------------
    def submit(self, cmd: dict) -> concurrent.futures.Future:
        """Queue a validated command for the source's thread; the Future gets its reply or UserError."""
        fut: concurrent.futures.Future = concurrent.futures.Future()
        if not self.running:
            fut.set_exception(UserError("the simulation is not running"))
        else:
            self._inbox.put((cmd, fut))
        return fut

    def _drain(self) -> None:
        while True:
            try:
                cmd, fut = self._inbox.get_nowait()
            except queue.Empty:
                return
            try:
                fut.set_result(self.apply(cmd))
            except UserError as exc:
                fut.set_exception(exc)
            except Exception as exc:  # a bug must not kill the loop: a fault, and the browser hears about it
                self.faults.record(f"command {cmd['cmd']}", exc, self.sim_time)
                fut.set_exception(UserError(f"{cmd['cmd']}: internal error ({exc.__class__.__name__})"))

    def apply(self, cmd: dict) -> dict:
        """Carry out one command in the source's thread; returns the acknowledgement fields."""
        name = cmd["cmd"]
        if name not in self.controls:
            raise UserError(f"{name}: not available when viewing {self.describe()}")
        if name == "pause":
            self.paused = bool(cmd.get("paused", not self.paused))
            return {"paused": self.paused}
        if name == "rate":
            self.rate = float(cmd["rate"])
            return {"rate": self.rate}
        raise UserError(f"{name}: not available when viewing {self.describe()}")

    def describe(self) -> str:
        return self.mode

    # -- the loop -------------------------------------------------------------------------------
    def _loop(self) -> None:
        period = 1.0 / self.frame_hz
        last = time.perf_counter()
        next_frame = last
        window_t, window_sim = last, self.sim_time
        while not self._stop.is_set():
            self._drain()
            now = time.perf_counter()
            wall_dt, last = min(now - last, 1.0), now
            if not self.paused and self.error is None:
                try:
                    self.advance(wall_dt * self.rate, now + STEP_BUDGET_S)
                except Exception as exc:  # the observers are guarded: this is the core step's own
                    self.stop_run(exc)
            now = time.perf_counter()
            if now - window_t >= 1.0:
                self.achieved_rate = (self.sim_time - window_sim) / (now - window_t)
                window_t, window_sim = now, self.sim_time
            if now >= next_frame:
                want_trails = now - self._last_trails >= TRAILS_EVERY_S
                if want_trails:
                    self._last_trails = now
                try:
                    self.hub.publish(self.frame(trails=want_trails))
                except Exception as exc:  # a frame that cannot be built is skipped; stepping goes on
                    self.faults.record("frame builder", exc, self.sim_time)
                next_frame = max(next_frame + period, now)
            self._stop.wait(max(0.0, min(next_frame - time.perf_counter(), period / 2)))

    def _frame_head(self) -> dict:
        return {"type": "frame", "mode": self.mode, "t": round(self.sim_time, 2), "rate": self.rate,
                "achieved_rate": round(self.achieved_rate, 2), "paused": self.paused,
                "finished": self.finished, "error": self.error, "faults": self.faults.entries(),
                "rejected": self.rejected, "clients": self.hub.clients}

    # -- for subclasses -------------------------------------------------------------------------
    sim_time = 0.0
    finished = False

    @abc.abstractmethod
    def advance(self, sim_seconds: float, deadline: float) -> None:
        """Move the picture on by `sim_seconds`, giving up at the wall-clock `deadline`."""

    @abc.abstractmethod
    def frame(self, trails: bool = False) -> dict:
        """The current state frame (entities, events, contacts) as a JSON-ready dict."""

    @abc.abstractmethod
    def world(self) -> dict:
        """The static picture: chart or box, entity classes."""
