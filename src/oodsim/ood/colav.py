"""The avoidance core: scenario-based predictive selection of a manoeuvre, called from the rules.

The rules classify each encounter (COLREG Rules 13-17) and choose the constraints that follow; this
module chooses the manoeuvre, as the thesis's rules called C functions for CPA.  It is the SB-MPC
family of Johansen, Perez and Cristofaro (2016, "Ship collision avoidance and COLREGS compliance
using simulation-based control behavior selection with predictive hazard assessment", IEEE T-ITS
17(12)), as NTNU's colav-simulator uses it: a fixed set of candidate course offsets and speed
factors, each predicted over a horizon with own ship's turning and speed response, every contact on
her observed course and speed, and the chart; the candidate of least cost is ordered.

    H(k) = max_i [ C_coll * R_i(k) + C_colreg * mu_i(k) ] + 0.1 * sum_i R_i(k) + G(k) + f(k) + g(k)
           (+ L for a stop: the cheapest way to get under way at the horizon)

R_i: predicted proximity to contact i, sum over the prediction of w(t) * ((d_safe / d)^2 - 1) where
d < d_safe, w(t) = 1 / (1 + t / T_w); mu_i: COLREG penalties set by the rules' roles (a port
alteration where the rules forbid one; crossing ahead of a vessel she must give way to; a small
alteration; for a stand-on vessel that must still hold, leaving her present course); G: the
chart, w(t) * (s_safe / s - 1) where the shore is nearer than s_safe along the first D_g yards of
her path, and a grounding outright; f: the manoeuvre itself (course offset squared, speed lost);
g: changing the last choice (hysteresis, so the order does not chatter between replans), and a
change from the present course short of `alter` at the same speed (Rule 8 b: each alteration readily
apparent); L: a stop puts a passing off, it does not remove it -- from where she will lie when the
stop budget is spent, the least of proximity + mu + G + f over the offsets at the nominal speed (and
the change of speed that going again is), the
contacts where they will be then, so a stop wins only when the scene will have changed by then
(otherwise two ships stopped for each other stay stopped for ever); the budget counts from the
first stop order, so planning again does not start the wait again.

Everything is read from own ship's facts and her contacts (what she perceives): never another
ship's intent.  Distances in yards, angles in degrees (radians only inside the kernel), speeds in knots.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from ..kernels import jit

from ..errors import UserError
from ..units import KNOT_IN_YDS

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
    change: float = 2.0          # g: per (change of offset / 90) and per change of P (Rule 8 b: no succession of small alterations)
    small_step: float = 1.0      # a course change from the present order short of `alter`, speed kept (Rule 8 b)
    stop_budget_s: float = 600.0  # L: a stop defers a passing by at most this long in all (the long-stop limit)
    hold: float = 3.0            # mu: a stand-on vessel leaving her course (per alter) or slowing (per unit of P) (Rule 17 a i)


@jit
def _grid_distance(grid, x0, y0, cell, x, y):
    """Distance (yd) to land at (x, y) from the chart's distance grid (0 on land, off the grid)."""
    i = int((x - x0) / cell)
    j = int((y - y0) / cell)
    if i < 0 or j < 0 or i >= grid.shape[0] or j >= grid.shape[1]:
        return 0.0
    return grid[i, j]


