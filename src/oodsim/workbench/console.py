"""`oodsim console`: a CLIPS-style prompt on a running scenario (local terminal only, stdin/stdout).

CLIPS expressions go to the simulation's engine (through `OODEngine.console_eval`); console words
drive the clock: pause, step [N] (decision cycles), run [S] / resume (simulated seconds), orders,
status, help, quit.  Orders print as they are given.
"""

from __future__ import annotations

import re
import sys
import threading
import time

from ..errors import UserError

PROMPT = "CLIPS> "
WORDS = {
    "step [N]": "run N decision cycles (default 1), then stop",
    "run [S]": "run S simulated seconds as fast as possible (no S: like resume)",
    "resume": "run on in the background at --rate simulated seconds per second, to the scenario's end",
    "pause": "stop the background run",
    "orders": "the latest order of each ship, with the rules and why",
    "status": "time, state and every ship's position, heading and speed",
    "help": "this list",
    "quit": "leave (also `exit`, `(exit)` or end of input)",
}
_LOAD_RE = re.compile(r'^\(\s*load\*?\s+"?([^"()]+?)"?\s*\)$', re.S)
_BARE_RE = re.compile(r"^\(\s*(reset|clear|exit)\s*\)$")


def split_expressions(text: str) -> tuple[list[str], str]:
    """Top-level expressions and words in `text`, and the unfinished rest (open parenthesis)."""
    out, depth, start, i, n = [], 0, None, 0, len(text)
    while i < n:
        c = text[i]
        if c == ";":  # comment to the end of the line
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        if c == '"':  # a string: skip to its closing quote
            if start is None:
                start = i
            i += 1
            while i < n and text[i] != '"':
                i += 2 if text[i] == "\\" else 1
            if i >= n:
                return out, text[start:]
        elif c == "(":
            if start is None:
                start = i
            depth += 1
        elif c == ")":
            depth -= 1
            if depth <= 0:
                out.append(text[start:i + 1].strip() if start is not None else ")")
                depth, start = 0, None
        elif c.isspace():
            if depth == 0 and start is not None:
                out.append(text[start:i].strip())
                start = None
        elif start is None:
            start = i
        i += 1
    if start is not None and depth == 0:
        out.append(text[start:].strip())
        return out, ""
    return out, (text[start:] if start is not None else "")


