"""Scenarios: TOML files (or built-in names) validated into typed, ready-to-run descriptions.

Format (README.md, "Scenario format"; worked examples in examples/): a `[scenario]` table (name,
world, chart, duration, seed, area for the box world, rules, guidance, avoidance, engines) and
`[[entity]]` / `[[command]]` arrays.  Entities are ships (a class file of kind "surface": CG, CV,
AOR ...) and air entities (HELO, AIR); SAMs come only from `fire` commands.  Every problem becomes a
`UserError` naming the file, the entity and the field, and what was expected.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from ..errors import UserError
from ..shipclass import SHIP_CLASSES, VLS_CLASSES, ClassNames
from .chart import Chart, load_chart

WORLDS = ("lake", "box", "open")
SURFACE_CLASSES = SHIP_CLASSES  # the class files of kind "surface" (shipclass.py), read at every use
AIR_ENTITY_CLASSES = ("HELO", "AIR")  # SAMs are never initial entities: they come from a `fire` command
ALL_CLASSES = ClassNames()
GUIDANCE = ("tail-chase", "pn")  # the missile's guidance law (box world, [scenario] guidance)
AVOIDANCE = ("table", "colreg")  # box world collision avoidance: the seed's crude table or COLREG
ENGINES = ("shared", "per-ship")  # one CLIPS environment for all OODs, or one per ship (ood/per_ship.py)
# command order -> (classes that take it, classes its `on`/`target` may name)
COMMAND_ORDERS = {"land": (("HELO",), SURFACE_CLASSES), "hover": (("HELO",), SURFACE_CLASSES),
                  "launch": (("HELO",), ()), "fire": (VLS_CLASSES, ("AIR",))}
BEHAVIORS = ("ood", "fixed", "port-turn")  # port-turn: fixed, then one turn to port (sim/scripted.py)
TURN_FIELDS = ("turn_at", "turn_range", "turn_deg")  # the port-turn behaviour's trigger and angle
# Open-water scenarios share one geodetic origin so two DIS processes put their ships in the same sea
# (Monterey Bay approaches, 36.6 N 122.2 W).
OPEN_WATER_ORIGIN = (36.6, -122.2, 0.0)
MIN_START_SEPARATION_YD = 2500.0
MIN_START_SHORE_YD = 1500.0


@dataclass
class EntitySpec:
    """One entity as the scenario gives it (yards, degrees true, knots)."""

    id: str
    cls: str
    x: float
    y: float
    heading: float
    speed: float
    z: float = 0.0
    behavior: str = "ood"
    goal: tuple | None = None
    target: str | None = None  # AIR: the ship it homes on (None = fixed course)
    turn_at: float | None = None  # port-turn: s of simulation time at which she turns ...
    turn_range: float | None = None  # ... or yd: when the nearest other ship is this close (first wins)
    turn_deg: float | None = None  # port-turn: degrees to port from her heading at that moment


@dataclass
class CommandSpec:
    """A scripted user command (what a person would order from the viewer)."""

    t: float
    entity: str
    order: str
    on: str | None = None
    target: str | None = None


@dataclass
class Scenario:
    name: str
    world: str
    duration: float
    seed: int
    entities: list[EntitySpec]
    commands: list[CommandSpec] = field(default_factory=list)
    chart: Chart | None = None
    area: tuple | None = None
    rules: list[str] = field(default_factory=list)
    source: str = "<builtin>"
    guidance: str = "tail-chase"
    avoidance: str | None = None  # None: the world's default (box: table, others: colreg)
    engines: str = "shared"  # [scenario] engines: "shared" | "per-ship" (--engines overrides it)

    @property
    def origin(self) -> tuple:
        return self.chart.origin if self.chart is not None else OPEN_WATER_ORIGIN


def builtin_scenarios() -> list[str]:
    """Names of the packaged scenarios (lake, box, imazu-01 ... imazu-22, ...)."""
    root = resources.files("oodsim.world.scenarios")
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml"))


def _resolve(name_or_path: str) -> tuple[str, str]:
    if name_or_path in builtin_scenarios():
        res = resources.files("oodsim.world.scenarios").joinpath(f"{name_or_path}.toml")
        return f"scenarios/{name_or_path}.toml", res.read_text(encoding="utf-8")
    path = Path(name_or_path)
    if path.suffix != ".toml" and not path.exists():
        raise UserError(f"unknown scenario {name_or_path!r}: expected a built-in name "
                        f"({', '.join(builtin_scenarios()[:4])}, ...) or a path to a .toml file")
    try:
        return str(path), path.read_text(encoding="utf-8")
    except OSError as exc:
        raise UserError(f"{path}: cannot read scenario: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise UserError(f"{path}: not a text file (expected TOML)") from None


class _Fields:
    """Typed access to one TOML table with errors that name the file, the entity and the field."""

    def __init__(self, src: str, where: str, table: dict):
        self.src, self.where, self.table = src, where, table

    def fail(self, key: str, expected: str):
        got = self.table.get(key, None)
        shown = "missing" if key not in self.table else f"got {got!r}"
        raise UserError(f"{self.src}: {self.where}: field '{key}': expected {expected} ({shown})")

    def number(self, key, default=None, lo=None, hi=None):
        if key not in self.table:
            if default is None:
                self.fail(key, "a number")
            return default
        v = self.table[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
            self.fail(key, "a number")
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            self.fail(key, f"a number in [{lo}, {hi}]")
        return float(v)

    def string(self, key, default=None, choices=None):
        if key not in self.table:
            if default is None:
                self.fail(key, "a string" + (f" (one of {', '.join(choices)})" if choices else ""))
            return default
        v = self.table[key]
        if not isinstance(v, str) or (choices and v not in choices):
            self.fail(key, f"one of {', '.join(choices)}" if choices else "a string")
        return v

    def point(self, key):
        v = self.table.get(key)
        if v is None:
            return None
        if (not isinstance(v, list) or len(v) != 2
                or not all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in v)):
            self.fail(key, "[x, y] in yards")
        return (float(v[0]), float(v[1]))

    def unknown(self, allowed):
        extra = sorted(set(self.table) - set(allowed))
        if extra:
            raise UserError(f"{self.src}: {self.where}: unknown field '{extra[0]}' "
                            f"(allowed: {', '.join(sorted(allowed))})")


ENTITY_FIELDS = ("id", "class", "x", "y", "z", "heading", "speed", "behavior", "goal", "random", "target",
                 *TURN_FIELDS)
COMMAND_FIELDS = ("t", "entity", "order", "on", "target")
SCENARIO_FIELDS = ("name", "world", "chart", "duration", "seed", "area", "rules", "description", "guidance",
                   "avoidance", "engines")


def load_scenario(name_or_path: str, seed: int | None = None, duration: float | None = None) -> Scenario:
    """Load and validate a scenario; `seed`/`duration` override the file's values."""
    src, text = _resolve(name_or_path)
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"{src}: not valid TOML: {exc}") from None
    head = _Fields(src, "[scenario]", doc.get("scenario", {}))
    if "scenario" not in doc:
        raise UserError(f"{src}: missing [scenario] table")
    head.unknown(SCENARIO_FIELDS)
    world = head.string("world", choices=WORLDS)
    chart = None
    if world == "lake" or "chart" in head.table:
        chart_name = head.string("chart", default="roys_lake")
        if not Path(chart_name).is_absolute() and chart_name.endswith(".geojson") and src != "<builtin>":
            candidate = Path(src).parent / chart_name
            chart_name = str(candidate) if candidate.exists() else chart_name
        chart = load_chart(chart_name)
    area = None
    if world == "box":
        a = head.table.get("area")
        if (not isinstance(a, list) or len(a) != 4
                or not all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in a)
                or not (a[0] < a[2] and a[1] < a[3])):
            head.fail("area", "[xmin, ymin, xmax, ymax] in yards with xmin < xmax, ymin < ymax")
        area = tuple(float(c) for c in a)
    rules = head.table.get("rules", [])
    if not isinstance(rules, list) or not all(isinstance(r, str) for r in rules):
        head.fail("rules", "a list of .clp file paths")
    rules = [str((Path(src).parent / r) if not Path(r).is_absolute() and Path(src).exists() else r)
             for r in rules]
    scen_seed = int(head.number("seed", default=1)) if seed is None else int(seed)
    rng = np.random.default_rng(scen_seed)
    entities = [_entity(src, i, e, chart, rng) for i, e in enumerate(_array(doc, "entity", src))]
    if not any(e.cls in SURFACE_CLASSES for e in entities):
        raise UserError(f"{src}: no [[entity]] ship entries (expected at least one ship: "
                        f"{', '.join(SURFACE_CLASSES)})")
    ids = [e.id for e in entities]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise UserError(f"{src}: entity id '{dup[0]}' is used twice (ids must be unique)")
    classes = {e.id: e.cls for e in entities}
    for i, e in enumerate(entities):
        if e.target is not None and classes.get(e.target) not in SURFACE_CLASSES:
            raise UserError(f"{src}: entity #{i + 1} '{e.id}': field 'target': expected the id of a ship in "
                            f"this scenario ({', '.join(k for k, c in classes.items() if c in SURFACE_CLASSES)}) "
                            f"(got {e.target!r})")
    _place_random(src, doc, entities, chart, rng)
    commands = [_command(src, i, c, classes) for i, c in enumerate(_array(doc, "command", src))]
    dur = head.number("duration", default=3600.0, lo=1.0) if duration is None else float(duration)
    avoidance = head.string("avoidance", choices=AVOIDANCE) if "avoidance" in head.table else None
    return Scenario(name=head.string("name", default=Path(src).stem), world=world, duration=dur,
                    seed=scen_seed, entities=entities, commands=commands, chart=chart, area=area,
                    rules=rules, source=src, guidance=head.string("guidance", default="tail-chase", choices=GUIDANCE),
                    avoidance=avoidance, engines=head.string("engines", default="shared", choices=ENGINES))


