"""Stress families for `oodsim eval`: seeded scenarios nobody tuned the OOD for (issue 18).

Each family turns a seed (and a variant: an Imazu case, a non-cooperation kind) into a scenario file
and says how a finished run is scored.  `family(name)` gives the family of a CLI name or None.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ...errors import UserError
from ..imazu import N_CASES, parse_cases
from . import imazu_random, lake, noncoop
from .scenario_text import scenario_text

LAKE_SHIPS = (2, 8)  # lake-N: N ships, in this range (the chart holds 8 random starts 2,500 yd apart)


@dataclass(frozen=True)
class Family:
    """A family: CLI name, --help line, default hours, whether runs stop at own ship's goal, variants."""

    name: str
    help: str
    hours: float
    stop_at_goal: bool
    world: str
    variants: tuple  # run i takes variants[i % len]: Imazu cases, non-cooperation kinds, or (None,)
    min_distance_yd: float | None = None  # own-ship families: the pass mark to every target
    check_first: bool = False  # ... and whether the first course change must be COLREG-correct

    def draw(self, variant, seed: int) -> dict:
        """The seeded plan of one run: own ship (or None), the other ships, the family's parameters."""
        if self.name == "imazu-random":
            return imazu_random.draw(variant, seed, self.hours * 3600.0)
        if self.name == "noncoop":
            return noncoop.draw(variant, seed)
        if self.name == "abreast":
            return lake.abreast(seed)
        return lake.lake_ships(int(self.name.split("-")[1]), seed)

    def build(self, variant, seed: int, seconds: float, own_behavior: str = "ood") -> tuple[str, dict]:
        """(scenario TOML text, plan) of one run."""
        plan = self.draw(variant, seed)
        return scenario_text(self.name, self.world, plan, seconds, seed, own_behavior), plan

    def with_variants(self, text: str | None) -> "Family":
        """This family restricted to `--cases` (Imazu case numbers, or non-cooperation kinds)."""
        if text is None:
            return self
        if self.name == "imazu-random":
            return Family(**{**vars(self), "variants": tuple(parse_cases(text))})
        if self.name == "noncoop":
            kinds = tuple(k.strip() for k in text.split(","))
            bad = [k for k in kinds if k not in noncoop.KINDS]
            if bad or not kinds:
                raise UserError(f"--cases: {bad[0] if bad else text!r} is not a noncoop kind "
                                f"(expected some of {','.join(noncoop.KINDS)})")
            return Family(**{**vars(self), "variants": kinds})
        raise UserError("--cases: only with `oodsim eval imazu`, `imazu-random` or `noncoop`")


FAMILIES = {
    "imazu-random": Family("imazu-random", "the 22 Imazu cases rotated, moved, speeds 10-25 kt, CPA in 10-30 min; "
                           "pass: own ship >= 1,000 yd from every target and a COLREG-correct first course change",
                           2.0, True, "open", tuple(range(1, N_CASES + 1)), 1000.0, True),
    "noncoop": Family("noncoop", "one target that holds on as give-way vessel (crossing from port, overtaking) or "
                      "turns to port into own ship; pass: own ship >= 500 yd from her", 2.0, True, "open",
                      noncoop.KINDS, 500.0),
    "abreast": Family("abreast", "two ships abreast 200-600 yd apart heading for a shore 2,000-5,000 yd ahead, "
                      "anywhere on the lake; pass: no collision, no grounding", 0.5, False, "lake", (None,)),
}
_LAKE_N = re.compile(r"^lake-(\d+)$")


def family(name: str) -> Family | None:
    """The family of a CLI name (imazu-random, noncoop, abreast, lake-N), None for any other name."""
    if name in FAMILIES:
        return FAMILIES[name]
    m = _LAKE_N.match(name)
    if not m:
        return None
    n = int(m.group(1))
    if not LAKE_SHIPS[0] <= n <= LAKE_SHIPS[1]:
        raise UserError(f"{name}: lake-N takes {LAKE_SHIPS[0]} to {LAKE_SHIPS[1]} ships (got {n})")
    return Family(name, f"{n} ships at random starts in the lake", 1.0, False, "lake", (None,))


def describe() -> str:
    """The families for --help."""
    rows = [f"lake-N (N = {LAKE_SHIPS[0]}..{LAKE_SHIPS[1]}, e.g. lake-3, lake-5): N OOD ships (CG, CV, AOR, then random "
            "classes) at seeded random starts in open water of the lake; scored like `lake`"]
    rows += [f"{f.name}: {f.help}" for f in FAMILIES.values()]
    return "; ".join(rows)
