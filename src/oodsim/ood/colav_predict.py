"""The avoidance core's prediction and cost kernels (numba): own ship's path toward a candidate
course and speed with her turning and speed response, every contact on her observed course and
speed, the chart's distance grid; the cost of each candidate (the equation in ood/colav.py, after
Johansen, Perez and Cristofaro 2016).  Distances in yards, angles in degrees, speeds in knots."""

from __future__ import annotations

import math

import numpy as np

from ..kernels import jit
from ..units import KNOT_IN_YDS


# Own ship counts as settled on the course ordered (her heading then stays) inside these.
_SETTLED_DEG = 0.01
_SETTLED_RATE = 0.001  # deg/s


@jit(error_model="numpy")
def _grid_distance(grid, x0, y0, cell, x, y):
    """Distance (yd) to land at (x, y) from the chart's distance grid (0 on land, off the grid)."""
    i = int((x - x0) / cell)
    j = int((y - y0) / cell)
    if i < 0 or j < 0 or i >= grid.shape[0] or j >= grid.shape[1]:
        return 0.0
    return grid[i, j]


@jit(error_model="numpy")
def _predict(x, y, psi, u, r, course, u_c, t0, steps, dt, td, tau_u, length, d_g, s_safe, t_w, d_safe,
             k_chart, k_ground, cx, cy, cvx, cvy, clen, grid, x0, y0, cell, risk, dmin, ahead, crossed, side):
    """Predict own ship `steps` steps of dt from her state (x, y, psi, u, r) toward `course` at u_c kt,
    the contacts on their courses from time t0; fill each contact's proximity `risk`, nearest approach
    `dmin`, `ahead` flag (own ship ahead of her at the nearest approach) and `crossed` flag (own ship
    crosses her course line ahead of her; `side` is scratch).  Returns (G, nearest shore, end state x, y, psi, u, r).  Her rate builds
    toward the steady rate of her tactical circle, r = u / (TD / 2), with lag T = 0.46 TD / u (her
    advance beyond the circle); her speed follows with the time constant tau_u (head reach / speed)."""
    kt = KNOT_IN_YDS
    hull2 = np.empty(cx.shape[0])
    for i in range(cx.shape[0]):
        hull2[i] = (0.5 * (length + clen[i]) + 25.0) ** 2  # hulls touching (squared)
        risk[i] = 0.0
        dmin[i] = 1.0e24  # squared while the prediction runs
        ahead[i] = False
        crossed[i] = False
        side[i] = (x - cx[i] - cvx[i] * t0) * cvy[i] - (y - cy[i] - cvy[i] * t0) * cvx[i]
    g = 0.0
    s_min = 1.0e12
    travelled = 0.0
    d_safe2 = d_safe * d_safe
    course %= 360.0
    psi %= 360.0
    settled = False  # on the course ordered: her heading stays, only her speed may still change
    sh = ch = 0.0
    a_u = min(1.0, dt / max(tau_u, dt))
    # the rate's constants, so the step multiplies: r_max = v / (TD / 2) (deg/s), dt / T = dt v / (0.46 TD)
    # held within [dt / 120 s, 1] (T = 120 s when she barely moves)
    rate_per_v = math.degrees(2.0 / td) if td > 0.0 else 0.0
    gain_per_v = dt / (0.46 * td) if td > 0.0 else 1.0e12
    inv_dt = 1.0 / dt
    for j in range(1, steps + 1):
        tau = j * dt
        if not settled:
            err = course - psi  # the shorter way from where she heads now, in [-180, 180)
            if err >= 180.0:
                err -= 360.0
            elif err < -180.0:
                err += 360.0
            v = u * kt
            r_max = rate_per_v * v
            r_want = min(r_max, abs(err) * inv_dt) * (1.0 if err >= 0.0 else -1.0)
            gain = min(1.0, max(dt / 120.0, gain_per_v * v)) if v > 0.1 else min(1.0, dt / 120.0)
            r += (r_want - r) * gain
            if abs(r) > r_max:
                r = r_max if r > 0.0 else -r_max
            psi += r * dt
            if abs(err) < _SETTLED_DEG and abs(r) < _SETTLED_RATE:
                settled, psi, r = True, course, 0.0
            if psi >= 360.0:
                psi -= 360.0
            elif psi < 0.0:
                psi += 360.0
            hr = math.radians(psi)
            sh, ch = math.sin(hr), math.cos(hr)
        u += (u_c - u) * a_u
        step = u * kt * dt
        sx, sy = step * sh, step * ch
        x += sx
        y += sy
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
            d2 = dx * dx + dy * dy
            along = dx * cvx[i] + dy * cvy[i]
            if d2 < dmin[i]:
                dmin[i] = d2
                ahead[i] = along > 0.0  # own ship ahead of her (forward of her beam, on her side of travel)
            lat = dx * cvy[i] - dy * cvx[i]  # which side of her course line own ship is on
            if lat * side[i] < 0.0 and along > 0.0:
                crossed[i] = True  # own ship crossed her course line ahead of her
            side[i] = lat
            if d2 < hull2[i]:
                risk[i] += k_ground * wt
            elif d2 < d_safe2:
                risk[i] = max(risk[i], wt * (d_safe2 / d2 - 1.0))
    for i in range(cx.shape[0]):
        dmin[i] = math.sqrt(dmin[i])
    return g, s_min, x, y, psi, u, r


