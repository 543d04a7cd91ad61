"""The straightforward implementation `oodsim bench` compares against (kept here, not in the product).

Each decision cycle it does what a first version would: every ship's contacts from an all-pairs
Python loop (scalar maths per pair), every input fact retracted and asserted again one by one through
clipspy, the engine run, orders read back.  Same rule files, same ship dynamics, same traffic; only
sensing and the Python<->CLIPS traffic differ.  (This file talks to clipspy itself on purpose: it is the
"before" picture of the ood/ package, where loading.py, sync.py, orders.py ... each own one part of the
clipspy traffic and engine.py's OODEngine composes them.)
"""

from __future__ import annotations

import gc
import math
import os
import sys
import time

import clips

from oodsim import units
from oodsim.dynamics.ship import step as physics_step
from oodsim.ood.colav import ColavClock, Planner, plan_host_function
from oodsim.ood.engine import RULES_DIR
from oodsim.ood.facts import to_frames
from oodsim.ood.params import DEFAULT_PARAMS, clips_global
from oodsim.sim.fleet import Fleet

RULES = RULES_DIR
FILES = ("templates.clp", "collision.clp", "transit.clp")
INPUT_TEMPLATES = ("ship", "contact")
ACT_RANGE_YD = 12000.0


def _engine() -> tuple[clips.Environment, Planner, ColavClock]:
    """The rule files in a fresh environment, with the product's avoidance planner as colav-plan."""
    env = clips.Environment()
    planner = Planner(dict(DEFAULT_PARAMS))
    env.define_function(plan_host_function(planner), name="colav-plan")
    env.load(str(RULES / FILES[0]))
    for name, value in DEFAULT_PARAMS.items():
        env.build(f"(defglobal ?*{clips_global(name)}* = {float(value)!r})")
    for f in FILES[1:]:
        env.load(str(RULES / f))
    env.reset()
    return env, planner, ColavClock(DEFAULT_PARAMS["colav_replan"])


def _contacts(fleet: Fleet):
    """All pairs, one at a time: range, bearings, target angle, CPA/TCPA, intercept (seed test)."""
    s = fleet.state
    n = len(fleet)
    v = [units.kts_to_yds(float(k)) for k in fleet.speed_kts]
    out = []
    for i in range(n):
        for j in range(n):
            if i == j:
                continue
            dx, dy = float(s.x[j] - s.x[i]), float(s.y[j] - s.y[i])
            rng = math.hypot(dx, dy)
            if rng > ACT_RANGE_YD:
                continue
            tb = math.degrees(math.atan2(dx, dy)) % 360.0
            hi, hj = math.radians(float(s.heading[i])), math.radians(float(s.heading[j]))
            vx = v[j] * math.sin(hj) - v[i] * math.sin(hi)
            vy = v[j] * math.cos(hj) - v[i] * math.cos(hi)
            vv = vx * vx + vy * vy
            tcpa = -(dx * vx + dy * vy) / vv if vv > 1e-9 else 0.0
            tp = max(tcpa, 0.0)
            cpa = math.hypot(dx + vx * tp, dy + vy * tp)
            den = math.sin(hi) * math.cos(hj) - math.cos(hi) * math.sin(hj)
            ir = 1.0e9
            if abs(den) > 1e-6:
                s1 = (dx * math.cos(hj) - dy * math.sin(hj)) / den
                s2 = (dx * math.cos(hi) - dy * math.sin(hi)) / den
                if s1 > 0 and s2 > 0:
                    ir = s1
            out.append((fleet.ids[i], fleet.ids[j], rng, tb, float(tb - s.heading[i]) % 360.0,
                        float(tb + 180.0 - s.heading[j]) % 360.0, cpa, tcpa, ir, float(s.heading[j]),
                        float(fleet.speed_kts[j]), fleet.classes[j]))
    return out


