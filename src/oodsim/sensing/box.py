"""Box world: which of the eight edge boxes of an operating area each position is in (vectorised)."""

from __future__ import annotations

import numpy as np

CELLS = ("NW", "N", "NE", "E", "SE", "S", "SW", "W")  # numbered 1-8 clockwise from the north-west


def box_cells(x, y, area, margin) -> np.ndarray:
    """Edge box name per position ("none" inside, clear of the edges); outside the area counts as
    the nearest edge.  `area` = (xmin, ymin, xmax, ymax) yd; `margin` yd (scalar or per position),
    at most a third of the area's smaller side."""
    x0, y0, x1, y1 = area
    m = np.minimum(np.asarray(margin, dtype=float), min(x1 - x0, y1 - y0) / 3.0)
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    ns = np.where(y > y1 - m, "N", np.where(y < y0 + m, "S", ""))
    ew = np.where(x > x1 - m, "E", np.where(x < x0 + m, "W", ""))
    cell = np.char.add(ns.astype("U1"), ew.astype("U1"))
    return np.where(cell == "", "none", cell).astype(object)


def grown(area, by: float) -> tuple:
    """The area grown by `by` yd on every side."""
    x0, y0, x1, y1 = area
    return (x0 - by, y0 - by, x1 + by, y1 + by)
