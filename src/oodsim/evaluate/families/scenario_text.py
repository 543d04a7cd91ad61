"""A family's plan as a scenario file (written into each run folder as scenario.toml)."""

from __future__ import annotations

import json

from .toml_out import scenario_toml

ENTITY_KEYS = (("id", "id"), ("class", "cls"), ("random", "random"), ("x", "x"), ("y", "y"), ("heading", "heading"),
               ("speed", "speed"), ("behavior", "behavior"), ("goal", "goal"), ("turn_at", "turn_at"),
               ("turn_deg", "turn_deg"))


def entity_table(ship: dict, behavior: str | None = None) -> dict:
    """Scenario [[entity]] fields of one planned ship (keys the plan does not have are left out)."""
    table = {key: ship.get(src) for key, src in ENTITY_KEYS}
    if behavior is not None:
        table["behavior"] = behavior
    return table


def scenario_text(name: str, world: str, plan: dict, seconds: float, seed: int, own_behavior: str = "ood") -> str:
    """TOML of one run: own ship (if the plan has one) with `own_behavior`, then the other ships
    (with their planned behaviour, OOD in the lake families)."""
    head = {"name": name, "world": world, "chart": "roys_lake" if world == "lake" else None,
            "duration": round(float(seconds), 1), "seed": int(seed)}
    ships = ([entity_table(plan["own"], own_behavior)] if plan.get("own") else []) + \
            [entity_table(t, t.get("behavior", "ood")) for t in plan["targets"]]
    brief = {k: v for k, v in plan.items() if k not in ("own", "targets")}
    return scenario_toml(head, ships, comment=f"oodsim eval {name}, seed {seed}: {json.dumps(brief)}")
