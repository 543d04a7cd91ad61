"""Tail chase vs proportional navigation for the SAM against crossing and head-on AIR targets.

Flies R seeded random engagements per geometry at once (vectorised over missiles and targets) with:
  tail-chase  the seed's rules: ordered heading = target bearing, ordered pitch = target elevation
  pn          pure 3-D proportional navigation (N from SAM.toml) from the end of the boost
  pn+pitch    tail chase until the velocity is within 20 deg of the line of sight, then PN
A shot is a first-pass hit if its closest approach on the first pass is inside the lethal radius; the
missile flies on (re-attacking in a stern chase) until it hits, runs out of fuel or meets the sea.
Usage: python bench/bench_guidance.py [--runs 200] [--dt 0.1] [--seed 1]   (last stdout line: JSON)
"""

from __future__ import annotations

import argparse
import json
import platform
import time

import numpy as np

from oodsim import units
from oodsim.dynamics import aircraft, missile
from oodsim.dynamics.air import load_air_class, unit_vector

LAWS = ("tail-chase", "pn", "pn+pitch")
HANDOFF_DEG = 20.0


def geometry(kind: str, n: int, rng: np.random.Generator):
    """Target starts (x, y, z, heading, speed) around a launcher at the origin."""
    beta = rng.uniform(0.0, 360.0, n)
    z = rng.uniform(15.0, 3000.0, n)
    speed = rng.uniform(450.0, 800.0, n)
    ub = np.stack([np.sin(np.radians(beta)), np.cos(np.radians(beta))])
    if kind == "head-on":  # inbound at 10-25 nmi, heading at the ship within +-5 deg
        rng_yd = units.nmi_to_yd(rng.uniform(10.0, 25.0, n))
        x, y = ub * rng_yd
        heading = units.norm360(beta + 180.0 + rng.uniform(-5.0, 5.0, n))
    else:  # crossing: passes 2-8 nmi from the ship, starting 3-10 nmi before its closest point
        offset = units.nmi_to_yd(rng.uniform(2.0, 8.0, n))
        lead = units.nmi_to_yd(rng.uniform(3.0, 10.0, n))
        heading = units.norm360(beta + 90.0)
        uh = np.stack([np.sin(np.radians(heading)), np.cos(np.radians(heading))])
        x, y = ub * offset - uh * lead
    return x, y, z, heading, speed


def fly(kind: str, law: str, n: int, dt: float, seed: int):
    """R engagements of one geometry under one law; per-shot arrays of outcomes."""
    rng = np.random.default_rng(seed)
    tgt = aircraft.AirState.create(*geometry(kind, n, rng))
    ap = aircraft.AirParams.create(n)
    ao = aircraft.AirOrders.hold(tgt)
    mp = missile.MissileParams.create(n)
    launcher = np.zeros((n, 3))
    launcher[:, 2] = 10.0
    brg, _, _ = missile.line_of_sight(launcher, tgt.position())
    m = missile.MissileState.launch(mp, 0.0, 0.0, 10.0, brg)
    hit = np.zeros(n, dtype=bool)
    t_hit = np.full(n, np.nan)
    closest = np.full(n, np.inf)  # running minimum on the first pass
    first_pass = np.full(n, np.nan)
    pn_on = np.zeros(n, dtype=bool)
    steps = int(np.ceil(mp.max_time[0] / dt)) + 1
    for k in range(steps):
        if not m.flying.any():
            break
        tc = missile.tail_chase(m, tgt.position())
        if law == "tail-chase":
            orders = tc
        else:
            pn = missile.proportional_navigation(m, tgt.position(), tgt.velocity(), mp.nav_gain)
            if law == "pn":
                pn_on = m.phase == missile.GUIDED
            else:
                _, elev, _ = missile.line_of_sight(m.position(), tgt.position())
                los = unit_vector(tc.heading, elev)
                look = np.degrees(np.arccos(np.clip(np.sum(los * m.velocity(), axis=-1) /
                                                    np.maximum(np.linalg.norm(m.velocity(), axis=-1), 1e-9), -1, 1)))
                pn_on |= (m.phase == missile.GUIDED) & (look < HANDOFF_DEG)
            sel = pn_on
            orders = missile.MissileOrders(heading=np.where(sel, np.nan, tc.heading),
                                           pitch=np.where(sel, np.nan, tc.pitch),
                                           turn_rate=np.where(sel, pn.turn_rate, np.nan),
                                           pitch_rate=np.where(sel, pn.pitch_rate, np.nan))
        m0, t0 = m.position(), tgt.position()
        was_flying = m.flying
        m = missile.step(m, mp, orders, dt)
        tgt = aircraft.step(tgt, ap, ao, dt)
        d, s = missile.closest_approach(m0, m.position(), t0, tgt.position())
        d = np.where(was_flying, d, np.inf)
        new_hit = was_flying & (d <= mp.lethal_radius)
        # first pass ends when the range starts to open (or at the first hit)
        open_now = np.isnan(first_pass) & (d > closest) & was_flying
        first_pass = np.where(open_now, closest, first_pass)
        first_pass = np.where(np.isnan(first_pass) & new_hit, d, first_pass)
        closest = np.where(np.isnan(first_pass), np.minimum(closest, d), closest)
        t_hit = np.where(new_hit, (k + s) * dt, t_hit)
        hit |= new_hit
        m.phase = np.where(new_hit, missile.HIT, m.phase)
    first_pass = np.where(np.isnan(first_pass), closest, first_pass)
    return hit, t_hit, first_pass


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--dt", type=float, default=0.1)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    radius = load_air_class("SAM").lethal_radius_yd
    t0 = time.perf_counter()
    rows = []
    for kind in ("crossing", "head-on"):
        for law in LAWS:
            hit, t_hit, fp = fly(kind, law, args.runs, args.dt, args.seed)
            first = fp <= radius
            rows.append({
                "geometry": kind, "law": law, "runs": args.runs,
                "first_pass_hit_rate": float(first.mean()),
                "hit_rate": float(hit.mean()),
                "median_time_to_intercept_s": float(np.nanmedian(t_hit)) if hit.any() else None,
                "median_first_pass_miss_yd": float(np.median(fp)),
                "p90_first_pass_miss_yd": float(np.percentile(fp, 90)),
            })
    wall = time.perf_counter() - t0
    print("| geometry | law | first-pass hits | hits (incl. re-attack) | median time to intercept (s) "
          "| median first-pass miss (yd) | 90th pct miss (yd) |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        tti = "-" if r["median_time_to_intercept_s"] is None else f"{r['median_time_to_intercept_s']:.1f}"
        print(f"| {r['geometry']} | {r['law']} | {100 * r['first_pass_hit_rate']:.0f} % | {100 * r['hit_rate']:.0f} % "
              f"| {tti} | {r['median_first_pass_miss_yd']:.1f} | {r['p90_first_pass_miss_yd']:.1f} |")
    out = {"runs": args.runs, "dt": args.dt, "seed": args.seed, "lethal_radius_yd": radius,
           "wall_seconds": round(wall, 2), "machine": f"{platform.machine()} {platform.processor() or ''}".strip(),
           "python": platform.python_version(), "rows": rows}
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
