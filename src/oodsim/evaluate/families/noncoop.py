"""noncoop: one target that does not cooperate.  hold-crossing: she crosses from own ship's port side
(she is the give-way vessel) and holds course and speed; hold-overtaking: she overtakes from astern and
holds; port-turn-head-on / port-turn-crossing (she crosses from starboard, the stand-on vessel): she
turns to port, into own ship, 3-8 min before the planned CPA.  Unaltered, she meets own ship at the
planned CPA point (10-30 min ahead) at the planned time."""

from __future__ import annotations

import numpy as np

from ...shipclass import load_class
from ...world.scenario import SURFACE_CLASSES
from .plan import advance, place_target, position_at, view

KINDS = ("hold-crossing", "hold-overtaking", "port-turn-head-on", "port-turn-crossing")
# kind -> (relative course range, deg; own ship's view of the target; relative-bearing window, deg)
GEOMETRY = {"hold-crossing": ((20.0, 160.0), "crossing-port", (250.0, 345.0)),
            "hold-overtaking": ((-15.0, 15.0), "overtaken", (117.5, 242.5)),
            "port-turn-head-on": ((175.0, 185.0), "head-on", (-360.0, 360.0)),
            "port-turn-crossing": ((200.0, 340.0), "crossing-starboard", (15.0, 107.5))}
SPEED_KT = (10.0, 25.0)
TCPA_S = (600.0, 1800.0)
TURN_LEAD_S = (180.0, 480.0)  # port-turn: this long before the planned CPA ...
TURN_DEG = (20.0, 60.0)  # ... by this much
MIN_START_RANGE_YD = 3000.0
OFFSET_YD = 20000.0
GOAL_BEYOND_YD = 10000.0
ATTEMPTS = 5000
STREAM = 1802


def _speed(rng, cls) -> float:
    return round(float(rng.uniform(SPEED_KT[0], min(SPEED_KT[1], load_class(cls).max_speed_kts))), 2)


def draw(kind: str, seed: int) -> dict:
    """Seeded geometry of one case of `kind`: own ship, the target (with her behaviour) and the plan."""
    rng = np.random.default_rng([STREAM, seed])
    (lo, hi), want, (b0, b1) = GEOMETRY[kind]
    own_cls, tgt_cls = (str(c) for c in rng.choice(SURFACE_CLASSES, 2))
    heading = round(float(rng.uniform(0.0, 360.0)), 2)
    x0, y0 = (round(float(c), 1) for c in rng.uniform(-OFFSET_YD, OFFSET_YD, 2))
    for _ in range(ATTEMPTS):
        own = {"x": x0, "y": y0, "heading": heading, "speed": _speed(rng, own_cls)}
        rel, v, tc = float(rng.uniform(lo, hi)), _speed(rng, tgt_cls), round(float(rng.uniform(*TCPA_S)))
        tgt, meet = place_target(own, rel % 360.0, v, tc)
        seen = view(own, tgt)
        if (seen["situation"] == want and b0 <= seen["rel_bearing"] <= b1
                and np.hypot(tgt["x"] - x0, tgt["y"] - y0) >= MIN_START_RANGE_YD):
            break
    else:
        raise RuntimeError(f"noncoop: no {kind} geometry for seed {seed}")
    target = {**tgt, "id": "TGT", "cls": tgt_cls, "t_cpa": tc, "meet": [round(meet[0], 1), round(meet[1], 1)],
              **seen, "behavior": "fixed"}
    if kind.startswith("port-turn"):
        target.update(behavior="port-turn", turn_at=round(tc - float(rng.uniform(*TURN_LEAD_S))),
                      turn_deg=round(float(rng.uniform(*TURN_DEG)), 1))
    goal = advance(*position_at(x0, y0, heading, own["speed"], tc), heading, GOAL_BEYOND_YD)
    return {"kind": kind, "own": {**own, "id": "OWN", "cls": own_cls, "goal": [round(goal[0], 1), round(goal[1], 1)]},
            "targets": [target]}