def _array(doc, key, src):
    arr = doc.get(key, [])
    if not isinstance(arr, list) or not all(isinstance(e, dict) for e in arr):
        raise UserError(f"{src}: '{key}' must be an array of tables ([[{key}]])")
    return arr


def _entity(src, i, table, chart, rng) -> EntitySpec:
    label = f"entity #{i + 1}" + (f" '{table['id']}'" if isinstance(table.get("id"), str) else "")
    f = _Fields(src, label, table)
    f.unknown(ENTITY_FIELDS)
    ident = f.string("id")
    cls = f.string("class", choices=ALL_CLASSES)
    if cls == "SAM":
        f.fail("class", f"one of {', '.join(SURFACE_CLASSES + AIR_ENTITY_CLASSES)} (a SAM is created by a "
               "`fire` command, not placed)")
    air = cls in AIR_ENTITY_CLASSES
    random = table.get("random", False)
    if not isinstance(random, bool) or (random and air):
        f.fail("random", "true or false (false for air entities)")
    x = f.number("x", default=np.nan if random else None)
    y = f.number("y", default=np.nan if random else None)
    heading = f.number("heading", default=float(rng.uniform(0, 360)) if random else None, lo=0, hi=360)
    if air:
        from ..dynamics.air import load_air_class

        vmax = load_air_class(cls).max_speed_kts
    else:
        from ..shipclass import load_class

        vmax = load_class(cls).max_speed_kts
    speed = f.number("speed", lo=0.0, hi=vmax)
    z = f.number("z", default=0.0, lo=0.0) if air else f.number("z", default=0.0)
    target = table.get("target")
    if target is not None and (cls != "AIR" or not isinstance(target, str)):
        f.fail("target", "a ship id, on AIR entities only")
    behavior = f.string("behavior", default="ood", choices=BEHAVIORS)
    if air and behavior == "port-turn":
        f.fail("behavior", "ood or fixed for air entities")
    spec = EntitySpec(id=ident, cls=cls, x=x, y=y, z=z, heading=heading % 360.0,
                      speed=speed, behavior=behavior, goal=f.point("goal"), target=target, **_turn(f, behavior))
    if chart is not None and not random and not air:
        if not bool(chart.is_water(np.array([x]), np.array([y]))[0]):
            raise UserError(f"{src}: {label}: field 'x'/'y': ({x:.0f}, {y:.0f}) yd is on land in chart "
                            f"'{chart.name}' (expected a position in the water)")
    return spec


