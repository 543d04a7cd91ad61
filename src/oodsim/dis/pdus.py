"""Plain records for the three PDUs oodsim speaks (IEEE 1278.1-2012 7.2.2, 7.3.2, 7.3.3).

These are what the rest of oodsim handles; only :mod:`oodsim.dis.codec` turns them into bytes.
Vectors are 3-tuples of floats in ECEF metres (m/s, m/s^2, rad/s in body axes for angular velocity).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

from .enums import CHARSET_ASCII, FORCE_OTHER, EntityType

Vec3 = tuple[float, float, float]
ZERO3: Vec3 = (0.0, 0.0, 0.0)
NO_TYPE = EntityType(0, 0, 0, 0)


class EntityId(NamedTuple):
    """Entity Identifier record (6.2.28): simulation address (site, application) + entity number."""

    site: int
    application: int
    entity: int

    def __str__(self):
        return f"{self.site}:{self.application}:{self.entity}"


NO_ENTITY = EntityId(0, 0, 0)  # "no specific entity" (6.2.28)


@dataclass
class Header:
    """PDU Header record (6.2.66) as received."""

    version: int
    exercise: int
    pdu_type: int
    family: int
    timestamp: int
    length: int
    status: int = 0


@dataclass
class EntityState:
    """Entity State PDU (type 1): location, velocity and orientation of one entity."""

    entity_id: EntityId
    entity_type: EntityType
    force: int = FORCE_OTHER
    location: Vec3 = ZERO3  # ECEF m (float64 on the wire)
    velocity: Vec3 = ZERO3  # ECEF m/s (float32)
    orientation: Vec3 = ZERO3  # psi, theta, phi rad (float32)
    appearance: int = 0
    drm: int = 2  # dead-reckoning algorithm [UID 44]
    acceleration: Vec3 = ZERO3  # ECEF m/s^2 (float32)
    angular_velocity: Vec3 = ZERO3  # body rad/s (float32)
    marking: str = ""
    charset: int = CHARSET_ASCII
    capabilities: int = 0
    alt_entity_type: EntityType | None = None  # None = same as entity_type
    exercise: int = 1
    timestamp: int = 0
    header: Header | None = field(default=None, compare=False, repr=False)


@dataclass
class Munition:
    """Munition Descriptor record (6.2.19.2)."""

    munition_type: EntityType
    warhead: int = 0
    fuse: int = 0
    quantity: int = 1
    rate: int = 0


@dataclass
class Fire:
    """Fire PDU (type 2): a munition leaves its launcher."""

    firing_id: EntityId
    target_id: EntityId
    munition_id: EntityId
    event_id: tuple[int, int, int]  # site, application, event number (6.2.33)
    location: Vec3  # ECEF m of the launch point
    descriptor: Munition
    velocity: Vec3 = ZERO3
    range_m: float = 0.0
    fire_mission: int = 0
    exercise: int = 1
    timestamp: int = 0
    header: Header | None = field(default=None, compare=False, repr=False)


@dataclass
class Detonation:
    """Detonation PDU (type 3): a munition detonates or ends its flight."""

    firing_id: EntityId
    target_id: EntityId
    munition_id: EntityId  # "exploding entity"
    event_id: tuple[int, int, int]
    location: Vec3  # ECEF m
    descriptor: Munition
    result: int  # [UID 62]
    velocity: Vec3 = ZERO3
    location_entity: Vec3 = ZERO3  # relative to the target, its body axes, m
    exercise: int = 1
    timestamp: int = 0
    header: Header | None = field(default=None, compare=False, repr=False)


Pdu = EntityState | Fire | Detonation
