"""Run many scenarios in worker processes, each into its own folder as `oodsim run` writes it."""

from __future__ import annotations

import multiprocessing as mp
import os
import sys
import threading
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..ood.params import DEFAULT_PARAMS
from ..outputs.plot_run import plot_run
from ..outputs.recorder import RunRecorder, read_events
from ..sim.observers import RecorderObserver
from ..sim.simulation import SimOptions, Simulation
from ..world.scenario import load_scenario
from .colreg import score_encounters
from .tracks import near_misses, pair_geometry, read_tracks, stop_episodes

NEAR_MISS_YD = 500.0
STOP_KT = 1.0  # under this an OOD ship is stopped ...
LONG_STOP_S = 600.0  # ... and this long is a long stop (issue 18: none over 10 minutes)
PROGRESS_EVERY_S = 60.0  # simulated seconds between progress messages from a worker
GOAL_CHUNK_S = 20.0  # with stop_at_goal: check arrival this often (simulated s)


@dataclass
class Job:
    """One run: scenario name or path, seed, simulated seconds, run folder."""

    scenario: str
    seed: int
    duration: float
    out: str
    stop_at_goal: bool = False
    label: str = ""


_progress = None  # a multiprocessing queue in the workers (set by _init_worker)


def _init_worker(queue) -> None:
    global _progress
    _progress = queue


def _reach(sim, reached: set) -> bool:
    """Add ships inside twice the arrival radius of their goal to `reached`; True once all goal ships are in."""
    s = sim.fleet.state
    goals = [(i, e) for i, e in enumerate(sim.scenario.entities) if e.goal is not None]
    for i, e in goals:
        if float(np.hypot(s.x[i] - e.goal[0], s.y[i] - e.goal[1])) < 2 * DEFAULT_PARAMS["goal_arrive"]:
            reached.add(e.id)
    return bool(goals) and len(reached) == len(goals)


def run_job(job: Job, progress=None) -> dict:
    """Run one job (as `oodsim run` does: tracks.csv, events.jsonl, summary.json, tracks.png) and analyse it."""
    report = progress or (lambda n: _progress.put(n) if _progress is not None else None)
    scenario = load_scenario(job.scenario, seed=job.seed, duration=job.duration)
    sim = Simulation(scenario, SimOptions())
    out = Path(job.out)
    recorder = RunRecorder(out)
    sim.observers.append(RecorderObserver(recorder, 1.0))
    recorder.event({"t": 0.0, "entity": "", "kind": "start", "scenario": scenario.name, "seed": scenario.seed,
                    "entities": [{"id": e.id, "class": e.cls, "x": e.x, "y": e.y, "heading": e.heading,
                                  "speed": e.speed, "behavior": e.behavior} for e in scenario.entities]})
    sent = [0.0]

    def tick(t):
        if t - sent[0] >= PROGRESS_EVERY_S:
            report(t - sent[0])
            sent[0] = t

    wall = 0.0
    try:
        if job.stop_at_goal:
            reached: set = set()
            while sim.t < job.duration - 1e-9 and not _reach(sim, reached):
                sim.run(min(GOAL_CHUNK_S, job.duration - sim.t), progress=tick)
                wall += sim.stats.wall_seconds
        else:
            sim.run(job.duration, progress=tick)
            wall = sim.stats.wall_seconds
    finally:
        recorder.close()
        report(job.duration - sent[0])
    sim.stats.wall_seconds = wall
    summary = sim.summary(complete=True)
    summary["out"] = str(out)
    plot_run(out, f"{scenario.name} (seed {scenario.seed}), {sim.t:.0f} s", scenario.chart, scenario.area)
    recorder.write_summary(summary)
    return analyse_run(out, scenario, summary, label=job.label)


def analyse_run(run_dir: Path, scenario, summary: dict, label: str = "") -> dict:
    """Near misses, closest approach per pair and per encounter, COLREG scores of one finished run."""
    tr = read_tracks(run_dir)
    events = read_events(run_dir)
    ood = {e.id for e in scenario.entities if e.behavior == "ood"}
    surface = tr.surface_ids()
    pairs = []
    for i, a in enumerate(surface):
        for b in surface[i + 1:]:
            g = pair_geometry(tr, a, b)
            k = int(np.argmin(g.range_yd))
            pairs.append({"a": a, "b": b, "closest_yd": round(float(g.range_yd[k]), 1), "t": float(tr.t[k])})
    goals = {}
    for e in scenario.entities:
        if e.goal is not None and e.id in tr.x:
            d = np.hypot(tr.x[e.id] - e.goal[0], tr.y[e.id] - e.goal[1])
            inside = np.flatnonzero(d <= 2 * DEFAULT_PARAMS["goal_arrive"])
            goals[e.id] = {"goal": list(e.goal), "closest_yd": round(float(d.min()), 1),
                           "final_yd": round(float(d[-1]), 1),
                           "t_arrive": float(tr.t[inside[0]]) if len(inside) else None}
    stops = stop_episodes(tr, sorted(ood & set(surface)), STOP_KT)
    incidents = [{"kind": ev["kind"], "t": ev.get("t"), "entity": ev.get("entity"), "other": ev.get("other"),
                  "range_yd": ev.get("range_yd")} for ev in events if ev.get("kind") in ("collision", "grounding")]
    return {"label": label, "dir": str(run_dir), "seed": scenario.seed, "scenario": scenario.name,
            "summary": summary, "surface_ships": len(surface), "ood": sorted(ood),
            "near_misses": near_misses(tr, NEAR_MISS_YD), "pairs": pairs, "goals": goals,
            "long_stops": [st for st in stops if st["seconds"] >= LONG_STOP_S],
            "longest_stop_s": max((st["seconds"] for st in stops), default=0.0),
            "incidents": incidents, "encounters": score_encounters(tr, events, ood)}


def run_jobs(jobs: list[Job], processes: int = 2, desc: str = "eval", quiet: bool = False) -> list[dict]:
    """Run jobs over `processes` workers with one progress bar (simulated seconds) on stderr."""
    from tqdm import tqdm

    bar = tqdm(total=int(sum(j.duration for j in jobs)), unit="sim s", desc=desc, file=sys.stderr,
               disable=quiet, mininterval=0.5 if sys.stderr.isatty() else 30.0, leave=False)
    results: list = [None] * len(jobs)
    try:
        if processes <= 1 or len(jobs) == 1:
            for i, job in enumerate(jobs):
                results[i] = safe_run_job(job, progress=bar.update)
            return results
        ctx = mp.get_context("fork" if os.name == "posix" else "spawn")
        queue = ctx.Queue()
        drain = threading.Thread(target=_drain, args=(queue, bar), daemon=True)
        drain.start()
        with ctx.Pool(min(processes, len(jobs)), initializer=_init_worker, initargs=(queue,)) as pool:
            for i, res in pool.imap_unordered(_indexed, list(enumerate(jobs))):
                results[i] = res
        queue.put(None)
        drain.join(timeout=5)
        return results
    finally:
        bar.close()


def safe_run_job(job: Job, progress=None) -> dict:
    """run_job, but a run that fails becomes a record with `error` (the other runs go on)."""
    try:
        return run_job(job, progress)
    except Exception as exc:  # noqa: BLE001 - one bad run must not lose the others
        return {"label": job.label, "dir": job.out, "seed": job.seed, "scenario": job.scenario,
                "error": f"{type(exc).__name__}: {exc}"}


def _indexed(item):
    i, job = item
    return i, safe_run_job(job)


def _drain(queue, bar) -> None:
    while True:
        n = queue.get()
        if n is None:
            return
        bar.update(n)