class Console:
    """The prompt's state: the simulation, a lock shared with the background run, the latest orders."""

    def __init__(self, sim, out=None, rate: float = 1.0):
        self.sim = sim
        self.out = out or sys.stdout
        self.rate = rate
        self.lock = threading.RLock()  # one thread at a time in the simulation and its engine
        self._say_lock = threading.Lock()
        self.latest: dict[str, dict] = {}
        self._runner: threading.Thread | None = None
        self._stop = threading.Event()
        sim.observers.append(self)

    # -- observer: orders and incidents print as they happen ------------------------------------
    def on_event(self, sim, rec: dict) -> None:
        kind = rec.get("kind")
        if kind == "order":
            self.latest[rec["entity"]] = rec
            self.say(self.format_order(rec))
        elif kind not in ("command", "start"):
            extra = f" with {rec['other']}" if "other" in rec else ""
            why = f": {rec['why']}" if rec.get("why") else ""
            self.say(f"[t={rec.get('t', sim.t):.1f} s] {rec.get('entity', '')} {str(kind).upper()}{extra}{why}")

    def on_step(self, sim) -> None:
        for line in sim.engine.drain_output():  # what rules printed (printout t ...)
            self.say(line)

    @staticmethod
    def format_order(rec: dict) -> str:
        parts = []
        if rec.get("heading") != rec.get("prev_heading"):
            parts.append(f"steer {rec['heading']:05.1f} (was {rec['prev_heading']:05.1f})")
        if rec.get("speed") != rec.get("prev_speed"):
            parts.append(f"speed {rec['speed']:g} kt (was {rec['prev_speed']:g})")
        rules = ", ".join(rec.get("rules", []))
        return (f"[t={rec['t']:.1f} s] {rec['entity']}: {'; '.join(parts) or 'order'} — {rec.get('why', '')}"
                f" [{rules}]")

    def say(self, text: str) -> None:
        with self._say_lock:
            self.out.write(text + "\n")
            self.out.flush()

    # -- the clock ------------------------------------------------------------------------------
    @property
    def running(self) -> bool:
        return self._runner is not None and self._runner.is_alive()

    def pause(self, quiet: bool = False) -> None:
        if self.running:
            self._stop.set()
            self._runner.join()
        self._runner = None
        if not quiet:
            self.say(f"paused at t={self.sim.t:.1f} s")

    def step(self, cycles: int) -> None:
        """Run `cycles` decision cycles and stop just before the next one."""
        spd = self.sim.steps_per_decision
        with self.lock:
            for _ in range(cycles):
                self.sim.step()
                while self.sim.k % spd:
                    self.sim.step()
        self.say(f"t={self.sim.t:.1f} s ({cycles} decision cycle{'s' if cycles != 1 else ''})")

    def run_for(self, seconds: float) -> None:
        """Run `seconds` of simulated time at once (as fast as the machine goes)."""
        n = int(round(seconds / self.sim.dt))
        with self.lock:
            for _ in range(n):
                self.sim.step()
        self.say(f"t={self.sim.t:.1f} s")

    def resume(self) -> None:
        """Run on in the background, paced at `rate`, until pause or the scenario's end."""
        end = self.sim.scenario.duration
        if self.sim.t >= end - 1e-9:
            self.say(f"at the scenario's end (t={end:g} s); use run S or step N to go on")
            return
        self._stop.clear()
        self._runner = threading.Thread(target=self._background, args=(end,), daemon=True)
        self.say(f"running from t={self.sim.t:.1f} s at {self.rate:g}x (pause to stop)")
        self._runner.start()

    def _background(self, end: float) -> None:
        sim, t0, w0 = self.sim, self.sim.t, time.perf_counter()
        try:
            while not self._stop.is_set() and sim.t < end - 1e-9:
                with self.lock:
                    sim.step()
                ahead = (sim.t - t0) / self.rate - (time.perf_counter() - w0)
                if ahead > 0:
                    self._stop.wait(ahead)
        except UserError as exc:
            self.say(f"error: {exc}; paused at t={sim.t:.1f} s")
            return
        if sim.t >= end - 1e-9:
            self.say(f"end of scenario at t={sim.t:.1f} s; paused")

    # -- one line of input ----------------------------------------------------------------------
    def handle(self, item: str) -> bool:
        """Do one expression or word; False means quit."""
        if item.startswith("("):
            return self.expression(item)
        word, *rest = item.split()
        word = word.lower()
        try:
            arg = float(rest[0]) if rest else None
        except ValueError:
            self.say(f"{word}: expected a number, got {rest[0]!r}")
            return True
        if word in ("quit", "exit"):
            return False
        if word == "help":
            self.say("CLIPS expressions go to the engine: (facts) (agenda) (rules) (assert ...) (retract N) "
                     '(load "file.clp") (ppdefrule name) ...; console words:')
            for k, v in WORDS.items():
                self.say(f"  {k:<9} {v}")
        elif word == "pause":
            self.pause()
        elif word in ("step", "run", "resume") and self.running:
            self.say("running in the background; pause first")
        elif word == "step":
            if arg is not None and (arg < 1 or arg != int(arg)):
                self.say("step: expected a whole number of decision cycles >= 1")
            else:
                self._guard(self.step, int(arg or 1))
        elif word == "run" and arg is not None:
            if arg <= 0:
                self.say("run: expected simulated seconds > 0")
            else:
                self._guard(self.run_for, arg)
        elif word in ("run", "resume"):
            self.resume()
        elif word == "orders":
            if not self.latest:
                self.say("no orders yet")
            for rec in self.latest.values():
                self.say(self.format_order(rec))
        elif word == "status":
            self.status()
        else:  # a bare CLIPS token, e.g. a global ?*alter*
            return self.expression(item)
        return True

    def _guard(self, fn, arg) -> None:
        try:
            fn(arg)
        except UserError as exc:  # e.g. a user rule failing while it runs
            self.say(f"error: {exc}")

    def expression(self, expr: str) -> bool:
        m = _BARE_RE.match(expr)
        if m and m.group(1) == "exit":
            return False
        with self.lock:
            if m and m.group(1) == "clear":
                self.say("(clear) would remove the fact templates the simulation needs; not done "
                         "(use (reset) to forget facts and memory)")
                return True
            if m and m.group(1) == "reset":
                self.sim.engine.reset()
                self.say("reset: facts and memory forgotten; the next decision cycle asserts the situation again")
                return True
            load = _LOAD_RE.match(expr)
            if load:
                path = load.group(1).strip()
                before = dict(self.sim.engine.rules())
                try:
                    self.sim.engine.load(path)
                except UserError as exc:
                    self.say(str(exc))
                    return True
                mine = [n for n, f in self.sim.engine.rules() if f == path]
                replaced = [n for n in mine if n in before and before[n] != path]
                self.say(f"loaded {path}: {len(mine)} rule{'s' if len(mine) != 1 else ''}"
                         + (f" ({len(replaced)} replacing built-in: {', '.join(replaced)})" if replaced else ""))
                return True
            text, _ok = self.sim.engine.console_eval(expr)
        if text:
            self.say(text)
        return True

    def status(self) -> None:
        sim, f = self.sim, self.sim.fleet
        state = "running" if self.running else "paused"
        self.say(f"t={sim.t:.1f} s of {sim.scenario.duration:g} ({state}); scenario {sim.scenario.name}, "
                 f"world {sim.scenario.world}; {sim.stats.decision_cycles} decision cycles, "
                 f"{sim.stats.orders} orders, {sim.engine.rule_firings} rule firings")
        s = f.state
        for i, sid in enumerate(f.ids):
            self.say(f"  {sid:<8} {f.classes[i]:<4} x {s.x[i]:9.0f} y {s.y[i]:9.0f} yd  heading {s.heading[i]:05.1f}"
                     f" (ordered {s.ordered_heading[i]:05.1f})  {f.speed_kts[i]:4.1f} kt"
                     f" (ordered {s.ordered_speed[i]:4.1f}){'' if f.ood[i] else '  fixed'}")

    # -- the prompt loop ------------------------------------------------------------------------
    def loop(self, read=None) -> int:
        """Read and do lines until quit or end of input; 0."""
        read = read or input
        if sys.stdin.isatty():
            try:
                import readline  # noqa: F401 - line editing and history at a terminal
            except ImportError:  # pragma: no cover
                pass
        pending = ""
        while True:
            try:
                line = read("" if pending else PROMPT)
            except EOFError:
                if not sys.stdin.isatty():
                    self.out.write("\n")
                break
            except KeyboardInterrupt:
                pending = ""
                self.out.write("\n")
                if self.running:
                    self.pause()
                else:
                    self.say("(quit to leave)")
                continue
            if not pending and line.strip() and not line.lstrip().startswith(("(", ";")):
                items = [line.strip()]  # a console word with its argument, or a bare CLIPS token
            else:
                items, pending = split_expressions(pending + line + "\n")
                pending = pending if pending.strip() else ""
            if any(not self.handle(it) for it in items if it):
                break
        self.pause(quiet=True)
        self.say(f"bye at t={self.sim.t:.1f} s")
        return 0

    def banner(self) -> None:
        sc, f = self.sim.scenario, self.sim.fleet
        n_rules = len(self.sim.engine.rules())
        self.say(f"oodsim console: scenario {sc.name} (world {sc.world}), {len(f)} ships "
                 f"({', '.join(f.ids)}), {n_rules} rules; t=0.0 s, paused before the first decision cycle.")
        self.say("CLIPS expressions go to the engine; words: step [N], run [S], resume, pause, orders, "
                 "status, help, quit.")
