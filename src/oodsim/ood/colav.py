"""The avoidance core: scenario-based predictive selection of a manoeuvre, called from the rules.

The rules classify each encounter (COLREG Rules 13-17) and choose the constraints that follow; this
module chooses the manoeuvre, as the thesis's rules called C functions for CPA.  It is the SB-MPC
family of Johansen, Perez and Cristofaro (2016, "Ship collision avoidance and COLREGS compliance
using simulation-based control behavior selection with predictive hazard assessment", IEEE T-ITS
17(12)), as NTNU's colav-simulator uses it: a fixed set of candidate course offsets and speed
factors, each predicted over a horizon with own ship's turning and speed response, every contact on
her observed course and speed, and the chart; the candidate of least cost is ordered.

    H(k) = max_i [ C_coll * R_i(k) + C_colreg * mu_i(k) ] + 0.1 * sum_i R_i(k) + G(k) + f(k) + g(k)
           + E(k)  (for a stop, L: the cheapest way to get under way at the horizon)

R_i: predicted proximity to contact i, sum over the prediction of w(t) * ((d_safe / d)^2 - 1) where
d < d_safe, w(t) = 1 / (1 + t / T_w); mu_i: COLREG penalties set by the rules' roles (a port
alteration where the rules forbid one; crossing ahead of a vessel she must give way to; a small
alteration; for a stand-on vessel that must still hold, leaving her present course); G: the
chart, w(t) * (s_safe / s - 1) where the shore is nearer than s_safe along the first D_g yards of
her path, and a grounding outright; f: the manoeuvre itself (course offset squared, speed lost);
g: changing the last choice (hysteresis, so the order does not chatter between replans: speed given
up costs the whole change, speed taken back a quarter of it, as it is the way back to the nominal),
and a change from the present course short of `alter` at the same speed (Rule 8 b: each alteration
readily apparent); L: a stop puts a passing off, it does not remove it -- from where she will lie
when the stop budget is spent, the least of proximity + G + f over the offsets at the nominal speed,
with the COLREG terms of the contacts her way then still comes near, the contacts where they will be
then, so a stop wins only when the scene will have changed by then (otherwise two ships stopped for
each other stay stopped for ever); the budget counts from the first stop order, so planning again
does not start the wait again.  E: what the manoeuvre leaves her to resume -- from where it has her
at the horizon, the nominal course and speed held for another horizon (straight lines), the worst
proximity w(t) ((d_safe / d)^2 - 1) at a contact's closest approach -- so a course that only
carries the encounter along (beside a vessel that holds on, turning back into her later) costs
what meeting her then does (Rules 8 d, 16: the action leaves her finally past and clear).

Everything is read from own ship's facts and her contacts (what she perceives): never another
ship's intent.  Distances in yards, angles in degrees (radians only inside the kernel), speeds in knots.
The prediction and cost kernels are in ood/colav_predict.py; this module holds the planner, its
weights, the why and the CLIPS host function.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from functools import lru_cache

import clips
import numpy as np

from ..errors import UserError
from ..shipclass import CLASS_PATH_ENV, load_class
from ..units import KNOT_IN_YDS
from .colav_predict import evaluate

# Role codes the rules pass for a contact (colav-plan's argument pairs: other code).
ROLE_CODES = {
    "monitor": 0,        # no encounter: collision cost only
    "give-way": 1,       # crossing, she is on own starboard side: no port alteration, pass astern
    "head-on": 2,        # meeting: no port alteration (Rule 14)
    "overtaking": 3,     # own ship overtakes: either side, keep clear (Rule 13)
    "stand-on": 4,       # own ship stands on (Rule 17): acting, no port turn for a vessel on her port side
    "close-quarters": 5,  # best action whatever the side (Rules 8, 17 b)
    "hold": 6,           # own ship stands on and must still hold (Rule 17 a i): keep course and speed
}
HOLD_NO_PORT = 7  # hold, for a crossing vessel on her port side: nor turn to port, whatever else she does (Rule 17 c)
OFFSETS_DEG = np.array([-90.0, -75.0, -60.0, -45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0,
                        105.0, 120.0])  # course offsets from the nominal course (+ = starboard)
SPEED_FACTORS = np.array([1.0, 0.5, 0.0])  # of the nominal speed (Johansen et al.: full, half, stop)


@dataclass(frozen=True)
class Weights:
    """Cost weights and scales of the evaluation (dimensionless costs, yards, seconds)."""

    horizon_s: float = 900.0     # prediction horizon (the risk test's tcpa-act)
    step_s: float = 5.0          # prediction step
    safe_yd: float = 1200.0      # d_safe: predicted passing distance inside which proximity costs
    weight_time_s: float = 600.0  # T_w: risk at t counts w(t) = 1 / (1 + t / T_w)
    colreg: float = 6.0          # mu: a port alteration the rules forbid, or one not readily apparent
    ahead: float = 3.0           # mu: crossing ahead of a vessel own ship gives way to
    chart: float = 4.0           # G per unit of s_safe / s - 1
    aground: float = 1000.0      # a predicted grounding or hull contact
    offset: float = 1.0          # f: per (offset / 90)^2, port alterations x port_factor
    port_factor: float = 1.5
    speed: float = 1.5           # f: per unit of speed given up (1 - P)
    change: float = 2.0          # g: per (change of offset / 90) and per P given up, a quarter per P taken back (Rule 8 b)
    small_step: float = 1.0      # a course change from the present order short of `alter`, speed kept (Rule 8 b)
    stop_budget_s: float = 600.0  # L: a stop defers a passing by at most this long in all (the long-stop limit)
    hold: float = 3.0            # mu: a stand-on vessel leaving her course (per alter) or slowing (per unit of P) (Rule 17 a i)


def distance_grid(chart, cell: float = 25.0):
    """The chart's distance-to-land raster (yd; 0 on land), built once per chart: (grid, x0, y0, cell)."""
    cached = chart.__dict__.get("_colav_grid")
    if cached is not None:
        return cached
    from scipy.ndimage import distance_transform_edt

    xmin, ymin, xmax, ymax = chart.bounds
    x0, y0 = xmin - 2 * cell, ymin - 2 * cell
    nx = int(math.ceil((xmax - x0) / cell)) + 3
    ny = int(math.ceil((ymax - y0) / cell)) + 3
    gx, gy = np.meshgrid(x0 + (np.arange(nx) + 0.5) * cell, y0 + (np.arange(ny) + 0.5) * cell, indexing="ij")
    water = np.asarray(chart.is_water(gx.ravel(), gy.ravel()), dtype=bool).reshape(nx, ny)
    grid = distance_transform_edt(water) * cell
    out = chart.__dict__["_colav_grid"] = (np.ascontiguousarray(grid, dtype=np.float64), x0, y0, cell)
    return out