def _turn(f: _Fields, behavior: str) -> dict:
    """turn_at / turn_range / turn_deg: required (a trigger and an angle in (0, 180]) for port-turn only."""
    given = [k for k in TURN_FIELDS if k in f.table]
    if behavior != "port-turn":
        if given:
            f.fail(given[0], "no value unless behavior = \"port-turn\"")
        return {}
    if "turn_at" not in f.table and "turn_range" not in f.table:
        f.fail("turn_at", "a time in s (or turn_range in yd) for behavior = \"port-turn\"")
    deg = f.number("turn_deg", lo=0.0, hi=180.0)
    if deg <= 0.0:
        f.fail("turn_deg", "degrees to port in (0, 180]")
    at = f.number("turn_at", lo=0.0) if "turn_at" in f.table else None
    rng = f.number("turn_range", lo=0.0) if "turn_range" in f.table else None
    return {"turn_at": at, "turn_range": rng, "turn_deg": deg}


def _place_random(src, doc, entities, chart, rng):
    """Random start positions in water, clear of the shore and of each other (seeded)."""
    from ..sensing.shore import shore_ahead

    todo = [e for e in entities if np.isnan(e.x)]
    if not todo:
        return
    if chart is None:
        raise UserError(f"{src}: entity '{todo[0].id}': field 'random': random placement needs a chart")
    xmin, ymin, xmax, ymax = chart.bounds
    placed = [(e.x, e.y) for e in entities if not np.isnan(e.x)]
    for e in todo:
        for _ in range(20000):
            x, y = rng.uniform(xmin, xmax), rng.uniform(ymin, ymax)
            if not chart.is_water(np.array([x]), np.array([y]))[0]:
                continue
            sh = shore_ahead(np.array([x]), np.array([y]), np.array([e.heading]), chart)
            if sh.nearest_yd[0] < MIN_START_SHORE_YD or sh.ahead_range_yd[0] < 2 * MIN_START_SHORE_YD:
                continue
            if any(np.hypot(x - px, y - py) < MIN_START_SEPARATION_YD for px, py in placed):
                continue
            e.x, e.y = float(x), float(y)
            placed.append((e.x, e.y))
            break
        else:
            raise UserError(f"{src}: entity '{e.id}': no free random start position in chart '{chart.name}'")