@jit
def _predict(x, y, psi, u, r, course, u_c, t0, steps, dt, td, tau_u, length, d_g, s_safe, t_w, d_safe,
             k_chart, k_ground, cx, cy, cvx, cvy, clen, grid, x0, y0, cell, risk, dmin, ahead, crossed, side):
    """Predict own ship `steps` steps of dt from her state (x, y, psi, u, r) toward `course` at u_c kt,
    the contacts on their courses from time t0; fill each contact's proximity `risk`, nearest approach
    `dmin`, `ahead` flag (own ship ahead of her at the nearest approach) and `crossed` flag (own ship
    crosses her course line ahead of her; `side` is scratch).  Returns (G, nearest shore, end state x, y, psi, u, r).  Her rate builds
    toward the steady rate of her tactical circle, r = u / (TD / 2), with lag T = 0.46 TD / u (her
    advance beyond the circle); her speed follows with the time constant tau_u (head reach / speed)."""
    kt = KNOT_IN_YDS
    for i in range(cx.shape[0]):
        risk[i] = 0.0
        dmin[i] = 1.0e12
        ahead[i] = False
        crossed[i] = False
        side[i] = (x - cx[i] - cvx[i] * t0) * cvy[i] - (y - cy[i] - cvy[i] * t0) * cvx[i]
    g = 0.0
    s_min = 1.0e12
    travelled = 0.0
    for j in range(1, steps + 1):
        tau = j * dt
        err = (course - psi + 540.0) % 360.0 - 180.0
        v = u * kt
        r_max = math.degrees(v / (0.5 * td)) if td > 0.0 else 0.0
        r_want = min(r_max, abs(err) / dt) * (1.0 if err >= 0.0 else -1.0)
        lag = 0.46 * td / v if v > 0.1 else 1.0e9
        lag = max(dt, min(lag, 120.0))
        r += (r_want - r) * dt / lag
        if abs(r) > r_max:
            r = r_max if r > 0.0 else -r_max
        psi = (psi + r * dt) % 360.0
        u += (u_c - u) * min(1.0, dt / max(tau_u, dt))
        hr = math.radians(psi)
        step = u * kt * dt
        x += step * math.sin(hr)
        y += step * math.cos(hr)
        travelled += step
        wt = 1.0 / (1.0 + tau / t_w)
        if grid.shape[0] > 0 and travelled <= d_g:
            s = _grid_distance(grid, x0, y0, cell, x, y)
            if s < s_min:
                s_min = s
            if s < 0.5 * length:
                g += k_ground * wt
            elif s < s_safe:
                g = max(g, k_chart * wt * (s_safe / s - 1.0))
        t = t0 + tau
        for i in range(cx.shape[0]):
            dx = x - (cx[i] + cvx[i] * t)
            dy = y - (cy[i] + cvy[i] * t)
            d = math.sqrt(dx * dx + dy * dy)
            if d < dmin[i]:
                dmin[i] = d
                # own ship ahead of her (forward of her beam, on her side of travel)
                ahead[i] = dx * cvx[i] + dy * cvy[i] > 0.0
            lat = dx * cvy[i] - dy * cvx[i]  # which side of her course line own ship is on
            if lat * side[i] < 0.0 and dx * cvx[i] + dy * cvy[i] > 0.0:
                crossed[i] = True  # own ship crossed her course line ahead of her
            side[i] = lat
            if d < 0.5 * (length + clen[i]) + 25.0:
                risk[i] += k_ground * wt
            elif d < d_safe:
                risk[i] = max(risk[i], wt * ((d_safe / d) ** 2 - 1.0))
    return g, s_min, x, y, psi, u, r


@jit
def _offset_cost(off, k_off, port_f):
    """f's course part: k_off (offset / 90)^2, port alterations times port_f."""
    return k_off * (off / 90.0) ** 2 * (port_f if off < 0.0 else 1.0)


@jit
def _contact_costs(risk, dmin, ahead, crossed, crole, off, fac, moved, w):
    """Per contact, proximity plus the COLREG terms of her role for a candidate (offset `off` from the
    nominal course, speed factor `fac`; `moved`: its course change from the present course / alter,
    at most 1, plus the speed factor it gives up): (worst, sum of proximity, nearest approach, its
    contact index or -1)."""
    d_safe, k_colreg, k_ahead, alter_min, k_hold = w[2], w[4], w[5], w[12], w[14]
    worst = 0.0
    total = 0.0
    nearest = 1.0e12
    nearest_i = -1
    for i in range(risk.shape[0]):
        c = risk[i]
        role = crole[i]
        if role == 6:
            c += k_hold * moved  # keep course and speed; a speed lost for another encounter may come back
        else:
            if (role == 1 or role == 2 or role == 4) and off < -2.0:
                c += k_colreg
            if role == 1 and (crossed[i] or (ahead[i] and dmin[i] < 2.0 * d_safe)):
                c += k_ahead  # crossing ahead of a vessel she gives way to (Rule 15)
            if role >= 1 and abs(off) < alter_min - 1e-9 and fac == 1.0:
                c += k_colreg  # not readily apparent (Rule 8 b)
        worst = max(worst, c)
        total += risk[i]
        if dmin[i] < nearest:
            nearest = dmin[i]
            nearest_i = i
    return worst, total, nearest, nearest_i


