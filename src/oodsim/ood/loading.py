"""Rule files into a CLIPS environment: which files a world loads, in what order, and what went wrong.

CLIPS prints its load errors; `Capture` takes them (and whatever rules print) off CLIPS's routers,
and `RuleLoader` turns them into `RuleProblem`s naming the file and line, as a person edits them.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import clips

from ..errors import UserError
from ..shipclass import SHIP_CLASSES, load_class

RULES_DIR = Path(__file__).resolve().parent / "rules"
TEMPLATE_FILE = "templates.clp"
WORLD_RULE_FILES: dict[str, tuple[str, ...]] = {
    "open": ("collision.clp", "shoreline.clp", "zones.clp", "transit.clp"),
    "lake": ("collision.clp", "shoreline.clp", "zones.clp", "transit.clp"),
    "box": ("box.clp", "collision.clp", "transit.clp"),  # collision.clp only with avoidance="colreg"
}
AIR_RULE_FILES = ("air.clp", "helo.clp", "missile.clp")  # always in the box world; elsewhere with air=True
AVOIDANCE = ("table", "colreg")
_PROBLEM_RE = re.compile(r"\[([A-Z]+[0-9]+)\]\s+(.*?), Line (\d+):\s+(.*?)(?:\n\s*\n|\Z)", re.S)


def world_rule_files(world: str, avoidance: str | None = None, air: bool = False) -> tuple[str, ...]:
    """Built-in rule files of a world, in load order (box: the crude table or COLREG; air rules)."""
    files = WORLD_RULE_FILES[world]
    if world == "box":
        if (avoidance or "table") == "table":
            files = tuple(f for f in files if f != "collision.clp")
        air = True
    if air:
        files = files[:-1] + AIR_RULE_FILES + files[-1:]  # transit stays last
    return files


@dataclass(frozen=True)
class RuleProblem:
    """A CLIPS error found while loading a rule file."""

    file: str
    line: int | None
    message: str

    def __str__(self) -> str:
        where = f"{self.file}, line {self.line}" if self.line is not None else self.file
        return f"{where}: {self.message}"


class Capture(clips.Router):
    """Collects what CLIPS writes (errors, warnings, printout) instead of printing or logging it."""

    def __init__(self):
        super().__init__("oodsim-capture", 35)
        self.errors: list[str] = []
        self.output: list[str] = []
        self.fire_hook = None  # OODEngine.trace: called with each "FIRE ..." line of (watch rules)
        self._line = ""

    def query(self, name: str) -> bool:
        return name in ("stderr", "stdwrn", "stdout")

    def write(self, name: str, message: str):
        if self.fire_hook is not None and name == "stdout":  # tracing: whole lines, FIRE ones to the hook
            self._line += message
            if "\n" not in message:
                return
            *lines, self._line = self._line.split("\n")
            for ln in lines:
                if ln.startswith("FIRE "):
                    self.fire_hook(ln)
                else:
                    self.output.append(ln + "\n")
            return
        (self.output if name == "stdout" else self.errors).append(message)
        if len(self.output) > 20000:
            del self.output[:10000]

    @classmethod
    def install(cls, env: clips.Environment) -> "Capture":
        """A capture on `env`, in place of clipspy's logging router."""
        cap = cls()
        env.add_router(cap)
        for r in list(env.routers()):
            if r.name == "python-logging-router":  # our capture replaces logging of CLIPS output
                r.delete()
        return cap


def _problems(text: str, shown: dict[str, str]) -> list[RuleProblem]:
    """Parse CLIPS error text ("[ID] file, Line N: message ... ERROR: ...") into problems."""
    out = []
    for m in _PROBLEM_RE.finditer(text):
        fname = shown.get(m.group(2), m.group(2))
        msg = " ".join(m.group(4).split())
        out.append(RuleProblem(fname, int(m.group(3)), f"{msg} [{m.group(1)}]"))
    if not out and text.strip():
        first = " ".join(text.strip().split("\n\n")[0].split())
        out.append(RuleProblem(next(iter(shown.values()), "?"), None, first))
    return out


def class_defaults() -> str:
    """deffacts of a class-default fact per order a class file names in [air_ops] default_for."""
    facts = [f"(class-default (order {o}) (class {c}))" for c in SHIP_CLASSES for o in load_class(c).default_for]
    return "(deffacts class-defaults \"Orders that go to a class when no ship is named (class files).\"\n  " + \
        "\n  ".join(facts) + ")"


class RuleLoader:
    """Loads .clp files into one environment and remembers which file (last) defined each rule."""

    def __init__(self, env: clips.Environment, cap: Capture):
        self.env, self.cap = env, cap
        self.rule_files: dict[str, str] = {}  # rule name -> file that (last) defined it
        self.loaded_files: list[str] = []

    def load(self, path: Path, shown: str, raise_errors: bool = True) -> list[RuleProblem]:
        """Load one .clp file; CLIPS errors become UserError naming the file and line."""
        if not path.is_file():
            prob = [RuleProblem(shown, None, "rule file not found")]
            if raise_errors:
                raise UserError(str(prob[0]))
            return prob
        before = {r.name for r in self.env.rules()}
        self.cap.errors.clear()
        failed = False
        try:
            self.env.load(str(path))
        except clips.CLIPSError:
            failed = True
        text = "".join(self.cap.errors)
        self.cap.errors.clear()
        probs = _problems(text, {str(path): shown}) if failed else []
        if failed and not probs:
            probs = [RuleProblem(shown, None, "CLIPS could not load the file")]
        self._track_rule_files(before, shown)
        self.loaded_files.append(shown)
        if probs and raise_errors:
            more = f" (and {len(probs) - 1} more)" if len(probs) > 1 else ""
            raise UserError(f"{probs[0]}{more}")
        return probs

    def _track_rule_files(self, before: set[str], shown: str):
        text_cache = None
        for r in self.env.rules():
            if r.name not in before:
                self.rule_files[r.name] = shown
            elif self.rule_files.get(r.name) != shown:
                # redefined by a later file? CLIPS keeps one rule per name; check its source text
                if text_cache is None:
                    try:
                        text_cache = Path(shown).read_text(errors="replace") if Path(shown).is_file() \
                            else (RULES_DIR / shown).read_text(errors="replace")
                    except OSError:
                        text_cache = ""
                if re.search(r"\(defrule\s+(MAIN::)?" + re.escape(r.name) + r"[\s\"]", text_cache):
                    self.rule_files[r.name] = shown

    def load_world(self, world: str, avoidance: str | None, air: bool, builtin: bool, extra_rule_files,
                   globals_: dict[str, float]) -> dict[str, str]:
        """Templates, the parameters as defglobals, the world's built-in files, then the user's; the
        built-in rules' text (name -> text; empty without built-ins)."""
        self.load(RULES_DIR / TEMPLATE_FILE, TEMPLATE_FILE)
        for name, value in globals_.items():
            self.env.build(f"(defglobal ?*{name}* = {value!r})")
        files = world_rule_files(world, avoidance, air)
        if set(AIR_RULE_FILES) & set(files):
            self.env.build(class_defaults())  # the helicopter's commands read them
        if builtin:
            for fname in files:
                self.load(RULES_DIR / fname, fname)
        builtin_rules = {r.name: str(r) for r in self.env.rules()} if builtin else {}
        for p in extra_rule_files:
            self.load(Path(p), str(p))
        return builtin_rules
