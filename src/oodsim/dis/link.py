"""One object for the run loop: publish our entities and hear the others' with one site/application."""

from __future__ import annotations

from typing import Sequence

from .. import geo
from . import net
from .publisher import Publisher
from .receiver import Receiver, RemoteTracks


class DisLink:
    """A Publisher and a Receiver sharing address, port, exercise, site and application.

    Each step: ``remote = link.step(t, ids, classes, x, y, z, heading, speed, ...)`` publishes our
    state (send policy applied), drains the socket and returns the remote entities at time t.
    ``bundle_bytes`` > 0 packs each step's Entity State PDUs into datagrams of up to that many bytes
    (PDU bundling; the receiver splits them); 0 sends one PDU per datagram.
    """

    def __init__(self, frame: geo.Frame, *, address: str = net.DEFAULT_ADDRESS, port: int = net.DEFAULT_PORT,
                 exercise: int = 1, site: int = 1, application: int | None = None,
                 timeouts: dict[str, float] | None = None, loss: float = 0.0, seed: int | None = None,
                 bundle_bytes: int = 0):
        self.application = int(application) if application is not None else net.default_application()
        self.receiver = Receiver(frame, address=address, port=port, exercise=exercise, site=site,
                                 application=self.application, timeouts=timeouts)
        self.publisher = Publisher(frame, address=address, port=port, exercise=exercise, site=site,
                                   application=self.application, loss=loss, seed=seed,
                                   resolve_remote=self.receiver.entity_id_of, bundle_bytes=bundle_bytes)

    def step(self, t: float, ids: Sequence[str], classes: Sequence[str], x, y, z, heading, speed,
             **kw) -> RemoteTracks:
        """Publish this step (see :meth:`Publisher.step` for units), then poll; remote tracks at t."""
        self.publisher.step(t, ids, classes, x, y, z, heading, speed, **kw)
        self.receiver.poll(t)
        return self.receiver.snapshot(t)

    def fire(self, t, shooter, munition, target=None, **kw):
        return self.publisher.fire(t, shooter, munition, target, **kw)

    def detonate(self, t, munition, target=None, **kw):
        return self.publisher.detonate(t, munition, target, **kw)

    def summary(self) -> dict:
        """Counters for summary.json: what we sent, what we heard, what we dropped and why."""
        return {"sent": dict(self.publisher.stats), "received": dict(self.receiver.counts),
                "drops": self.receiver.drops, "site": self.publisher.site, "application": self.application}

    def close(self, t: float | None = None) -> None:
        self.publisher.close(t)
        self.receiver.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