@jit
def _under_way_cost(own, nominal_course, nominal_speed, cx, cy, cvx, cvy, clen, crole, offsets, grid, x0, y0, cell,
                    w):
    """What a stop leaves to do: from where she lies at the horizon after stopping on the nominal course,
    the cheapest course offset to get under way on at the nominal speed, its proximity and shore
    costs weighted from the moment she goes (deferred, not discounted), the contacts where they will
    be then.  In a scene that stands still this is what going now costs, so waiting never wins by
    itself; when the contacts will have passed it is small.  The wait is what is left of the stop
    budget (own[12]: a stop defers a passing by at most that long in all, however often it is
    planned again), so a stop that has lasted its budget costs what going now does."""
    horizon, dt, d_safe, t_w = w[0], w[1], w[2], w[3]
    k_chart, k_ground, k_off, port_f = w[6], w[7], w[8], w[9]
    td, tau_u, length, d_g, s_safe = own[5], own[6], own[7], own[8], own[9]
    wait = min(horizon, max(0.0, own[12])) if own.shape[0] >= 13 else horizon
    n = cx.shape[0]
    steps = int(horizon / dt)
    risk = np.empty(n)
    dmin = np.empty(n)
    ahead = np.empty(n, dtype=np.bool_)
    crossed = np.empty(n, dtype=np.bool_)
    side = np.empty(n)
    _, _, x, y, psi, u, r = _predict(own[0], own[1], own[2], own[3], own[4], nominal_course, 0.0, 0.0,
                                     int(wait / dt), dt, td, tau_u, length, d_g, s_safe, t_w, d_safe, k_chart, k_ground, cx,
                                     cy, cvx, cvy, clen, grid, x0, y0, cell, risk, dmin, ahead, crossed, side)
    best = 1.0e300
    for a in range(offsets.shape[0]):
        off = offsets[a]
        g, _, _, _, _, _, _ = _predict(x, y, psi, u, r, (nominal_course + off) % 360.0, nominal_speed,
                                       int(wait / dt) * dt, steps, dt, td, tau_u, length, d_g, s_safe, t_w, d_safe, k_chart,
                                       k_ground, cx, cy, cvx, cvy, clen, grid, x0, y0, cell, risk, dmin, ahead,
                                       crossed, side)
        worst, total, _, _ = _contact_costs(risk, dmin, ahead, crossed, crole, off, 1.0,
                                            min(1.0, abs(off) / w[12]), w)
        c = worst + 0.1 * total + g + _offset_cost(off, k_off, port_f)
        best = min(best, c)
    return best + w[11]  # and the change of speed that getting under way again will be (g)


