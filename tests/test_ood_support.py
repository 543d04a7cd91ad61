"""Helpers for the OOD rule tests: contact geometry and a tiny kinematic loop (not sensing itself)."""

from __future__ import annotations

import numpy as np

from oodsim.ood import BIG
from oodsim.units import KNOT_IN_YDS


def ships(ids, x, y, heading, speed, **kw):
    """A ships dict as the engine takes it; ordered values default to the actual ones."""
    d = dict(id=list(ids), x=np.array(x, float), y=np.array(y, float),
             heading=np.array(heading, float), speed=np.array(speed, float))
    d.update({k: np.asarray(v) if not isinstance(v, (str, float, int)) else v for k, v in kw.items()})
    d.setdefault("ordered_heading", d["heading"].copy())
    d.setdefault("ordered_speed", d["speed"].copy())
    d.setdefault("cls", ["CG"] * len(d["id"]))
    return d


def contacts(s, max_range=20000.0):
    """All ordered pairs within max_range: bearings, target angle, CPA/TCPA, fwd-of-beams intercept."""
    n = len(s["id"])
    own, oth = [a.ravel() for a in np.meshgrid(np.arange(n), np.arange(n), indexing="ij")]
    keep = own != oth
    own, oth = own[keep], oth[keep]
    x, y, h, v = s["x"], s["y"], s["heading"], s["speed"] * KNOT_IN_YDS
    dx, dy = x[oth] - x[own], y[oth] - y[own]
    rng = np.hypot(dx, dy)
    tb = np.degrees(np.arctan2(dx, dy)) % 360.0
    rb = (tb - h[own]) % 360.0
    ta = ((tb + 180.0) - h[oth]) % 360.0
    vx = v[oth] * np.sin(np.radians(h[oth])) - v[own] * np.sin(np.radians(h[own]))
    vy = v[oth] * np.cos(np.radians(h[oth])) - v[own] * np.cos(np.radians(h[own]))
    vv = vx * vx + vy * vy
    tcpa = np.where(vv > 1e-9, -(dx * vx + dy * vy) / np.where(vv > 1e-9, vv, 1.0), BIG)
    cpa = np.hypot(dx + vx * np.maximum(tcpa, 0.0), dy + vy * np.maximum(tcpa, 0.0))
    cpa = np.where(tcpa >= 0.0, cpa, rng)
    # course-line intersection, valid only forward of both beams (the seed's test)
    ux1, uy1 = np.sin(np.radians(h[own])), np.cos(np.radians(h[own]))
    ux2, uy2 = np.sin(np.radians(h[oth])), np.cos(np.radians(h[oth]))
    den = ux1 * uy2 - uy1 * ux2
    with np.errstate(divide="ignore", invalid="ignore"):
        s1 = (dx * uy2 - dy * ux2) / den
        s2 = (dx * uy1 - dy * ux1) / den
    ir = np.where((np.abs(den) > 1e-6) & (s1 > 0) & (s2 > 0), s1, BIG)
    sel = rng < max_range
    return dict(own=own[sel], other=oth[sel], range=rng[sel], true_bearing=tb[sel],
                rel_bearing=rb[sel], target_angle=ta[sel], cpa=cpa[sel], tcpa=tcpa[sel],
                intercept_range=ir[sel])


def step(s, dt, turn_rate=1.0, accel=0.1, fixed=()):
    """Move every ship dt s: turn toward the ordered heading at turn_rate deg/s, speed toward the
    ordered speed at accel kt/s; ships in `fixed` keep course and speed."""
    for i, sid in enumerate(s["id"]):
        if sid in fixed:
            continue
        err = (s["ordered_heading"][i] - s["heading"][i] + 180.0) % 360.0 - 180.0
        s["heading"][i] = (s["heading"][i] + np.clip(err, -turn_rate * dt, turn_rate * dt)) % 360.0
        dv = s["ordered_speed"][i] - s["speed"][i]
        s["speed"][i] += np.clip(dv, -accel * dt, accel * dt)
    v = s["speed"] * KNOT_IN_YDS * dt
    s["x"] = s["x"] + v * np.sin(np.radians(s["heading"]))
    s["y"] = s["y"] + v * np.cos(np.radians(s["heading"]))


def apply(s, orders, fixed=()):
    """Give the orders to the helm and engines (ships in `fixed` ignore them)."""
    index = {sid: i for i, sid in enumerate(s["id"])}
    for o in orders:
        if o.ship in fixed:
            continue
        s["ordered_heading"][index[o.ship]] = o.heading
        s["ordered_speed"][index[o.ship]] = o.speed


def run(eng, s, seconds, dt=1.0, fixed=(), extra=None, t0=0.0):
    """Decide every dt for `seconds`; returns [(t, order)] and the smallest separation (yd)."""
    log, min_sep = [], np.inf
    for k in range(int(round(seconds / dt))):
        t = t0 + k * dt
        c = contacts(s)
        if len(c["range"]):
            min_sep = min(min_sep, float(c["range"].min()))
        kw = extra(s) if extra else {}
        s["ood"] = np.array([sid not in fixed for sid in s["id"]])
        orders = eng.decide(t, s, c, **kw)
        log += [(t, o) for o in orders]
        apply(s, orders, fixed)
        step(s, dt, fixed=fixed)
    return log, min_sep
