"""Micro-benchmark of OODEngine.decide(): 3 ships (open water and lake-style inputs) and 1,000
ships with about 5 contacts each.  Not a test; prints one line per case and a JSON summary.

    .venv/bin/python bench/bench_ood.py [--cycles 3000] [--big-cycles 40]
"""

from __future__ import annotations

import argparse
import json
import platform
import time

import numpy as np

from oodsim.ood import BIG, OODEngine
from oodsim.units import KNOT_IN_YDS


def pair_geometry(x, y, h, v_kt, own, oth):
    """Range, bearings, target angle, CPA/TCPA and fwd-of-beams intercept for given pairs."""
    v = v_kt * KNOT_IN_YDS
    dx, dy = x[oth] - x[own], y[oth] - y[own]
    rng = np.hypot(dx, dy)
    tb = np.degrees(np.arctan2(dx, dy)) % 360.0
    hr = np.radians(h)
    sx, cy = np.sin(hr), np.cos(hr)
    vx = v[oth] * sx[oth] - v[own] * sx[own]
    vy = v[oth] * cy[oth] - v[own] * cy[own]
    vv = np.maximum(vx * vx + vy * vy, 1e-9)
    tcpa = -(dx * vx + dy * vy) / vv
    tp = np.maximum(tcpa, 0.0)
    cpa = np.hypot(dx + vx * tp, dy + vy * tp)
    den = sx[own] * cy[oth] - cy[own] * sx[oth]
    with np.errstate(divide="ignore", invalid="ignore"):
        s1 = (dx * cy[oth] - dy * sx[oth]) / den
        s2 = (dx * cy[own] - dy * sx[own]) / den
    ir = np.where((np.abs(den) > 1e-6) & (s1 > 0) & (s2 > 0), s1, BIG)
    return dict(own=own, other=oth, range=rng, true_bearing=tb, rel_bearing=(tb - h[own]) % 360.0,
                target_angle=(tb + 180.0 - h[oth]) % 360.0, cpa=cpa, tcpa=tcpa, intercept_range=ir)


def step(s, dt):
    """Straight-line motion; ordered headings taken at 2 deg/s."""
    err = (s["ordered_heading"] - s["heading"] + 180.0) % 360.0 - 180.0
    s["heading"] = (s["heading"] + np.clip(err, -2.0 * dt, 2.0 * dt)) % 360.0
    s["speed"] = s["ordered_speed"].copy()
    d = s["speed"] * KNOT_IN_YDS * dt
    s["x"] = s["x"] + d * np.sin(np.radians(s["heading"]))
    s["y"] = s["y"] + d * np.cos(np.radians(s["heading"]))


def apply(s, orders, index):
    for o in orders:
        s["ordered_heading"][index[o.ship]] = o.heading
        s["ordered_speed"][index[o.ship]] = o.speed


def fleet(n, rng, area):
    ids = [f"S-{i}" for i in range(n)]
    h = rng.uniform(0, 360, n)
    sp = rng.uniform(10, 20, n)
    return dict(id=ids, cls=["CG"] * n, x=rng.uniform(-area, area, n), y=rng.uniform(-area, area, n),
                heading=h, speed=sp, ordered_heading=h.copy(), ordered_speed=sp.copy(),
                tactical_diameter=np.full(n, 1000.0))


