"""DIS 7 enumerations we use (SISO-REF-010, UIDs in brackets) and our class -> entity type table
(from the class files' [dis] sections)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import NamedTuple

from ..shipclass import ClassNames, ClassTable, registry

PROTOCOL_VERSION = 7  # [UID 3] IEEE 1278.1-2012
HEADER_SIZE = 12  # bytes, PDU Header record (6.2.66)
MAX_PDU_SIZE = 8192  # bytes, largest PDU 1278.1 allows (5.3.1 "MAX_PDU_SIZE")

# [UID 4] PDU type and [UID 5] protocol family
PDU_ENTITY_STATE, PDU_FIRE, PDU_DETONATION = 1, 2, 3
FAMILY = {PDU_ENTITY_STATE: 1, PDU_FIRE: 2, PDU_DETONATION: 2}  # 1 entity information, 2 warfare
PDU_SIZE = {PDU_ENTITY_STATE: 144, PDU_FIRE: 96, PDU_DETONATION: 104}  # without variable parameters

# [UID 6] force id
FORCE_OTHER, FORCE_FRIENDLY, FORCE_OPPOSING, FORCE_NEUTRAL = 0, 1, 2, 3

# [UID 44] dead-reckoning algorithm
DRM_STATIC, DRM_FPW, DRM_RPW, DRM_RVW, DRM_FVW = 1, 2, 3, 4, 5

# [UID 45] entity marking character set
CHARSET_ASCII = 1

# General appearance, bit 23 "State": 0 active, 1 deactivated (SISO-REF-010 4.3, all platform kinds)
APPEARANCE_DEACTIVATED = 1 << 23

# [UID 60] warhead, [UID 61] fuse, [UID 62] detonation result
WARHEAD_HE = 1000  # High Explosive (HE)
FUSE_PROXIMITY = 3000  # Proximity
DET_ENTITY_IMPACT, DET_ENTITY_PROXIMATE, DET_NONE = 1, 2, 6  # 6 = None or No Detonation (Dud)

EVENT_KINDS = {DET_ENTITY_IMPACT: "impact", DET_ENTITY_PROXIMATE: "proximate", DET_NONE: "miss"}


class EntityType(NamedTuple):
    """Entity Type record (6.2.30): kind.domain.country.category.subcategory.specific.extra."""

    kind: int
    domain: int
    country: int
    category: int
    subcategory: int = 0
    specific: int = 0
    extra: int = 0

    def __str__(self):
        return ".".join(str(v) for v in self)


class ClassInfo(NamedTuple):
    """How one of our classes appears on DIS."""

    entity_type: EntityType
    force: int
    drm: int


def _info(c) -> ClassInfo:
    return ClassInfo(EntityType(*c.entity_type), c.force, c.dead_reckoning)


# Our classes -> DIS, from each class file's [dis] section (SISO-REF-010 entity types; 225 = USA,
# 222 = Russia), read afresh at every use so a class added on OODSIM_CLASS_PATH is there too.
CLASSES: Mapping[str, ClassInfo] = ClassTable(ClassNames(), _info, ship=False)

UNKNOWN_CLASS = "UNKNOWN"


def class_info(cls: str) -> ClassInfo:
    """DIS appearance of our class name; KeyError names the known classes."""
    try:
        return CLASSES[cls]
    except KeyError:
        raise KeyError(f"no DIS entity type for class {cls!r}; known: {', '.join(CLASSES)}") from None


def _guesses() -> list:
    """(kind, domain or -1, category lo, hi, class) of every class's stands_in_for, narrowest range first."""
    rules = [(*r, name) for name, c in registry().items() for r in c.stands_in_for]
    return sorted(rules, key=lambda r: (r[3] - r[2], r[1] < 0))


def guess_class(et: EntityType | tuple) -> str:
    """Our class name for a remote entity type: exact match first, then the classes' stands_in_for ranges."""
    et = EntityType(*et)
    for name, info in CLASSES.items():
        if info.entity_type[:5] == et[:5]:
            return name
    for kind, domain, lo, hi, name in _guesses():
        if et.kind == kind and domain in (-1, et.domain) and lo <= et.category <= hi:
            return name
    return UNKNOWN_CLASS
