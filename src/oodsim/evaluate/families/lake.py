"""Lake families on the Roy's Lake chart.  lake-N: N ships (CG, CV and AOR first, then classes drawn
at random) at seeded random starts in open water, as `lake` places them.  abreast: two ships side by
side (200-600 yd apart, same course and speed) heading for a shore 2,000-5,000 yd ahead, anywhere on
the lake and at any angle to it (the thesis's known failure, `lake-parallel`, randomised)."""

from __future__ import annotations

import numpy as np

from ...sensing.shore import shore_ahead
from ...shipclass import load_class
from ...world.chart import load_chart
from ...world.scenario import SURFACE_CLASSES
from .plan import advance

CHART = "roys_lake"
SPEED_KT = (10.0, 18.0)
SPACING_YD = (200.0, 600.0)
SHORE_AHEAD_YD = (2000.0, 5000.0)  # abreast: both ships (and the point between them) meet the shore this far ahead
MIN_SHORE_YD = 800.0  # ... and start at least this far from any shore
ATTEMPTS = 20000
BATCH = 500
STREAM_LAKE, STREAM_ABREAST = 1803, 1804


def _speed(rng, cls) -> float:
    return round(float(rng.uniform(SPEED_KT[0], min(SPEED_KT[1], load_class(cls).max_speed_kts))), 2)


def lake_ships(n: int, seed: int) -> dict:
    """N ships with classes and speeds drawn from the seed; `random = true` starts (load_scenario places them)."""
    rng = np.random.default_rng([STREAM_LAKE, seed])
    classes = [str(c) for c in rng.permutation(SURFACE_CLASSES)][:n]
    classes += [str(c) for c in rng.choice(SURFACE_CLASSES, max(0, n - len(classes)))]
    ships = [{"id": f"{cls}-{k + 1}", "cls": cls, "random": True, "speed": _speed(rng, cls)}
             for k, cls in enumerate(classes)]
    return {"ships": n, "own": None, "targets": ships}


def open_water(chart, x, y) -> np.ndarray:
    """In water and outside the restricted zones (the channel)."""
    x, y = np.atleast_1d(np.asarray(x, float)), np.atleast_1d(np.asarray(y, float))
    zone = chart.zone_of(x, y)
    restricted = np.array([chart.zone_water.get(z) == "restricted" for z in zone], dtype=bool)
    return chart.is_water(x, y) & ~restricted


def abreast(seed: int) -> dict:
    """Two ships abreast at a seeded spot, heading, spacing, speed and classes, with the shore ahead."""
    rng = np.random.default_rng([STREAM_ABREAST, seed])
    chart = load_chart(CHART)
    xmin, ymin, xmax, ymax = chart.bounds
    classes = [str(c) for c in rng.choice(SURFACE_CLASSES, 2)]
    spacing = round(float(rng.uniform(*SPACING_YD)), 1)
    speed = min(_speed(rng, c) for c in classes)
    for _ in range(ATTEMPTS // BATCH):  # candidates in batches: the chart tests are vectorised
        cx, cy = rng.uniform(xmin, xmax, BATCH), rng.uniform(ymin, ymax, BATCH)
        heading = np.round(rng.uniform(0.0, 360.0, BATCH), 2)
        (sx, sy), (px, py) = advance(cx, cy, heading + 90.0, spacing / 2), advance(cx, cy, heading - 90.0, spacing / 2)
        x, y, h = np.concatenate([sx, cx, px]), np.concatenate([sy, cy, py]), np.tile(heading, 3)
        sh = shore_ahead(x, y, h, chart)
        ok = (open_water(chart, x, y) & (sh.nearest_yd >= MIN_SHORE_YD) & (sh.ahead_range_yd >= SHORE_AHEAD_YD[0])
              & (sh.ahead_range_yd <= SHORE_AHEAD_YD[1])).reshape(3, BATCH).all(axis=0)
        if ok.any():
            k = int(np.argmax(ok))
            heading = float(heading[k])
            x, y, ahead = x.reshape(3, BATCH)[:, k], y.reshape(3, BATCH)[:, k], sh.ahead_range_yd.reshape(3, BATCH)[:, k]
            break
    else:
        raise RuntimeError(f"abreast: no start for seed {seed}")
    ships = [{"id": f"{cls}-{k + 1}", "cls": cls, "x": round(x[2 * k], 1), "y": round(y[2 * k], 1),
              "heading": heading, "speed": speed, "shore_ahead_yd": round(float(ahead[2 * k]), 1)}
             for k, cls in enumerate(classes)]
    return {"spacing_yd": spacing, "heading": heading, "speed": speed, "starboard_ship": ships[0]["id"],
            "shore_ahead_yd": round(float(ahead[1]), 1), "own": None, "targets": ships}
