"""Vectorised sensing over N ships: contacts, shore hazards, zones and beacons, hull overlaps."""

from .contacts import ContactTable, contacts
from .hulls import hull_aground, hull_outline, hull_overlaps
from .shore import ShoreTable, crosses_shore, shore_ahead
from .zones import ZoneTable, zone_info

__all__ = ["ContactTable", "contacts", "hull_aground", "hull_outline", "hull_overlaps", "ShoreTable",
           "crosses_shore", "shore_ahead", "ZoneTable", "zone_info"]
