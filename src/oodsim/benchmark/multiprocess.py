"""A fleet split over several processes that share one DIS exercise on loopback.

Each worker owns every P-th ship of the same traffic, publishes them as Entity State PDUs and sees the
others' ships as DIS contacts; all are paced against the wall clock (real time), so the question is
whether each keeps up.  The link runs once per decision cycle (DisObserver's default) and bundles each
cycle's Entity State PDUs into datagrams of up to BUNDLE_BYTES, so a heartbeat of thousands of ships
is a few hundred datagrams, not thousands, in each receiver's socket buffer.
"""

from __future__ import annotations

import multiprocessing as mp
import random
import time

BUNDLE_BYTES = 1440  # 10 Entity State PDUs per datagram


def udp_receive_drops() -> int | None:
    """Datagrams this host's kernel dropped for full socket receive buffers so far (Udp RcvbufErrors)."""
    try:
        with open("/proc/net/snmp") as f:
            rows = [line.split() for line in f if line.startswith("Udp:")]
        return int(rows[1][rows[0].index("RcvbufErrors")])
    except (OSError, ValueError, IndexError):
        return None


class _RemoteCount:
    """Observer: the most remote entities heard at once (the other processes' ships)."""

    def __init__(self):
        self.most = 0

    def on_step(self, sim) -> None:
        if sim.remote is not None:
            self.most = max(self.most, len(sim.remote))

    def on_event(self, sim, record) -> None:
        pass


def _worker(k: int, parts: int, ships: int, duration: float, physics_hz: float, decision_hz: float,
            seed: int, port: int, out, ready) -> None:
    from ..dis.link import DisLink
    from ..dis.observer import DisObserver
    from ..geo import Frame
    from ..shipclass import SHIP_CLASSES
    from ..sim.simulation import SimOptions, Simulation
    from ..world.scenario import OPEN_WATER_ORIGIN
    from .resources import peak_rss_mb
    from .traffic import traffic_scenario

    scenario = traffic_scenario(ships, seed=seed, duration=duration)
    scenario.entities = scenario.entities[k::parts]
    sim = Simulation(scenario, SimOptions(physics_hz=physics_hz, decision_hz=decision_hz))
    link = DisLink(Frame(*OPEN_WATER_ORIGIN), port=port, application=2000 + k,
                   timeouts={c: 30.0 for c in SHIP_CLASSES}, bundle_bytes=BUNDLE_BYTES)
    sim.observers.append(DisObserver(link))
    heard = _RemoteCount()
    sim.observers.append(heard)
    ready.wait()  # every worker has built its fleet: start the exercise together
    start, cpu0 = time.perf_counter(), time.process_time()
    sim.run(duration, realtime_rate=1.0)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu0
    link.close(sim.t)
    out.put({"worker": k, "ships": len(scenario.entities), "sim_seconds": sim.t, "wall_seconds": wall,
             "cpu_seconds": round(cpu, 3),  # < wall_seconds: the worker had time to spare (it waits for the clock)
             "decisions": len(scenario.entities) * sim.stats.decision_cycles, "remote_seen": heard.most,
             "collisions": sim.stats.collisions, "peak_rss_mb": round(peak_rss_mb(), 1),
             "dis": link.summary()})


def run_split(ships: int, parts: int, duration: float, physics_hz: float, decision_hz: float, seed: int,
              port: int = 0) -> dict:
    """Run the split fleet; the JSON fields of `oodsim bench` plus per-worker details."""
    port = port or random.randint(41000, 60000)
    ctx = mp.get_context("spawn")
    out = ctx.Queue()
    ready = ctx.Barrier(parts)
    procs = [ctx.Process(target=_worker, args=(k, parts, ships, duration, physics_hz, decision_hz, seed, port, out,
                                               ready))
             for k in range(parts)]
    drops0 = udp_receive_drops()
    for p in procs:
        p.start()
    results = [out.get(timeout=max(600.0, 20 * duration)) for _ in procs]
    for p in procs:
        p.join()
    drops1 = udp_receive_drops()
    results.sort(key=lambda r: r["worker"])
    wall = max(r["wall_seconds"] for r in results)
    decisions = sum(r["decisions"] for r in results)
    return {
        "ships": ships, "processes": parts, "sim_seconds": duration, "wall_seconds": round(wall, 3),
        "realtime_factor": round(duration / wall, 3), "kept_up": wall <= duration * 1.05,
        "physics_hz": physics_hz, "decision_hz": decision_hz,
        "ship_decisions_per_s": round(decisions / wall, 1),
        "baseline_ship_decisions_per_s": None, "speedup_vs_baseline": None,
        "collisions": sum(r["collisions"] for r in results),
        # host-wide: every UDP socket's overflows during the run (ours, and anyone else's on this machine)
        "udp_receive_drops": None if drops0 is None or drops1 is None else drops1 - drops0,
        "workers": results,
    }