@jit
def evaluate(own, nominal_course, nominal_speed, cx, cy, cvx, cvy, clen, crole, offsets, factors,
             last_offset, last_factor, grid, x0, y0, cell, w):
    """Cost of every candidate (offset x factor), the nearest predicted approach to any contact and
    to land for each: (cost, near_yd, near_who, shore_yd), each (K,).

    own: x, y, heading (deg), speed (kt), turn rate (deg/s), tactical diameter (yd), speed time
    constant (s), length (yd), shore horizon D_g (yd), s_safe (yd) and, when given, the offset and
    speed factor of the course and speed she is ordered now (for the Rule 8 b and hold terms).  Contacts: positions (yd),
    velocities (yd/s), lengths (yd) and role codes (ROLE_CODES).  A stop puts the passing off, it
    does not remove it: each stop candidate also pays the cheapest way to get under way again at the
    horizon (`_under_way_cost`)."""
    horizon, dt, d_safe, t_w = w[0], w[1], w[2], w[3]
    k_chart, k_ground = w[6], w[7]
    k_off, port_f, k_speed, k_change, alter_min, k_small = w[8], w[9], w[10], w[11], w[12], w[13]
    cur_off, cur_fac = (own[10], own[11]) if own.shape[0] >= 12 else (0.0, 1.0)
    avoiding = False
    for i in range(crole.shape[0]):
        if crole[i] >= 1 and crole[i] != 6:
            avoiding = True
    px0, py0, psi0, u0, r0, td, tau_u, length, d_g, s_safe = (own[0], own[1], own[2], own[3], own[4],
                                                              own[5], own[6], own[7], own[8], own[9])
    n = cx.shape[0]
    steps = int(horizon / dt)
    nk = offsets.shape[0] * factors.shape[0]
    cost = np.empty(nk)
    near = np.empty(nk)
    who = np.empty(nk, dtype=np.int64)
    shore = np.empty(nk)
    risk = np.empty(n)
    dmin = np.empty(n)
    ahead = np.empty(n, dtype=np.bool_)
    crossed = np.empty(n, dtype=np.bool_)
    side = np.empty(n)
    later = _under_way_cost(own, nominal_course, nominal_speed, cx, cy, cvx, cvy, clen, crole, offsets, grid, x0,
                            y0, cell, w) if np.any(factors == 0.0) else 0.0
    k = 0
    for a in range(offsets.shape[0]):
        off = offsets[a]
        course = (nominal_course + off) % 360.0
        for b in range(factors.shape[0]):
            fac = factors[b]
            g, s_min, _, _, _, _, _ = _predict(px0, py0, psi0, u0, r0, course, nominal_speed * fac, 0.0, steps,
                                               dt, td, tau_u, length, d_g, s_safe, t_w, d_safe, k_chart,
                                               k_ground, cx, cy, cvx, cvy, clen, grid, x0, y0, cell, risk,
                                               dmin, ahead, crossed, side)
            step = abs((off - cur_off + 540.0) % 360.0 - 180.0)
            kept = abs(fac - cur_fac) < 0.05
            moved = min(1.0, step / alter_min) + max(0.0, cur_fac - fac)
            worst, total, nearest, nearest_i = _contact_costs(risk, dmin, ahead, crossed, crole, off, fac,
                                                              moved, w)
            f = _offset_cost(off, k_off, port_f) + k_speed * (1.0 - fac)
            if avoiding and kept and 1.0 < step < alter_min - 1e-9:
                f += k_small  # each alteration readily apparent: hold it, or change by alter or more
            ch = k_change * (abs(off - last_offset) / 90.0 + abs(fac - last_factor)) if last_factor >= 0.0 else 0.0
            cost[k] = worst + 0.1 * total + g + f + ch + (later if fac == 0.0 else 0.0)
            near[k] = nearest
            who[k] = nearest_i
            shore[k] = s_min
            k += 1
    return cost, near, who, shore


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
                 SPEED_FACTORS[:1], 0.0, -1.0, *_NO_GRID, self._w)  # load the compiled code now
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
               last_offset: float = 0.0, last_factor: float = -1.0) -> Choice | None:
        """The least-cost manoeuvre for `own` (None if she is not in this cycle's frames)."""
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
        names, cx, cy, cvx, cvy, clen, crole = self._contacts(i, float(s[0]), float(s[1]), roles)
        self.calls += 1
        grid, x0, y0, cell = self.grid
        offsets = _with_current(OFFSETS_DEG, current)
        cost, near, who, shore = evaluate(ownv, float(nominal_course), float(nominal_speed), cx, cy, cvx, cvy,
                                          clen, crole, offsets, SPEED_FACTORS, float(last_offset),
                                          float(last_factor), grid, x0, y0, cell, self._w)
        k = int(np.argmin(cost))
        nf = SPEED_FACTORS.shape[0]
        off, fac = float(offsets[k // nf]), float(SPEED_FACTORS[k % nf])
        keep = int(np.flatnonzero(offsets == 0.0)[0]) * nf
        other = [j for j in range(len(cost)) if (offsets[j // nf] < 0) != (off < 0) and offsets[j // nf] != 0]
        if other:
            j = min(other, key=lambda j: cost[j])
            other_text = (f"{_side(float(offsets[j // nf]))} at {_speed_text(float(SPEED_FACTORS[j % nf]))} "
                          f"(passes {near[j]:,.0f} yd, cost {cost[j]:.2f})")
        else:
            other_text = ""
        return Choice(course=(nominal_course + off) % 360.0, speed=nominal_speed * fac, offset=off, factor=fac,
                      cost=float(cost[k]), near_yd=float(near[k]),
                      near_who=names[who[k]] if who[k] >= 0 else "", shore_yd=float(shore[k]),
                      keep_cost=float(cost[keep]), keep_near_yd=float(near[keep]), other_side=other_text)

    def _contacts(self, i: int, x: float, y: float, roles: dict[str, str]):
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
        crole = np.array([_role_for(ROLE_CODES.get(roles.get(nm, "monitor"), 0), rel[k])
                          for k, nm in enumerate(names)], dtype=np.int64)
        return names, cx, cy, cvx, cvy, clen, crole


def _with_current(offsets: np.ndarray, current: float, near: float = 7.5) -> np.ndarray:
    """The candidate offsets and, when none is within `near` degrees of it, the offset of the course she
    is ordered now (a shore turn may have taken her past the set: she may also keep what she steers)."""
    if np.min(np.abs(offsets - current)) <= near:
        return offsets
    return np.append(offsets, current)


def _role_for(code: int, rel_bearing: float) -> int:
    """A stand-on vessel acting alone may not turn to port for a vessel crossing from her port side
    (Rule 17 c): the port-alteration penalty applies to stand-on contacts forward of her port beam."""
    if code == ROLE_CODES["stand-on"] and not 270.0 <= rel_bearing < 360.0:
        return ROLE_CODES["close-quarters"]
    return code


def _class_value(cls: str, attr: str) -> float | None:
    """One number of a ship class from its class file; None for a class we have no file for (a DIS
    entity of another simulator)."""
    from ..shipclass import load_class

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
                                float(last_factor))
        if choice is None:
            return [float(course), float(speed), 0.0, 1.0, "no picture of own ship: hold course and speed"]
        return [choice.course, choice.speed, choice.offset, choice.factor, why_plan(choice, pairs, situations)]

    return colav_plan


class ColavClock:
    """The colav-clock fact: tick = t // replan seconds; each new tick makes every avoidance plan again."""

    def __init__(self, replan_s: float):
        self.replan_s = float(replan_s)
        self.tick = None  # as last written

    def advance(self, env, t: float) -> None:
        tick = int(t // self.replan_s)
        if tick == self.tick:
            return
        tpl = env.find_template("colav-clock")
        for fact in tpl.facts():
            fact.modify_slots(tick=tick)
            break
        else:
            tpl.assert_fact(tick=tick)
        self.tick = tick
