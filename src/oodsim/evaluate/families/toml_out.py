"""Scenario TOML text from plain tables (the subset the scenario format uses: strings, numbers,
booleans, lists of numbers), so a generated run can be re-run with `oodsim run scenario.toml`."""

from __future__ import annotations

import json


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)  # a JSON string is a TOML basic string
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(c) for c in v) + "]"
    if isinstance(v, int):
        return str(v)
    return repr(round(float(v), 3))


def _table(header: str, table: dict) -> list[str]:
    return [header, *(f"{k} = {_value(v)}" for k, v in table.items() if v is not None), ""]


def scenario_toml(head: dict, entities: list[dict], comment: str = "") -> str:
    """`[scenario]` from `head` and one `[[entity]]` per dict (None values are left out)."""
    lines = [f"# {line}" for line in comment.splitlines()] + _table("[scenario]", head)
    for e in entities:
        lines += _table("[[entity]]", e)
    return "\n".join(lines)