def check_command(classes: dict, entity, order, on=None, target=None) -> str | None:
    """What is wrong with a command (None if nothing): `classes` maps entity id -> class."""
    if order not in COMMAND_ORDERS:
        return f"unknown order {order!r}; expected one of {', '.join(COMMAND_ORDERS)}"
    takers, refs = COMMAND_ORDERS[order]
    if entity not in classes:
        return f"unknown entity {entity!r}; expected one of {', '.join(classes)}"
    if classes[entity] not in takers:
        return f"order {order!r} is for a {' or '.join(takers)} entity; {entity} is a {classes[entity]}"
    for ref in (on, target):
        if ref is None:
            continue
        if ref not in classes or classes[ref] not in refs:
            ok = [k for k, c in classes.items() if c in refs]
            return (f"{order!r} cannot refer to {ref!r}; expected one of {', '.join(ok)}" if ok
                    else f"{order!r} takes no 'on'/'target' (got {ref!r})")
    return None


def _command(src, i, table, classes) -> CommandSpec:
    f = _Fields(src, f"command #{i + 1}", table)
    f.unknown(COMMAND_FIELDS)
    ent = f.string("entity")
    if ent not in classes:
        f.fail("entity", f"the id of an entity in this scenario ({', '.join(classes)})")
    order = f.string("order", choices=tuple(COMMAND_ORDERS))
    on, target = table.get("on"), table.get("target")
    for key, v in (("on", on), ("target", target)):
        if v is not None and not isinstance(v, str):
            f.fail(key, "an entity id")
    problem = check_command(classes, ent, order, on, target)
    if problem:
        raise UserError(f"{src}: command #{i + 1}: {problem}")
    return CommandSpec(t=f.number("t", lo=0.0), entity=ent, order=order, on=on, target=target)
