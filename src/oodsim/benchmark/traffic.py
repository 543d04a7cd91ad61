"""Open-water traffic for benchmarks: N OOD ships transiting between random goals.

Density: one ship per `area_per_ship_nmi2` square nautical miles (default 16, i.e. ships about 4 nmi
apart — busy coastal traffic; each ship then has ~7 others inside the 6-nmi act range).
"""

from __future__ import annotations

import numpy as np

from .. import units
from ..shipclass import SHIP_CLASSES, ClassTable
from ..world.scenario import EntitySpec, Scenario

CLASS_MIX = SHIP_CLASSES  # every ship class in turn, in listing order
SPEEDS_KTS = ClassTable(SHIP_CLASSES, lambda c: c.traffic_speed_kts)  # [benchmark] traffic_speed_kts
MIN_START_GAP_YD = 1500.0


def traffic_scenario(n: int, seed: int = 1, duration: float = 60.0, area_per_ship_nmi2: float = 16.0) -> Scenario:
    """A square sea of side sqrt(n * area) nmi; starts at least MIN_START_GAP_YD apart, goals across it."""
    rng = np.random.default_rng(seed)
    side = units.nmi_to_yd(np.sqrt(n * area_per_ship_nmi2))
    cell = max(MIN_START_GAP_YD, side / np.ceil(np.sqrt(n)))
    per_row = int(np.ceil(side / cell))
    slots = rng.permutation(per_row * per_row)[:n]
    jitter = (cell - MIN_START_GAP_YD) / 2.0
    x = (slots % per_row + 0.5) * cell + rng.uniform(-jitter, jitter, n) - side / 2
    y = (slots // per_row + 0.5) * cell + rng.uniform(-jitter, jitter, n) - side / 2
    goals = rng.uniform(-side / 2, side / 2, (n, 2))
    heading = units.bearing_to(goals[:, 0] - x, goals[:, 1] - y)
    entities = []
    mix, speeds = tuple(CLASS_MIX), dict(SPEEDS_KTS)
    for i in range(n):
        cls = mix[i % len(mix)]
        entities.append(EntitySpec(id=f"S{i:05d}", cls=cls, x=float(x[i]), y=float(y[i]),
                                   heading=float(heading[i]), speed=speeds[cls], behavior="ood",
                                   goal=(float(goals[i, 0]), float(goals[i, 1]))))
    return Scenario(name=f"traffic-{n}", world="open", duration=duration, seed=seed, entities=entities,
                    source="<traffic>")
