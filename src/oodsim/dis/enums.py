"""DIS 7 enumerations we use (SISO-REF-010, UIDs in brackets) and our class -> entity type table."""

from __future__ import annotations

from typing import NamedTuple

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


# Our classes -> DIS.  Sources: SISO-REF-010 (v29-v37 entity-type tables; 225 = USA, 222 = Russia).
CLASSES: dict[str, ClassInfo] = {
    # Platform/Surface/USA/Guided Missile Cruiser/Ticonderoga class/CG 47 Ticonderoga
    "CG": ClassInfo(EntityType(1, 3, 225, 3, 1, 1), FORCE_FRIENDLY, DRM_RPW),
    # Platform/Surface/USA/Carrier/Nimitz class/CVN 68 Nimitz
    "CV": ClassInfo(EntityType(1, 3, 225, 1, 1, 1), FORCE_FRIENDLY, DRM_RPW),
    # Platform/Surface/USA/Auxiliary/Wichita class (Replenishment Oilers)/AOR 1 Wichita
    "AOR": ClassInfo(EntityType(1, 3, 225, 16, 8, 1), FORCE_FRIENDLY, DRM_RPW),
    # Platform/Air/USA/ASW helicopter/SH-60 Seahawk/SH-60B
    "HELO": ClassInfo(EntityType(1, 2, 225, 22, 3, 1), FORCE_FRIENDLY, DRM_RVW),
    # Munition/Anti-Air/USA/Guided/SM-2 Standard/RIM-66
    "SAM": ClassInfo(EntityType(2, 1, 225, 1, 27, 1), FORCE_FRIENDLY, DRM_RVW),
    # Platform/Air/Russia/Fighter-Air Defense/Su-27 Flanker: the hostile aircraft
    "AIR": ClassInfo(EntityType(1, 2, 222, 1, 3, 0), FORCE_OPPOSING, DRM_RVW),
}

UNKNOWN_CLASS = "UNKNOWN"


def class_info(cls: str) -> ClassInfo:
    """DIS appearance of our class name; KeyError names the known classes."""
    try:
        return CLASSES[cls]
    except KeyError:
        raise KeyError(f"no DIS entity type for class {cls!r}; known: {', '.join(CLASSES)}") from None


def guess_class(et: EntityType | tuple) -> str:
    """Our class name for a remote entity type: exact match first, then by kind/domain/category."""
    et = EntityType(*et)
    for name, info in CLASSES.items():
        if info.entity_type[:5] == et[:5]:
            return name
    if et.kind == 2:
        return "SAM"
    if et.kind == 1 and et.domain == 3:  # surface
        if et.category == 1:
            return "CV"
        if 2 <= et.category <= 7:  # cruisers, destroyers, frigates, corvettes
            return "CG"
        return "AOR"
    if et.kind == 1 and et.domain == 2:  # air: 20-29 are rotary wing
        return "HELO" if 20 <= et.category <= 29 else "AIR"
    return UNKNOWN_CLASS
