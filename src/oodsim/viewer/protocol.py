"""What a browser may send over the websocket, validated before anything acts on it.

A message is one JSON object, at most MAX_MESSAGE_BYTES, {"cmd": NAME, ...} with only the fields of
SCHEMA[NAME], each of its type.  Entity ids must look like ids (ID_PATTERN); whether they exist is
`Simulation.command`'s check.  Nothing a browser sends is ever evaluated or handed to CLIPS as text:
commands become Python calls with validated arguments.
"""

from __future__ import annotations

import json
import math
import re

from ..errors import UserError

MAX_MESSAGE_BYTES = 1024
ID_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.@:-]{0,47}$")
RATE_RANGE = (0.1, 64.0)
# cmd -> {field: kind}; kinds: "id" (entity id), "bool", "rate", "time"
SCHEMA = {
    "land": {"entity": "id", "on": "id"},  # helo lands (default: the first HELO, on a ship whose class has default_for land)
    "hover": {"entity": "id", "on": "id"},  # helo hovers (default: over a ship whose class has default_for hover)
    "launch": {"entity": "id"},  # helo lifts off and goes back to the box rules
    "fire": {"entity": "id", "target": "id"},  # SAM from the cruiser at the target (default: nearest hostile)
    "pause": {"paused": "bool"},  # set, or toggle when absent
    "rate": {"rate": "rate"},  # simulated seconds per wall second
    "seek": {"t": "time"},  # replay only: jump to time t (the slider)
    "inspect": {"entity": "id"},  # live only: the entity's current CLIPS facts and the agenda (read only)
    "restart": {},  # live only, once the run has stopped (core error) or finished: the scenario afresh
}
REQUIRED = {"rate": ("rate",), "seek": ("t",), "inspect": ("entity",)}


def parse(text) -> dict:
    """Validate one websocket message; returns the command dict or raises UserError saying what is wrong."""
    if isinstance(text, (bytes, bytearray)):
        raise UserError("binary messages are not accepted; send a JSON object as text")
    if not isinstance(text, str):
        raise UserError("expected a JSON object as text")
    if len(text.encode("utf-8", "replace")) > MAX_MESSAGE_BYTES:
        raise UserError(f"message longer than {MAX_MESSAGE_BYTES} bytes")
    try:
        msg = json.loads(text)
    except (json.JSONDecodeError, RecursionError):
        raise UserError("not JSON; expected an object like {\"cmd\": \"pause\"}") from None
    if not isinstance(msg, dict):
        raise UserError("expected a JSON object like {\"cmd\": \"pause\"}")
    cmd = msg.get("cmd")
    if not isinstance(cmd, str) or cmd not in SCHEMA:
        shown = repr(cmd)[:40]
        raise UserError(f"unknown command {shown}; expected one of {', '.join(SCHEMA)}")
    fields = SCHEMA[cmd]
    extra = sorted(k for k in msg if k != "cmd" and k not in fields)
    if extra:
        raise UserError(f"{cmd}: unknown field {extra[0][:40]!r}; allowed: {', '.join(fields) or 'none'}")
    for k in REQUIRED.get(cmd, ()):
        if k not in msg:
            raise UserError(f"{cmd}: field {k!r} is required")
    out = {"cmd": cmd}
    for k, kind in fields.items():
        if k not in msg or msg[k] is None:
            continue
        out[k] = _check(cmd, k, kind, msg[k])
    return out


def _check(cmd, key, kind, v):
    if kind == "id":
        if not isinstance(v, str) or not ID_PATTERN.match(v):
            raise UserError(f"{cmd}: field {key!r}: expected an entity id like \"HELO-1\"")
        return v
    if kind == "bool":
        if not isinstance(v, bool):
            raise UserError(f"{cmd}: field {key!r}: expected true or false")
        return v
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise UserError(f"{cmd}: field {key!r}: expected a number")
    if kind == "rate" and not RATE_RANGE[0] <= v <= RATE_RANGE[1]:
        raise UserError(f"{cmd}: field {key!r}: expected {RATE_RANGE[0]:g} to {RATE_RANGE[1]:g}")
    if kind == "time" and v < 0:
        raise UserError(f"{cmd}: field {key!r}: expected a time >= 0 s")
    return float(v)
