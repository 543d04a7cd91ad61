"""`oodsim rules check|list` and `oodsim console SCENARIO`: the knowledge engineer's workbench."""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

from ..errors import UserError

WORLDS = ("lake", "open", "box")


def register(sub) -> None:
    r = sub.add_parser("rules", help="check user rule files, list every rule with its file and salience",
                       description="Work with CLIPS rule files: check them against oodsim's fact templates "
                       "and built-in rules, or list the rules an OOD would run.")
    actions = r.add_subparsers(dest="rules_action", metavar="ACTION")
    actions.required = True

    c = actions.add_parser("check", help="load rule files into a fresh engine and report every problem",
                           description="Load FILE.clp ... after the templates (and the world's built-in rules, "
                           "so overrides and references resolve). Each problem is printed as "
                           "`FILE, line N: CLIPS's message [ID]`; exit 2 on any, else `ok: N rules`. "
                           "A rule or deffunction that joins the facts of two own ships (independent minds: "
                           "an OOD reads her own facts and her contacts, never another ship's encounter, "
                           "intent or order) gets `FILE, line N: warning: ...`; warnings leave the exit code 0.",
                           formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    c.add_argument("files", nargs="*", metavar="FILE.clp")
    c.add_argument("--builtin", action="store_true",
                   help="also print the independent-minds warnings of the world's built-in rule files")
    _engine_arguments(c)
    c.set_defaults(func=check)

    ls = actions.add_parser("list", help="every rule with its file, salience (module) and one-line comment",
                            description="Print every rule of a world's OOD (plus FILE.clp ... loaded last) "
                            "with the file that defined it, its salience and its doc string.",
                            formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    ls.add_argument("files", nargs="*", metavar="FILE.clp")
    _engine_arguments(ls)
    ls.add_argument("--json", action="store_true", help="one JSON list instead of a table")
    ls.set_defaults(func=list_rules)

    k = sub.add_parser("console", help="run a scenario with a CLIPS prompt on this terminal",
                       description="Run SCENARIO with a CLIPS-style prompt (stdin/stdout only; nothing is "
                       "served on the network). CLIPS expressions such as (facts), (agenda), (rules), "
                       '(assert ...), (retract N), (load "file.clp"), (ppdefrule name) go to the engine; '
                       "the words step [N], run [S], resume, pause, orders, status, help and quit drive "
                       "the clock. Orders print as they are given.",
                       formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    k.add_argument("scenario", help="built-in name (lake, box, imazu-01 ...) or a .toml path")
    k.add_argument("--rules", action="append", default=[], metavar="FILE.clp",
                   help="extra rule file loaded after the built-in rules (repeatable)")
    k.add_argument("--no-builtin-rules", action="store_true", help="start from the fact templates alone")
    k.add_argument("--seed", type=int, default=None, help="random seed (default: the scenario's)")
    k.add_argument("--duration", type=float, default=None, help="where resume stops (default: the scenario's)")
    k.add_argument("--rate", type=float, default=1.0, help="resume: simulated seconds per wall second")
    k.add_argument("--decision-hz", type=float, default=10.0, help="OOD decision cycles per simulated second")
    k.add_argument("--physics-hz", type=float, default=10.0, help="physics steps per simulated second")
    k.set_defaults(func=console)


def _engine_arguments(p) -> None:
    p.add_argument("--world", choices=WORLDS, default="lake", help="whose built-in rules to load first")
    p.add_argument("--air", action="store_true", help="with lake/open: the air rules too (helo, missile)")
    p.add_argument("--no-builtin-rules", action="store_true", help="the fact templates alone")


def _engine(args, files=()):
    from ..ood.engine import OODEngine

    return OODEngine(world=args.world, extra_rule_files=files, builtin=not args.no_builtin_rules, air=args.air)


def _mind_warnings(args) -> list:
    """Independent-minds warnings of the user files (and with --builtin of the built-in files)."""
    from ..ood.engine import RULES_DIR, TEMPLATE_FILE, world_rule_files
    from .minds import check_minds_files

    names = [TEMPLATE_FILE] + ([] if args.no_builtin_rules else list(world_rule_files(args.world, air=args.air)))
    return check_minds_files(args.files, [RULES_DIR / n for n in names], args.builtin)


def check(args) -> int:
    from ..ood.engine import check_rule_files

    if not args.files and not args.builtin:
        raise UserError("rules check: expected FILE.clp ... or --builtin")
    probs = check_rule_files(args.files, world=args.world, builtin=not args.no_builtin_rules)
    if probs:
        templates = None
        for p in probs:
            hint = ""
            if "Syntax Error" in p.message and p.line is not None:
                if templates is None:
                    templates = {str(t) for t in _engine(args).eval("(get-deftemplate-list)")}
                hint = _unknown_template_hint(p.file, p.line, templates)
            print(f"{p}{hint}")
        print(f"{len(probs)} problem{'s' if len(probs) != 1 else ''} in "
              f"{len({p.file for p in probs})} of {len(args.files)} file{'s' if len(args.files) != 1 else ''}")
        return 2
    warnings = _mind_warnings(args)
    for w in warnings:
        print(w)
    if not args.files:
        print(f"ok: built-in rules of the {args.world} world; {len(warnings)} independent-minds "
              f"warning{'s' if len(warnings) != 1 else ''}")
        return 0
    eng = _engine(args, args.files)  # as a run would load them (with --air: the air rules too)
    builtin = {} if args.no_builtin_rules else dict(_engine(args).rules())
    files = set(args.files)
    mine = [(n, f) for n, f in eng.rules() if f in files]
    replaced = [n for n, _ in mine if n in builtin]
    note = f"; replacing built-in {', '.join(f'{n} ({builtin[n]})' for n in replaced)}" if replaced else ""
    print(f"ok: {len(mine)} rule{'s' if len(mine) != 1 else ''} in {', '.join(args.files)}{note}")
    return 0


_LHS_WORDS = {"not", "and", "or", "logical", "exists", "forall", "declare", "test", "object"}
_PATTERN_RE = re.compile(r"\(\s*([A-Za-z][\w\-]*)\s+\(")


def _unknown_template_hint(path: str, line: int, templates: set[str]) -> str:
    """" (unknown template 'x')" when the defrule at `line` has a pattern (x (slot ...)) of no template."""
    try:
        lines = Path(path).read_text(errors="replace").splitlines()
    except OSError:
        return ""
    start = max((i for i in range(min(line, len(lines))) if "(defrule" in lines[i]), default=None)
    if start is None:
        return ""
    text = "\n".join(lines[start:line + 1])
    lhs = text.split("=>")[0].split("(defrule", 1)[1]
    unknown = [m.group(1) for m in _PATTERN_RE.finditer(lhs)
               if m.group(1) not in templates and m.group(1) not in _LHS_WORDS]
    return f" (unknown template '{unknown[0]}'?)" if unknown else ""


def list_rules(args) -> int:
    table = _engine(args, args.files).rule_table()
    if args.json:
        print(json.dumps([{"rule": r.name, "file": r.file, "module": r.module, "salience": r.salience,
                           "salience_expr": r.salience_expr, "comment": r.comment} for r in table]))
        return 0
    modules = any(r.module != "MAIN" for r in table)

    def sal(r):
        value = "?" if r.salience is None else str(r.salience)
        shown = value if r.salience_expr in (value, "0") else f"{value} ({r.salience_expr})"
        return f"{r.module} {shown}" if modules else shown

    rows = [("RULE", "FILE", "MODULE SALIENCE" if modules else "SALIENCE", "COMMENT")]
    rows += [(r.name, r.file, sal(r), r.comment) for r in table]
    w = [max(len(row[i]) for row in rows) for i in range(3)]
    for row in rows:
        print(f"{row[0]:<{w[0]}}  {row[1]:<{w[1]}}  {row[2]:<{w[2]}}  {row[3]}".rstrip())
    return 0


def console(args) -> int:
    from ..sim.simulation import SimOptions, Simulation
    from ..world.scenario import load_scenario
    from .console import Console

    for name in ("rate", "decision_hz", "physics_hz"):
        if not getattr(args, name) > 0:
            raise UserError(f"--{name.replace('_', '-')}: {getattr(args, name):g} is not allowed; expected a number > 0")
    scenario = load_scenario(args.scenario, seed=args.seed, duration=args.duration)
    sim = Simulation(scenario, SimOptions(decision_hz=args.decision_hz, physics_hz=args.physics_hz,
                                          rule_files=tuple(args.rules), builtin_rules=not args.no_builtin_rules,
                                          engines="shared"))  # (the prompt is one CLIPS environment)
    con = Console(sim, rate=args.rate)
    con.banner()
    return con.loop()
