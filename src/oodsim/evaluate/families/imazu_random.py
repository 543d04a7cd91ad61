"""imazu-random: the 22 Imazu encounters rotated by a random angle, moved by a random offset, with
new speeds (10-25 kt) and times to CPA (10-30 min).  Each target keeps its course relative to own
ship and its situation (head-on, crossing, overtaking) and is on a collision course: unaltered, it is
at the planned CPA point on own ship's track at the planned time."""

from __future__ import annotations

import numpy as np

from ...shipclass import load_class
from ...units import norm360
from ...world.scenario import load_scenario
from ..imazu import initial_situations
from .plan import advance, closest_pair_yd, cpa_tcpa, place_target, position_at, view

SPEED_KT = (10.0, 25.0)
TCPA_S = (600.0, 1800.0)
MIN_START_RANGE_YD = 3000.0  # every target starts at least this far from own ship
TARGET_GAP_YD = 600.0  # targets holding course never come closer to each other than this
OFFSET_YD = 20000.0  # the whole geometry moves by up to this much east and north
GOAL_BEYOND_YD = 10000.0  # own ship's goal: this far past her last planned CPA point
TRIES = 200  # draws of one target's speed and time before the own speed is drawn again
ATTEMPTS = 500
STREAM = 1801  # random stream of this family (seed N draws from default_rng([STREAM, N]))


def imazu_plan(case: int) -> dict:
    """The published case as the family varies it: own class, speed, heading, and per target its id,
    class, course relative to own, speed, time of the straight-line CPA and situation at the start."""
    sc = load_scenario(f"imazu-{case:02d}")
    own_id, views = initial_situations(sc)
    own = next(e for e in sc.entities if e.id == own_id)
    targets = []
    for e, v in zip((e for e in sc.entities if e.id != own_id), views):
        t_cpa = cpa_tcpa(vars(own), vars(e))[1]
        targets.append({"id": e.id, "cls": e.cls, "rel_course": float(norm360(e.heading - own.heading)),
                        "speed": e.speed, "t_cpa": t_cpa, "situation": v["situation"]})
    return {"case": case, "own_id": own_id, "own_cls": own.cls, "own": vars(own), "targets": targets}


def place_case(plan: dict, own_speed: float, speeds, times, rotation: float, offset) -> tuple[dict, list[dict]]:
    """Own ship at `offset` heading `rotation`, each target k placed by place_target at speeds[k], times[k]."""
    own = {"x": float(offset[0]), "y": float(offset[1]), "heading": float(norm360(rotation)), "speed": own_speed}
    out = []
    for t, v, tc in zip(plan["targets"], speeds, times):
        ent, meet = place_target(own, t["rel_course"], v, tc)
        out.append({**ent, "id": t["id"], "cls": t["cls"], "behavior": "fixed", "t_cpa": tc,
                    "meet": [round(meet[0], 1), round(meet[1], 1)], **view(own, ent)})
    return own, out


def draw(case: int, seed: int, seconds: float) -> dict:
    """Seeded geometry of one case: own ship and targets (entity tables), and what was planned."""
    plan = imazu_plan(case)
    rng = np.random.default_rng([STREAM, seed])
    rotation = round(float(rng.uniform(0.0, 360.0)), 2)
    offset = [round(float(c), 1) for c in rng.uniform(-OFFSET_YD, OFFSET_YD, 2)]
    own_max = min(SPEED_KT[1], load_class(plan["own_cls"]).max_speed_kts)
    for _ in range(ATTEMPTS):
        own_speed = round(float(rng.uniform(SPEED_KT[0], own_max)), 2)
        speeds, times = [], []
        for t in plan["targets"]:
            vmax = min(SPEED_KT[1], load_class(t["cls"]).max_speed_kts)
            for _ in range(TRIES):
                v, tc = round(float(rng.uniform(SPEED_KT[0], vmax)), 2), round(float(rng.uniform(*TCPA_S)))
                own, (tg,) = place_case({"targets": [t]}, own_speed, [v], [tc], rotation, offset)
                if tg["situation"] == t["situation"] and np.hypot(tg["x"] - own["x"], tg["y"] - own["y"]) >= MIN_START_RANGE_YD:
                    speeds.append(v)
                    times.append(tc)
                    break
            else:
                break
        if len(speeds) < len(plan["targets"]):
            continue
        own, targets = place_case(plan, own_speed, speeds, times, rotation, offset)
        if closest_pair_yd(targets, seconds) >= TARGET_GAP_YD:
            goal = advance(*position_at(own["x"], own["y"], own["heading"], own_speed, max(times)),
                           own["heading"], GOAL_BEYOND_YD)
            return {"case": case, "rotation": rotation, "offset": offset, "own": {**own, "id": plan["own_id"],
                    "cls": plan["own_cls"], "goal": [round(goal[0], 1), round(goal[1], 1)]}, "targets": targets}
    raise RuntimeError(f"imazu-random: no geometry for case {case} with seed {seed}")