def _planner_frames(fleet: Fleet, pairs: list) -> tuple:
    """The cycle's ships and contacts as the frames the planner reads (what the engine hands it)."""
    s = fleet.state
    index = {sid: i for i, sid in enumerate(fleet.ids)}
    ships = {"id": fleet.ids, "cls": fleet.classes, "x": s.x, "y": s.y, "heading": s.heading,
             "speed": fleet.speed_kts, "tactical_diameter": fleet.tactical_diameter}
    cols = list(zip(*pairs)) if pairs else [()] * 12
    contacts = {"own": [index[o] for o in cols[0]], "other": [index[o] for o in cols[1]],
                "range": cols[2], "true_bearing": cols[3], "rel_bearing": cols[4], "target_angle": cols[5],
                "cpa": cols[6], "tcpa": cols[7], "intercept_range": cols[8], "other_heading": cols[9],
                "other_speed": cols[10], "other_class": cols[11]}
    ships, contacts, _, _ = to_frames(ships, contacts)
    return ships, contacts


def _decide(env, planner: Planner, clock: ColavClock, fleet: Fleet, t: float):
    for name in INPUT_TEMPLATES:  # last cycle's input facts out, one by one
        for fact in list(env.find_template(name).facts()):
            fact.retract()
    env.find_global("now").value = float(t)
    ship_t = env.find_template("ship")
    s = fleet.state
    gb, gr = fleet.goal_geometry()
    for i, sid in enumerate(fleet.ids):
        ship_t.assert_fact(**{
            "id": clips.Symbol(sid), "class": clips.Symbol(fleet.classes[i]), "x": float(s.x[i]),
            "y": float(s.y[i]), "heading": float(s.heading[i]), "speed": float(fleet.speed_kts[i]),
            "ordered-heading": float(s.ordered_heading[i]), "ordered-speed": float(s.ordered_speed[i]),
            "max-speed": float(fleet.max_speed[i]), "length": float(fleet.length[i]),
            "tactical-diameter": float(fleet.tactical_diameter[i]), "has-goal": clips.Symbol("yes"),
            "goal-x": float(fleet.goal_x[i]), "goal-y": float(fleet.goal_y[i]),
            "goal-bearing": float(gb[i]), "goal-range": float(gr[i])})
    con_t = env.find_template("contact")
    pairs = _contacts(fleet)
    planner.see(*_planner_frames(fleet, pairs))
    clock.advance(env, t)
    for (own, other, rng, tb, rb, ta, cpa, tcpa, ir, oh, osp, oc) in pairs:
        con_t.assert_fact(**{
            "own": clips.Symbol(own), "other": clips.Symbol(other), "range": rng, "true-bearing": tb,
            "rel-bearing": rb, "target-angle": ta, "cpa": cpa, "tcpa": tcpa, "intercept-range": ir,
            "other-heading": oh, "other-speed": osp, "other-class": clips.Symbol(oc)})
    env.run()
    orders = []
    for fact in list(env.find_template("order").facts()):
        orders.append((str(fact["ship"]), float(fact["heading"]), float(fact["speed"])))
        fact.retract()
    return orders


def run_baseline(scenario, seconds: float, physics_hz: float, decision_hz: float) -> dict:
    """Run the naive loop for `seconds` of simulated time; ship-decisions per wall second.

    C-level stdout is muted meanwhile: clipspy 1.0.6 keeps retracted facts wrapped and CLIPS reports
    that leak ("[ENVRNMNT8] ... not fully deallocated") on stdout when the environment is freed.
    """
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            result = _run(scenario, seconds, physics_hz, decision_hz)
            gc.collect()
    finally:
        os.dup2(saved, 1)
        os.close(saved)
    return result


def _run(scenario, seconds: float, physics_hz: float, decision_hz: float) -> dict:
    fleet = Fleet.from_specs(scenario.entities)
    env, planner, clock = _engine()
    index = {sid: i for i, sid in enumerate(fleet.ids)}
    dt = 1.0 / physics_hz
    every = int(round(physics_hz / decision_hz))
    steps = int(round(seconds * physics_hz))
    decisions = 0
    start = time.perf_counter()
    for k in range(steps):
        if k % every == 0:
            for ship, hdg, spd in _decide(env, planner, clock, fleet, k * dt):
                fleet.order(index[ship], hdg if hdg >= 0 else None, spd if spd >= 0 else None)
            decisions += len(fleet)
        physics_step(fleet.state, fleet.params, dt)
    wall = time.perf_counter() - start
    return {"sim_seconds": seconds, "wall_seconds": wall, "ship_decisions_per_s": decisions / wall}

