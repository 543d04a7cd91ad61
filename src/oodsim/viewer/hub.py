"""Fan-out from the simulation thread to browsers without ever waiting on one.

Each client has a one-slot mailbox for state (newest wins: a slow browser skips frames) and reads the
event log by sequence number, so it misses no event of the last KEEP_EVENTS however slow it is.
The producer only takes a lock for a dict swap and wakes clients with `call_soon_threadsafe`.
"""

from __future__ import annotations

import asyncio
import itertools
import threading
from collections import deque

KEEP_EVENTS = 1000  # events kept for late or slow clients
MAX_EVENTS_PER_FRAME = 300


class Client:
    """One browser connection: its event loop, a wake-up flag and how far it has read."""

    _ids = itertools.count(1)

    def __init__(self, loop: asyncio.AbstractEventLoop):
        self.id = next(self._ids)
        self.loop = loop
        self.wake = asyncio.Event()
        self.seq = 0  # last event sequence number sent
        self.epoch = -1  # event-log epoch this client has seen (a replay seek starts a new one)
        self.version = 0  # last frame version sent
        self.frames_sent = 0

    def notify(self) -> None:
        try:
            self.loop.call_soon_threadsafe(self.wake.set)
        except RuntimeError:  # the client's loop is closed: it is going away
            pass


class Hub:
    """Latest frame + bounded event log, shared by every connected client."""

    def __init__(self, keep_events: int = KEEP_EVENTS):
        self._lock = threading.Lock()
        self._frame: dict | None = None
        self._version = 0
        self._events: deque = deque(maxlen=keep_events)
        self._seq = 0
        self._epoch = 0
        self._clients: set[Client] = set()
        self.world: dict = {}

    # -- producer side (simulation thread) ------------------------------------------------------
    def event(self, record: dict) -> None:
        with self._lock:
            self._seq += 1
            self._events.append((self._seq, record))

    def reset_events(self, records=()) -> None:
        """Start a new event log (a replay jumped in time): clients get it whole with `events_reset`."""
        with self._lock:
            self._events.clear()
            self._epoch += 1
            for rec in list(records)[-self._events.maxlen:]:
                self._seq += 1
                self._events.append((self._seq, rec))

    def publish(self, frame: dict) -> None:
        with self._lock:
            self._frame = frame
            self._version += 1
            clients = list(self._clients)
        for c in clients:
            c.notify()

    @property
    def frame(self) -> dict | None:
        return self._frame

    @property
    def clients(self) -> int:
        return len(self._clients)

    # -- consumer side (server event loop) ------------------------------------------------------
    def register(self, loop) -> Client:
        c = Client(loop)
        with self._lock:
            self._clients.add(c)
        if self._frame is not None:
            c.notify()
        return c

    def unregister(self, c: Client) -> None:
        with self._lock:
            self._clients.discard(c)

    def take(self, c: Client) -> dict | None:
        """What client c has not seen: the newest frame with the events after its last one."""
        with self._lock:
            no_new_events = not self._events or self._events[-1][0] <= c.seq
            if self._frame is None or (self._version == c.version and no_new_events and c.epoch == self._epoch):
                return None
            reset = c.epoch != self._epoch
            first = 0 if reset else c.seq
            new = [rec for seq, rec in self._events if seq > first][-MAX_EVENTS_PER_FRAME:]
            c.seq = self._events[-1][0] if self._events else self._seq
            c.epoch, c.version = self._epoch, self._version
            frame = self._frame
        msg = dict(frame, events=new)
        if reset:
            msg["events_reset"] = True
        c.frames_sent += 1
        return msg
