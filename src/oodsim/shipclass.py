"""Ship classes as data: one TOML file per class in `oodsim/classes/`, each number with its source.

Every numeric entry is a table `{ value = ..., source = "..." }`; a source that starts with
"estimate" marks a derived or assumed number.  `load_class("CG")` returns a frozen `ShipClass`.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, fields
from functools import lru_cache
from importlib import resources
from pathlib import Path

from . import units
from .errors import UserError

SHIP_CLASSES = ("CG", "CV", "AOR")


@dataclass(frozen=True)
class ShipClass:
    """Particulars and manoeuvring/propulsion coefficients of one ship class (SI as in the file)."""

    name: str
    description: str
    length_m: float
    beam_m: float
    draft_m: float
    displacement_t: float
    shaft_power_kw: float
    max_speed_kts: float
    max_rpm: float
    kg_m: float
    gm_m: float
    roll_period_s: float
    roll_damping: float
    nomoto_k: float
    nomoto_t: float
    norrbin_alpha: float
    drift_coeff: float
    speed_loss_coeff: float
    rudder_normal_deg: float
    rudder_hard_over_deg: float
    rudder_rate_dps: float
    helm_k1: float
    helm_damping: float
    propulsive_efficiency: float
    added_mass_surge: float
    speed_feedback_gain: float
    astern_thrust_ratio: float
    astern_rpm_ratio: float
    shaft_rate_rpm_s: float
    sources: dict

    @property
    def length_yd(self) -> float:
        return units.m_to_yd(self.length_m)

    @property
    def beam_yd(self) -> float:
        return units.m_to_yd(self.beam_m)

    @property
    def max_accel_ms2(self) -> float:
        """Full-power thrust / virtual mass = resistance at max speed / m(1+k): A = eta P / (u_max m')."""
        u_max = units.kts_to_ms(self.max_speed_kts)
        mass = self.displacement_t * 1000.0 * (1.0 + self.added_mass_surge)
        return self.propulsive_efficiency * self.shaft_power_kw * 1000.0 / (u_max * mass)

    def steady_turn_ratio(self, rudder_deg: float) -> float:
        """Non-dimensional steady turn rate r' = rL/U from Norrbin's r' + a r'^3 = K' delta."""
        from .dynamics.ship import norrbin_steady_rate

        return float(norrbin_steady_rate(math.radians(rudder_deg), self.nomoto_k, self.norrbin_alpha))

    def turning_radius_yd(self, rudder_deg: float) -> float:
        """Steady turning radius R = L / r' (independent of speed in the Nomoto model)."""
        return self.length_yd / self.steady_turn_ratio(rudder_deg)

    @property
    def tactical_diameter_yd(self) -> float:
        """Approximate tactical diameter at normal (30°) rudder: 2 R + the entry transient ~ 0.35 L."""
        return 2.0 * self.turning_radius_yd(self.rudder_normal_deg) + 0.35 * self.length_yd


_FIELDS = [f.name for f in fields(ShipClass) if f.name not in ("name", "description", "sources")]


def _parse(path_label: str, text: str) -> ShipClass:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"{path_label}: not valid TOML: {exc}") from None
    head = data.get("class", {})
    values: dict = {}
    sources: dict = {}
    for section in ("particulars", "manoeuvring", "propulsion"):
        for key, entry in data.get(section, {}).items():
            if not isinstance(entry, dict) or "value" not in entry or "source" not in entry:
                raise UserError(f"{path_label}: [{section}] {key}: expected {{ value = number, source = \"...\" }}")
            if not isinstance(entry["value"], (int, float)) or isinstance(entry["value"], bool):
                raise UserError(f"{path_label}: [{section}] {key}: value must be a number")
            values[key] = float(entry["value"])
            sources[key] = str(entry["source"])
    missing = [f for f in _FIELDS if f not in values]
    if missing:
        raise UserError(f"{path_label}: missing entries {', '.join(missing)}")
    unknown = [k for k in values if k not in _FIELDS]
    if unknown:
        raise UserError(f"{path_label}: unknown entries {', '.join(unknown)}")
    return ShipClass(name=str(head.get("name", Path(path_label).stem)),
                     description=str(head.get("description", "")), sources=sources, **values)


@lru_cache(maxsize=None)
def load_class(name: str) -> ShipClass:
    """The built-in ship class `name` (CG, CV, AOR)."""
    if name not in SHIP_CLASSES:
        raise UserError(f"unknown ship class {name!r}: expected one of {', '.join(SHIP_CLASSES)}")
    res = resources.files("oodsim.classes").joinpath(f"{name}.toml")
    return _parse(f"classes/{name}.toml", res.read_text(encoding="utf-8"))