def case_small(cycles, dt, lake, resolution):
    """3 ships converging, 10 Hz decisions, optional shore/zone inputs that change every cycle."""
    eng = OODEngine("lake" if lake else "open", resolution=resolution)
    s = dict(id=["CG-52", "CV-63", "AOR-1"], cls=["CG", "CV", "AOR"], x=np.array([0.0, 6000.0, -9000.0]),
             y=np.array([0.0, 6000.0, 9000.0]), heading=np.array([0.0, 270.0, 135.0]),
             speed=np.array([15.0, 15.0, 12.0]))
    s["ordered_heading"], s["ordered_speed"] = s["heading"].copy(), s["speed"].copy()
    s["tactical_diameter"] = np.full(3, 1000.0)
    index = {k: i for i, k in enumerate(s["id"])}
    own, oth = np.array([0, 0, 1, 1, 2, 2]), np.array([1, 2, 0, 2, 0, 1])
    t_dec, n_orders = 0.0, 0
    for k in range(cycles):
        c = pair_geometry(s["x"], s["y"], s["heading"], s["speed"], own, oth)
        kw = {}
        if lake:  # a square lake 40,000 yd across: shore distance along the heading and side rays
            half = 20000.0
            def ray(rel):
                a = np.radians(s["heading"] + rel)
                ux, uy = np.sin(a), np.cos(a)
                with np.errstate(divide="ignore"):
                    tx = np.where(ux > 0, (half - s["x"]) / ux, np.where(ux < 0, (-half - s["x"]) / ux, BIG))
                    ty = np.where(uy > 0, (half - s["y"]) / uy, np.where(uy < 0, (-half - s["y"]) / uy, BIG))
                return np.minimum(tx, ty)
            ahead = ray(0.0)
            kw["shore"] = dict(ahead_range=ahead, fwd_range=ahead, fwd_rel_bearing=np.zeros(3),
                               clear=np.column_stack([ray(r) for r in (-90, -60, -30, 30, 60, 90)]),
                               nearest_range=half - np.maximum(np.abs(s["x"]), np.abs(s["y"])))
            cb = (np.degrees(np.arctan2(-s["x"], -s["y"])) - s["heading"] + 180.0) % 360.0 - 180.0
            kw["zones"] = dict(name=["I", "II", "III"], center_rel_bearing=cb,
                               beacon_d_true_bearing=np.zeros(3), beacon_f_true_bearing=np.zeros(3))
        t0 = time.perf_counter()
        orders = eng.decide(k * dt, s, c, **kw)
        t_dec += time.perf_counter() - t0
        n_orders += len(orders)
        apply(s, orders, index)
        step(s, dt)
    return dict(us_per_decide=1e6 * t_dec / cycles, orders=n_orders, firings=eng.rule_firings,
                facts_written_per_cycle=eng.facts_written / cycles)


def case_big(n, k_contacts, cycles, dt, resolution):
    """n ships, each with its k nearest ships as contacts."""
    rng = np.random.default_rng(1)
    s = fleet(n, rng, area=60000.0)
    index = {k: i for i, k in enumerate(s["id"])}
    eng = OODEngine("open", resolution=resolution)
    t_dec, t_first, n_orders = 0.0, 0.0, 0
    for k in range(cycles + 1):
        d2 = (s["x"][:, None] - s["x"][None, :]) ** 2 + (s["y"][:, None] - s["y"][None, :]) ** 2
        np.fill_diagonal(d2, np.inf)
        nn = np.sort(np.argpartition(d2, k_contacts, axis=1)[:, :k_contacts], axis=1)
        own = np.repeat(np.arange(n), k_contacts)
        c = pair_geometry(s["x"], s["y"], s["heading"], s["speed"], own, nn.ravel())
        t0 = time.perf_counter()
        orders = eng.decide(k * dt, s, c)
        dt_call = time.perf_counter() - t0
        if k == 0:
            t_first = dt_call  # asserting every fact
        else:
            t_dec += dt_call
        n_orders += len(orders)
        apply(s, orders, index)
        step(s, dt)
    return dict(ms_first_cycle=1e3 * t_first, ms_per_decide=1e3 * t_dec / cycles, orders=n_orders,
                firings=eng.rule_firings, facts_written_per_cycle=eng.facts_written / (cycles + 1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=3000)
    ap.add_argument("--big-cycles", type=int, default=40)
    ap.add_argument("--dt", type=float, default=0.1, help="decision interval, s (0.1 = 10 Hz)")
    a = ap.parse_args()
    out = {"machine": f"{platform.node()} {platform.processor() or platform.machine()}",
           "python": platform.python_version()}
    for name, fn in [
        ("3 ships open, deadband", lambda: case_small(a.cycles, a.dt, False, None)),
        ("3 ships open, exact", lambda: case_small(a.cycles, a.dt, False, 0.0)),
        ("3 ships lake inputs, deadband", lambda: case_small(a.cycles, a.dt, True, None)),
        ("3 ships lake inputs, exact", lambda: case_small(a.cycles, a.dt, True, 0.0)),
        ("1000 ships x 5 contacts, deadband", lambda: case_big(1000, 5, a.big_cycles, a.dt, None)),
        ("1000 ships x 5 contacts, exact", lambda: case_big(1000, 5, a.big_cycles, a.dt, 0.0)),
    ]:
        r = fn()
        out[name] = {k: round(v, 2) if isinstance(v, float) else v for k, v in r.items()}
        print(f"{name:36s} {out[name]}", flush=True)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