_NO_GRID = (np.zeros((0, 0)), 0.0, 0.0, 1.0)


@dataclass
class Choice:
    """The manoeuvre chosen and what it beat, for the order and its why."""

    course: float
    speed: float
    offset: float
    factor: float
    cost: float
    near_yd: float
    near_who: str
    shore_yd: float
    keep_cost: float      # holding the nominal course and speed
    keep_near_yd: float
    other_side: str       # the best candidate turning the other way, as text


def _side(offset: float) -> str:
    return "hold course" if abs(offset) < 1e-9 else f"{abs(offset):.0f}° to {'starboard' if offset > 0 else 'port'}"


def _speed_text(factor: float) -> str:
    return "stop" if factor == 0.0 else ("half speed" if factor < 1.0 else "full speed")


class Planner:
    """colav-plan for one engine: reads own ship's row and her contacts from the frames the engine
    wrote this cycle (her perception), the chart's distance grid, and her class's speed response."""

    def __init__(self, params: dict, chart=None, weights: Weights | None = None):
        self.params = params
        self.weights = weights or Weights()
        self._w = np.array([self.weights.horizon_s, self.weights.step_s, self.weights.safe_yd,
                            self.weights.weight_time_s, self.weights.colreg, self.weights.ahead,
                            self.weights.chart, self.weights.aground, self.weights.offset,
                            self.weights.port_factor, self.weights.speed, self.weights.change,
                            float(params["alter"]), self.weights.small_step, self.weights.hold])
        self.grid = distance_grid(chart) if chart is not None else _NO_GRID
        z = np.zeros(1)
        evaluate(np.zeros(10), 0.0, 0.0, z, z, z, z, z, np.zeros(1, dtype=np.int64), OFFSETS_DEG[:1],
                 SPEED_FACTORS[:1], 0.0, -1.0, *_NO_GRID, self._w, True)  # load the compiled code now
        self.ships = None  # this cycle's ship and contact frames (set by the engine before the rules run)
        self.contacts = None
        self._index = (None, {})
        self.calls = 0
        self.now = 0.0  # the engine's clock, as of the last see()
        self._stopped_since: dict[str, float] = {}

    def see(self, ships, contacts, now: float | None = None) -> None:
        self.ships, self.contacts = ships, contacts
        if now is not None:
            self.now = float(now)

    def _stopped_for(self, own: str, ordered_speed: float) -> float:
        """Seconds own ship has been ordered to stop (0 while she is ordered any way on)."""
        if ordered_speed > 0.05:
            self._stopped_since.pop(own, None)
            return 0.0
        return self.now - self._stopped_since.setdefault(own, self.now)

    def _own_row(self, own: str) -> int | None:
        if self._index[0] is not self.ships.sig:
            self._index = (self.ships.sig, {k[0]: i for i, k in enumerate(self.ships.keys())})
        return self._index[1].get(own)

    def _speed_time(self, cls: str) -> float:
        """Her class's crash-stop head reach / speed (its file's [ood] head_reach_time_s); tcpa_danger / 4
        for a class we have no file for."""
        t = _class_value(cls, "head_reach_time_s")
        return 0.25 * self.params["tcpa_danger"] if t is None else t

    def choose(self, own: str, nominal_course: float, nominal_speed: float, roles: dict[str, str],
               last_offset: float = 0.0, last_factor: float = -1.0,
               situations: dict[str, str] | None = None) -> Choice | None:
        """The least-cost manoeuvre for `own` (None if she is not in this cycle's frames); `situations`
        (other -> "crossing", "overtaking", ...) decide where Rule 17 c forbids a port turn."""
        if self.ships is None:
            return None
        i = self._own_row(own)
        if i is None:
            return None
        s = self.ships.num[i]
        cls = self.ships.sym[i][0]
        td = float(s[8])
        gnct = max(self.params["gnct_min"], self.params["gnct_factor"] * td)
        current = (float(s[4]) - float(nominal_course) + 180.0) % 360.0 - 180.0
        ownv = np.array([s[0], s[1], s[2], s[3], s[13], td, self._speed_time(cls), s[7],
                         1.5 * gnct, 0.4 * gnct, current, float(s[5]) / max(float(nominal_speed), 0.1),
                         self.weights.stop_budget_s - self._stopped_for(own, float(s[5]))])
        names, cx, cy, cvx, cvy, clen, crole = self._contacts(i, float(s[0]), float(s[1]), roles, situations or {})
        self.calls += 1
        grid, x0, y0, cell = self.grid
        offsets = _with_current(OFFSETS_DEG, current)
        cost, near, who, shore = evaluate(ownv, float(nominal_course), float(nominal_speed), cx, cy, cvx, cvy,
                                          clen, crole, offsets, SPEED_FACTORS, float(last_offset),
                                          float(last_factor), grid, x0, y0, cell, self._w, True)
        k = int(np.argmin(cost))
        nf = SPEED_FACTORS.shape[0]
        off, fac = float(offsets[k // nf]), float(SPEED_FACTORS[k % nf])
        keep = int(np.flatnonzero(offsets == 0.0)[0]) * nf
        cand = np.repeat(offsets, nf)
        other = ((cand < 0.0) != (off < 0.0)) & (cand != 0.0)  # the best turning the other way, for the why
        if other.any():
            j = int(np.argmin(np.where(other, cost, np.inf)))
            other_text = (f"{_side(float(offsets[j // nf]))} at {_speed_text(float(SPEED_FACTORS[j % nf]))} "
                          f"(passes {near[j]:,.0f} yd, cost {cost[j]:.2f})")
        else:
            other_text = ""
        return Choice(course=(nominal_course + off) % 360.0, speed=nominal_speed * fac, offset=off, factor=fac,
                      cost=float(cost[k]), near_yd=float(near[k]),
                      near_who=names[who[k]] if who[k] >= 0 else "", shore_yd=float(shore[k]),
                      keep_cost=float(cost[keep]), keep_near_yd=float(near[keep]), other_side=other_text)

    def _contacts(self, i: int, x: float, y: float, roles: dict[str, str], situations: dict[str, str]):
        """Own ship i's contacts as arrays: names, positions, velocities (yd/s), lengths, role codes."""
        con = self.contacts
        if con is None or len(con) == 0 or con.own is None:
            z = np.zeros(0)
            return [], z, z, z, z, z, np.zeros(0, dtype=np.int64)
        lo, hi = np.searchsorted(con.own, [i, i + 1])
        rows = con.num[lo:hi]
        names = [con.key(j)[1] if con.key is not None else con.keys()[j][1] for j in range(lo, hi)]
        rg, tb, xh, xs = rows[:, 0], np.radians(rows[:, 1]), np.radians(rows[:, 7]), rows[:, 8] * KNOT_IN_YDS
        cx = x + rg * np.sin(tb)
        cy = y + rg * np.cos(tb)
        cvx = xs * np.sin(xh)
        cvy = xs * np.cos(xh)
        clen = np.array([_class_length(con.sym[j][0]) for j in range(lo, hi)])
        rel = rows[:, 2]
        crole = np.array([_role_for(ROLE_CODES.get(roles.get(nm, "monitor"), 0), rel[k], situations.get(nm, ""))
                          for k, nm in enumerate(names)], dtype=np.int64)
        return names, cx, cy, cvx, cvy, clen, crole


def _with_current(offsets: np.ndarray, current: float, near: float = 7.5) -> np.ndarray:
    """The candidate offsets and, when none is within `near` degrees of it, the offset of the course she
    is ordered now (a shore turn may have taken her past the set: she may also keep what she steers)."""
    if np.min(np.abs(offsets - current)) <= near:
        return offsets
    return np.append(offsets, current)


def _role_for(code: int, rel_bearing: float, situation: str) -> int:
    """Rule 17 c: a stand-on vessel in a crossing does not turn to port for the vessel on her own port
    side (relative bearing 180-360), whether she acts alone or must still hold and turns for another
    encounter: the port-alteration penalty goes with those contacts (stand-on, HOLD_NO_PORT); a
    stand-on contact elsewhere is weighed as close quarters (either side)."""
    port_side = situation == "crossing" and 180.0 <= rel_bearing < 360.0
    if code == ROLE_CODES["stand-on"] and not port_side:
        return ROLE_CODES["close-quarters"]
    if code == ROLE_CODES["hold"] and port_side:
        return HOLD_NO_PORT
    return code


def _class_value(cls: str, attr: str) -> float | None:
    """One number of a ship class from its class file; None for a class we have no file for (a DIS
    entity of another simulator).  Read once per class path: the planner asks for every contact."""
    return _class_value_on(cls, attr, os.environ.get(CLASS_PATH_ENV, ""))


@lru_cache(maxsize=None)
def _class_value_on(cls: str, attr: str, path_key: str) -> float | None:
    try:
        return float(getattr(load_class(cls), attr))
    except UserError:
        return None


def _class_length(cls: str) -> float:
    """Hull length (yd) of a contact's class from its class file; 200 yd for a class we do not know."""
    length = _class_value(cls, "length_yd")
    return 200.0 if length is None else length


def why_plan(c: Choice, roles: dict[str, str], situations: dict[str, str]) -> str:
    """One line: the situation (the nearest encounter first, as "meeting: B, ..."), the manoeuvre
    chosen and what it beat."""
    order = sorted(situations, key=lambda o: o != c.near_who)
    sit = "; ".join(f"{situations[o]}: {o} ({roles[o]})" for o in order)
    man = _side(c.offset) + ("" if c.factor == 1.0 else f", {_speed_text(c.factor)}")
    near = f"passes {c.near_who} {c.near_yd:,.0f} yd" if c.near_who else "no contact near"
    shore = f", shore {c.shore_yd:,.0f} yd" if c.shore_yd < 1.0e11 else ""
    beat = f"holding course and speed (passes {c.keep_near_yd:,.0f} yd, cost {c.keep_cost:.2f})"
    if c.other_side:
        beat += f" and the best the other way, {c.other_side}"
    return (f"{sit} → plan: {man}, steer {c.course:03.0f} at {c.speed:.1f} kt, {near}{shore} "
            f"(cost {c.cost:.2f}); beat {beat}")


def plan_host_function(planner: Planner):
    """The CLIPS host function colav-plan over `planner`: called as
    (colav-plan own course speed last-offset last-factor [other role situation]...), it returns
    (course speed offset factor why) of own ship's best manoeuvre."""

    def colav_plan(own, course, speed, last_offset, last_factor, *roles):
        pairs = {str(roles[k]): str(roles[k + 1]) for k in range(0, len(roles) - 2, 3)}
        situations = {str(roles[k]): str(roles[k + 2]) for k in range(0, len(roles) - 2, 3)}
        choice = planner.choose(str(own), float(course), float(speed), pairs, float(last_offset),
                                float(last_factor), situations)
        if choice is None:
            return [float(course), float(speed), 0.0, 1.0, "no picture of own ship: hold course and speed"]
        return [choice.course, choice.speed, choice.offset, choice.factor, why_plan(choice, pairs, situations)]

    return colav_plan


def head_reach_host_function(planner: Planner):
    """The CLIPS host function head-reach: (head-reach class speed) is the yards a ship of that class
    runs on from `speed` kt when she takes all way off (speed x her class's head-reach time, as the
    planner predicts her speed)."""

    def head_reach(cls, speed):
        return max(0.0, float(speed)) * KNOT_IN_YDS * planner._speed_time(str(cls))

    return head_reach


class ColavClock:
    """The colav-clock fact: tick = t // replan seconds; each new tick makes every avoidance plan again."""

    def __init__(self, replan_s: float):
        self.replan_s = float(replan_s)
        self.tick = None  # as last written
        self._fact = None  # the fact (CLIPS modifies a fact in place: the wrapper stays good)

    def forget(self) -> None:
        """The environment was reset: the fact is gone."""
        self.tick = self._fact = None

    def advance(self, env, t: float) -> None:
        tick = int(t // self.replan_s)
        if tick == self.tick:
            return
        try:
            self._fact.modify_slots(tick=tick)
        except (AttributeError, clips.CLIPSError):  # none yet, or retracted (by a console, say)
            tpl = env.find_template("colav-clock")
            self._fact = next(iter(tpl.facts()), None)
            if self._fact is None:
                self._fact = tpl.assert_fact(tick=tick)
            else:
                self._fact.modify_slots(tick=tick)
        self.tick = tick
