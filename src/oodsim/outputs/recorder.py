"""Run outputs, streamed as the run goes so an interrupted run stays readable.

tracks.csv  one row per entity per track interval (t, id, class, x, y, z, heading, speed, ...)
events.jsonl one JSON object a line: t, entity, kind (+ order fields, incidents ...)
summary.json written last, atomically (a run interrupted part-way says so: "complete": false)
"""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path

import numpy as np

TRACK_COLUMNS = ("t", "id", "class", "x", "y", "z", "heading", "speed", "rudder", "rpm", "turn_rate",
                 "roll", "pitch", "source")


def _clean(value):
    """JSON-safe numbers: numpy scalars to Python, NaN/inf to null."""
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return v if np.isfinite(v) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    return value


class RunRecorder:
    """Owns the files of one run folder."""

    def __init__(self, out_dir: Path, flush_every: int = 200):
        self.dir = Path(out_dir)
        self.dir.mkdir(parents=True, exist_ok=True)
        for stale in ("summary.json", "tracks.png"):
            (self.dir / stale).unlink(missing_ok=True)
        self._tracks_f = open(self.dir / "tracks.csv", "w", newline="", encoding="utf-8")
        self._tracks = csv.writer(self._tracks_f)
        self._tracks.writerow(TRACK_COLUMNS)
        self._events_f = open(self.dir / "events.jsonl", "w", encoding="utf-8")
        self._rows = 0
        self._flush_every = flush_every

    def track_rows(self, t: float, ids, classes, cols: dict, source) -> None:
        """One row per entity; `cols` maps column name -> array (missing columns are blank)."""
        n = len(ids)
        fmt = {"x": "{:.1f}", "y": "{:.1f}", "z": "{:.1f}", "heading": "{:.2f}", "speed": "{:.2f}",
               "rudder": "{:.2f}", "rpm": "{:.1f}", "turn_rate": "{:.3f}", "roll": "{:.2f}", "pitch": "{:.2f}"}
        formatted = {k: [fmt[k].format(v) for v in np.asarray(cols[k], dtype=float)] if k in cols else [""] * n
                     for k in fmt}
        tt = f"{t:.2f}"
        for i in range(n):
            self._tracks.writerow((tt, ids[i], classes[i], *(formatted[k][i] for k in fmt),
                                   source[i] if not isinstance(source, str) else source))
        self._rows += n
        if self._rows >= self._flush_every:
            self._tracks_f.flush()
            self._rows = 0

    def event(self, record: dict) -> None:
        self._events_f.write(json.dumps(_clean(record)) + "\n")
        self._events_f.flush()

    def close(self) -> None:
        """Flush, fsync and close both files; every file is closed even when one cannot be written
        (a full disk), then the first such error is raised."""
        first = None
        for f in (self._tracks_f, self._events_f):
            if f.closed:
                continue
            try:
                f.flush()
                os.fsync(f.fileno())
            except OSError as exc:
                first = first or exc
            try:
                f.close()
            except OSError as exc:  # the buffer could not be written: the file is closed all the same
                first = first or exc
        if first is not None:
            raise first

    def write_summary(self, summary: dict) -> Path:
        path = self.dir / "summary.json"
        tmp = path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(_clean(summary), indent=2) + "\n", encoding="utf-8")
        os.replace(tmp, path)
        return path


def read_events(run_dir: Path) -> list[dict]:
    """Events of a run folder (a truncated last line from a killed run is skipped)."""
    out = []
    with open(Path(run_dir) / "events.jsonl", encoding="utf-8") as f:
        for line in f:
            try:
                out.append(json.loads(line))
            except json.JSONDecodeError:
                continue
    return out