@jit(error_model="numpy")
def _in_reach(own, nominal_speed, cx, cy, cvx, cvy, crole, steps, dt, reach):
    """Contacts any candidate's path may come within `reach` yd of over `steps` steps of dt, and every
    contact whose role has a term that does not depend on range (give-way: crossing her course line;
    hold): the indices.  Own ship goes at most max(speed, nominal) x t from where she is (her speed
    only moves toward the one ordered), so a contact farther than that plus `reach` at every step
    adds nothing to any cost."""
    v = max(abs(own[3]), abs(nominal_speed)) * KNOT_IN_YDS
    keep = np.empty(cx.shape[0], dtype=np.int64)
    n = 0
    for i in range(cx.shape[0]):
        near = crole[i] == 1 or crole[i] >= 6
        j = 0
        while not near and j <= steps:
            t = j * dt
            dx = cx[i] + cvx[i] * t - own[0]
            dy = cy[i] + cvy[i] * t - own[1]
            near = math.sqrt(dx * dx + dy * dy) - v * t <= reach
            j += 1
        if near:
            keep[n] = i
            n += 1
    return keep[:n]


@jit(error_model="numpy")
def _resume_cost(x, y, t_end, nominal_course, nominal_speed, cx, cy, cvx, cvy, clen, length, horizon, d_safe,
                 t_w):
    """What the candidate leaves her to resume: from where it has her at t_end, the nominal course and
    speed taken at once and held (a straight line, every contact on hers) for another horizon; the
    worst proximity on it, w(t) ((d_safe / d)^2 - 1) at each contact's closest approach (d no less
    than hulls touching), w counted from now.  A manoeuvre that only carries the encounter along --
    a course beside a vessel that holds on, so that turning back meets her -- costs what meeting
    her then does (Rules 8 d, 16: the action must leave her finally past and clear)."""
    hr = math.radians(nominal_course)
    vx = nominal_speed * KNOT_IN_YDS * math.sin(hr)
    vy = nominal_speed * KNOT_IN_YDS * math.cos(hr)
    worst = 0.0
    for i in range(cx.shape[0]):
        px = cx[i] + cvx[i] * t_end - x
        py = cy[i] + cvy[i] * t_end - y
        rvx, rvy = cvx[i] - vx, cvy[i] - vy
        v2 = rvx * rvx + rvy * rvy
        tc = min(horizon, max(0.0, -(px * rvx + py * rvy) / v2)) if v2 > 1.0e-9 else 0.0
        dx, dy = px + rvx * tc, py + rvy * tc
        hull = 0.5 * (length + clen[i]) + 25.0
        d2 = max(dx * dx + dy * dy, hull * hull)
        if d2 < d_safe * d_safe:
            worst = max(worst, (d_safe * d_safe / d2 - 1.0) / (1.0 + (t_end + tc) / t_w))
    return worst


