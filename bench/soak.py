#!/usr/bin/env python3
"""Memory soak: N OOD ships of open-water traffic for H simulated hours, peak RSS sampled every
simulated hour (memory must stay flat: fact tables are updated in place, history is streamed).

    .venv/bin/python bench/soak.py --ships 50 --hours 24
Prints one JSON object: rss_mb per hour, its growth from hour 1 to the end, wall seconds.
"""

from __future__ import annotations

import argparse
import json
import time

from oodsim.benchmark.resources import peak_rss_mb
from oodsim.benchmark.traffic import traffic_scenario
from oodsim.sim.simulation import SimOptions, Simulation


def current_rss_mb() -> float:
    """Resident set size now (Linux /proc/self/statm, pages)."""
    import os

    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ships", type=int, default=50)
    ap.add_argument("--hours", type=float, default=24.0)
    ap.add_argument("--physics-hz", type=float, default=10.0)
    a = ap.parse_args()
    sim = Simulation(traffic_scenario(a.ships, duration=a.hours * 3600), SimOptions(physics_hz=a.physics_hz))
    rss = []
    start = time.perf_counter()
    for _ in range(int(a.hours)):
        sim.run(3600.0)
        rss.append(round(current_rss_mb(), 1))
    print(json.dumps({"ships": a.ships, "hours": a.hours, "rss_mb_by_hour": rss,
                      "growth_after_hour_1_mb": round(rss[-1] - rss[0], 1) if rss else None,
                      "peak_rss_mb": round(peak_rss_mb(), 1), "orders": sim.stats.orders,
                      "collisions": sim.stats.collisions, "wall_seconds": round(time.perf_counter() - start, 1)}))


if __name__ == "__main__":
    main()
