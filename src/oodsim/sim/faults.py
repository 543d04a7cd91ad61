"""Faults of a live run's parts (an observer, the DIS link, a browser, the plot, the recorder), contained.

A fault is written with its traceback to RUN_DIR/faults.log (to stderr when there is no run folder or it
cannot be written, e.g. a full disk), kept for the viewer and summary.json, and never raised on: the
simulation keeps stepping.  `Guarded` wraps an observer so its first exception is such a fault and the
observer is switched off (a half-written file or a closed socket is in no state to be called again).
"""

from __future__ import annotations

import sys
import threading
import traceback
from pathlib import Path

MAX_KINDS = 50  # distinct faults kept; repeats are counted, more kinds only counted


class FaultLog:
    """The faults of one run: `record(part, exc)` logs a new one (repeats only counted); `entries()` lists them."""

    def __init__(self, run_dir: Path | None = None, stream=None, on_fault=None):
        self.run_dir = Path(run_dir) if run_dir is not None else None
        self.stream = stream
        self.on_fault = on_fault  # called with each new entry (e.g. to put it in the viewer's event feed)
        self._lock = threading.Lock()  # the simulation thread and the server's event loop both record
        self._by_key: dict = {}
        self.more = 0  # faults beyond MAX_KINDS kinds

    @property
    def path(self) -> Path | None:
        return self.run_dir / "faults.log" if self.run_dir is not None else None

    def record(self, part: str, exc: BaseException, t: float | None = None, off: bool = False) -> dict | None:
        """Log one fault of `part` at sim time t (off: the part is switched off); the entry, or None if only counted."""
        error = f"{exc.__class__.__name__}: {exc}"[:300]
        with self._lock:
            entry = self._by_key.get((part, error))
            if entry is not None:
                entry["count"] += 1
                return entry
            if len(self._by_key) >= MAX_KINDS:
                self.more += 1
                return None
            entry = {"t": None if t is None else round(float(t), 3), "part": part, "error": error, "count": 1,
                     "off": bool(off)}
            self._by_key[(part, error)] = entry
        self._write(entry, "".join(traceback.format_exception(type(exc), exc, exc.__traceback__)))
        if self.on_fault is not None:
            self.on_fault(dict(entry))
        return entry

    def entries(self) -> list[dict]:
        with self._lock:
            return [dict(e) for e in self._by_key.values()]

    def _write(self, entry: dict, text: str) -> None:
        when = "" if entry["t"] is None else f"t = {entry['t']:g} s, "
        what = f"{when}{entry['part']}{' (switched off)' if entry['off'] else ''}: {entry['error']}"
        stream = self.stream or sys.stderr
        if self.path is not None:
            try:
                with open(self.path, "a", encoding="utf-8") as f:
                    f.write(f"--- {what}\n{text}\n")
                print(f"oodsim: fault, {what} (traceback in {self.path})", file=stream, flush=True)
                return
            except OSError as exc:
                what += f" (could not write {self.path}: {exc.strerror or exc})"
        print(f"oodsim: fault, {what}\n{text}", file=stream, end="", flush=True)


class Guarded:
    """An observer whose first exception is a fault of `part`: logged, then the observer is off."""

    def __init__(self, observer, part: str, faults: FaultLog):
        self.observer, self.part, self.faults = observer, part, faults
        self.off = False

    def _fault(self, sim, exc: Exception) -> None:
        self.off = True
        self.faults.record(self.part, exc, getattr(sim, "t", None), off=True)

    def on_event(self, sim, record: dict) -> None:
        if not self.off:
            try:
                self.observer.on_event(sim, record)
            except Exception as exc:
                self._fault(sim, exc)

    def on_step(self, sim) -> None:
        if not self.off:
            try:
                self.observer.on_step(sim)
            except Exception as exc:
                self._fault(sim, exc)

    def close(self, sim):
        """The observer's close(sim) result (None if it has none or it fails: that is a fault too)."""
        close = getattr(self.observer, "close", None)
        if not callable(close):
            return None
        try:
            return close(sim)
        except Exception as exc:
            self.faults.record(self.part, exc, getattr(sim, "t", None))
            return None