@jit(error_model="numpy")
def _offset_cost(off, k_off, port_f):
    """f's course part: k_off (offset / 90)^2, port alterations times port_f."""
    return k_off * (off / 90.0) ** 2 * (port_f if off < 0.0 else 1.0)


@jit(error_model="numpy", inline="always")
def _role_terms(c, role, off, fac, moved, under_way, ahead_of_her, w):
    """c plus the COLREG terms of a contact's role: a stand-on vessel that must hold leaving her
    course and speed (and, 7, turning to port for a crossing vessel on her port side); a port
    alteration the role forbids; crossing ahead of a vessel she gives way to (`ahead_of_her`, from the
    prediction: False gives the terms known before it, a lower bound); an alteration not readily
    apparent (Rule 8 b)."""
    k_colreg, k_ahead, alter_min, k_hold = w[4], w[5], w[12], w[14]
    if role >= 6:  # hold (7: and no port turn for a crossing vessel on her port side)
        c += k_hold * moved  # keep course and speed; a speed lost for another encounter may come back
        if role == 7 and off < -2.0:
            c += k_colreg
        return c
    if (role == 1 or role == 2 or role == 4) and off < -2.0:
        c += k_colreg
    if role == 1 and ahead_of_her:
        c += k_ahead  # Rule 15
    if role >= 1 and abs(off) < alter_min - 1e-9 and fac == 1.0 and under_way:
        # not readily apparent (Rule 8 b): the nominal course and speed, short of alter, for a ship
        # under way (getting under way from a stop is itself apparent); coming back to them from
        # a slower speed pays it too, so slowing and resuming cannot alternate
        c += k_colreg
    return c


@jit(error_model="numpy")
def _contact_costs(risk, dmin, ahead, crossed, crole, off, fac, moved, under_way, near_only, w):
    """Per contact, proximity plus the COLREG terms of her role for a candidate (offset `off` from the
    nominal course, speed factor `fac`; `moved`: its course change from the present course / alter,
    at most 1, plus the speed factor it gives up; `under_way`: she makes way now (a quarter of the
    nominal speed or more); `near_only`: only contacts the path comes near have a say): (worst, sum of
    proximity, nearest approach, its contact index or -1)."""
    d_safe = w[2]
    worst = 0.0
    total = 0.0
    nearest = 1.0e12
    nearest_i = -1
    for i in range(risk.shape[0]):
        c = risk[i]
        role = crole[i]
        if not (near_only and c <= 0.0):  # (near_only: a path that never comes near leaves the role silent)
            c = _role_terms(c, role, off, fac, moved, under_way,
                            crossed[i] or (ahead[i] and dmin[i] < 2.0 * d_safe), w)
        worst = max(worst, c)
        total += risk[i]
        if dmin[i] < nearest:
            nearest = dmin[i]
            nearest_i = i
    return worst, total, nearest, nearest_i


@jit(error_model="numpy")
def _wait_steps(own, horizon, dt):
    """Steps of the wait a stop plans: what is left of the stop budget (own[12]), at most the horizon."""
    return int((min(horizon, max(0.0, own[12])) if own.shape[0] >= 13 else horizon) / dt)


@jit(error_model="numpy")
def _under_way_cost(own, nominal_course, nominal_speed, cx, cy, cvx, cvy, clen, crole, offsets, grid, x0, y0, cell,
                    w):
    """What a stop leaves to do: from where she lies when the wait is over, stopped on the nominal course,
    the cheapest course offset to get under way on at the nominal speed, its proximity and shore
    costs weighted from the moment she goes (deferred, not discounted), the contacts where they will
    be then.  In a scene that stands still this is what going now costs, so waiting never wins by
    itself; when the contacts will have passed it is small.  The wait is what is left of the stop
    budget (own[12]: a stop defers a passing by at most that long in all, however often it is
    planned again), so a stop that has lasted its budget costs what going now does."""
    horizon, dt, d_safe, t_w = w[0], w[1], w[2], w[3]
    k_chart, k_ground, k_off, port_f = w[6], w[7], w[8], w[9]
    td, tau_u, length, d_g, s_safe = own[5], own[6], own[7], own[8], own[9]
    wait_steps = _wait_steps(own, horizon, dt)
    n = cx.shape[0]
    steps = int(horizon / dt)
    risk = np.empty(n)
    dmin = np.empty(n)
    ahead = np.empty(n, dtype=np.bool_)
    crossed = np.empty(n, dtype=np.bool_)
    side = np.empty(n)
    _, _, x, y, psi, u, r = _predict(own[0], own[1], own[2], own[3], own[4], nominal_course, 0.0, 0.0,
                                     wait_steps, dt, td, tau_u, length, d_g, s_safe, t_w, d_safe, k_chart,
                                     k_ground, cx, cy, cvx, cvy, clen, grid, x0, y0, cell, risk, dmin, ahead,
                                     crossed, side)
    best = 1.0e300
    oc = np.empty(offsets.shape[0])
    for a in range(offsets.shape[0]):
        oc[a] = _offset_cost(offsets[a], k_off, port_f)
    for a in np.argsort(oc, kind="mergesort"):  # the cheapest first; an offset costing more than the best is out
        off = offsets[a]
        if oc[a] > best:
            break
        g, _, _, _, _, _, _ = _predict(x, y, psi, u, r, (nominal_course + off) % 360.0, nominal_speed,
                                       wait_steps * dt, steps, dt, td, tau_u, length, d_g, s_safe, t_w, d_safe,
                                       k_chart, k_ground, cx, cy, cvx, cvy, clen, grid, x0, y0, cell, risk, dmin,
                                       ahead, crossed, side)
        worst, total, _, _ = _contact_costs(risk, dmin, ahead, crossed, crole, off, 1.0,
                                            min(1.0, abs(off) / w[12]), False, True, w)
        c = worst + 0.1 * total + g + oc[a]
        best = min(best, c)
    return best


@jit(error_model="numpy")
def evaluate(own, nominal_course, nominal_speed, cx, cy, cvx, cvy, clen, crole, offsets, factors,
             last_offset, last_factor, grid, x0, y0, cell, w, prune):
    """Cost of every candidate (offset x factor), the nearest predicted approach to any contact and
    to land for each: (cost, near_yd, near_who, shore_yd), each (K,).

    own: x, y, heading (deg), speed (kt), turn rate (deg/s), tactical diameter (yd), speed time
    constant (s), length (yd), shore horizon D_g (yd), s_safe (yd) and, when given, the offset and
    speed factor of the course and speed she is ordered now (for the Rule 8 b and hold terms) and the
    stop budget left (s).  Contacts: positions (yd), velocities (yd/s), lengths (yd) and role codes
    (ROLE_CODES).  A stop puts the passing off, it does not remove it: each stop candidate also pays
    the cheapest way to get under way again at the horizon (`_under_way_cost`).  `prune`: predict only
    the candidates that can still be the best on their side (port, the nominal course, starboard);
    the others get their lower bound as cost (above that side's best) and nan distances."""
    horizon, dt, d_safe, t_w = w[0], w[1], w[2], w[3]
    k_chart, k_ground = w[6], w[7]
    k_off, port_f, k_speed, k_change, alter_min, k_small = w[8], w[9], w[10], w[11], w[12], w[13]
    cur_off, cur_fac = (own[10], own[11]) if own.shape[0] >= 12 else (0.0, 1.0)
    avoiding = False
    for i in range(crole.shape[0]):
        if 1 <= crole[i] <= 5:
            avoiding = True
    px0, py0, psi0, u0, r0, td, tau_u, length, d_g, s_safe = (own[0], own[1], own[2], own[3], own[4],
                                                              own[5], own[6], own[7], own[8], own[9])
    steps = int(horizon / dt)
    # two horizons: the candidate's and what follows it (a stop's way under way, or the resume)
    keep = _in_reach(own, nominal_speed, cx, cy, cvx, cvy, crole, 2 * steps, dt, 2.0 * d_safe + 1.0)
    cx, cy, cvx, cvy, clen, crole = cx[keep], cy[keep], cvx[keep], cvy[keep], clen[keep], crole[keep]
    n = cx.shape[0]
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
    under_way = cur_fac >= 0.25  # she makes way now: the Rule 8 b term applies (getting under way is apparent)
    # what each candidate costs before any prediction (f, g and the role terms): a lower bound of its cost
    lb = np.empty(nk)
    moved = np.empty(nk)
    f_k = np.empty(nk)
    ch_k = np.empty(nk)
    group = np.empty(nk, dtype=np.int64)  # 0 port, 1 the nominal course, 2 starboard
    for a in range(offsets.shape[0]):
        off = offsets[a]
        step = abs((off - cur_off + 540.0) % 360.0 - 180.0)  # course change from the present order
        for b in range(factors.shape[0]):
            k = a * factors.shape[0] + b
            fac = factors[b]
            moved[k] = min(1.0, step / alter_min) + max(0.0, cur_fac - fac)
            f = _offset_cost(off, k_off, port_f) + k_speed * (1.0 - fac)
            if avoiding and abs(fac - cur_fac) < 0.05 and 1.0 < step < alter_min - 1e-9:
                f += k_small  # each alteration readily apparent: hold it, or change by alter or more
            ch = 0.0
            if last_factor >= 0.0:  # speed given up costs the whole change, speed taken back a quarter
                ch = k_change * (abs(off - last_offset) / 90.0 + max(0.0, last_factor - fac)
                                 + 0.25 * max(0.0, fac - last_factor))
            terms = 0.0
            for i in range(n):
                terms = max(terms, _role_terms(0.0, crole[i], off, fac, moved[k], under_way, False, w))
            f_k[k], ch_k[k] = f, ch
            lb[k] = terms + f + ch  # the cost's sum in its order, each part no more than the cost's
            group[k] = 0 if off < 0.0 else (1 if off == 0.0 else 2)
    # the nominal course and speed first (the why quotes its cost), then the cheapest bounds first;
    # with `prune`, a candidate whose bound exceeds the best of its side so far is not predicted: the
    # least cost, and the least on each side, are what predicting every candidate gives
    order = np.argsort(lb, kind="mergesort")
    first = -1
    for a in range(offsets.shape[0]):
        if offsets[a] == 0.0 and first < 0:
            first = a * factors.shape[0]
    best = np.full(3, np.inf)
    later = -1.0  # a stop's way under way (L), when a stop is first predicted
    for m in range(nk + 1):
        k = first if m == 0 else order[m - 1]
        if k < 0 or (m > 0 and k == first):
            continue
        off = offsets[k // factors.shape[0]]
        fac = factors[k % factors.shape[0]]
        if prune and lb[k] > best[group[k]]:
            cost[k], near[k], who[k], shore[k] = lb[k], np.nan, -1, np.nan
            continue
        g, s_min, xe, ye, _, _, _ = _predict(px0, py0, psi0, u0, r0, (nominal_course + off) % 360.0,
                                           nominal_speed * fac, 0.0, steps, dt, td, tau_u, length, d_g, s_safe,
                                           t_w, d_safe, k_chart, k_ground, cx, cy, cvx, cvy, clen, grid, x0, y0,
                                           cell, risk, dmin, ahead, crossed, side)
        worst, total, nearest, nearest_i = _contact_costs(risk, dmin, ahead, crossed, crole, off, fac, moved[k],
                                                          under_way, False, w)
        if fac == 0.0:
            if later < 0.0:
                later = _under_way_cost(own, nominal_course, nominal_speed, cx, cy, cvx, cvy, clen, crole, offsets,
                                        grid, x0, y0, cell, w)
            after = later  # a stop: getting under way after the wait (L)
        else:
            after = _resume_cost(xe, ye, steps * dt, nominal_course, nominal_speed, cx, cy, cvx, cvy, clen,
                                 length, horizon, d_safe, t_w)
        cost[k] = worst + 0.1 * total + g + f_k[k] + ch_k[k] + after
        best[group[k]] = min(best[group[k]], cost[k])
        near[k] = nearest
        who[k] = keep[nearest_i] if nearest_i >= 0 else -1
        shore[k] = s_min
    return cost, near, who, shore
