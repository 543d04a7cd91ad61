"""Air entities of a run: helicopters (HELO), hostile aircraft (AIR) and the SAMs the cruiser fires.

`AirOps` owns their states in arrays (dynamics.helo / aircraft / missile), turns them into the CLIPS
fact arrays the OOD engine takes (helo, deck, missile, threat, box), carries out the engine's air
orders and launches, and steps them after the ships each physics step (a riding helicopter needs the
deck's pose at the end of the step).  The fuze (closest approach inside the lethal radius), flight time
and the sea end a missile's flight: `impact` and `miss` events; a hit removes the target.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from .. import units
from ..dynamics import aircraft, helo, missile as sam
from ..dynamics.air import concat, take
from ..sensing.box import box_cells
from ..shipclass import SHIP_CLASSES, VLS_CLASSES, ClassTable, DeckSpec
from ..world.scenario import EntitySpec


# Each ship class's helicopter deck and SAM launcher, from the [air_ops] section of its class file.
DECKS: Mapping[str, DeckSpec] = ClassTable(SHIP_CLASSES, lambda c: c.deck)
VLS: Mapping[str, tuple] = ClassTable(VLS_CLASSES, lambda c: c.vls)
LOS_OFF_NONE = 180.0
# A helo's orders are applied every cycle; an `order` event is logged when heading, speed or altitude
# moved beyond these (deg, kt, yd) since the last one logged, or the mode changed.
REPORT = (2.0, 1.0, 2.0)


def _empty_helos():
    return helo.HeloState.create([], [], [], [], [], n=0)


class AirOps:
    """HELO, AIR and SAM entities of one simulation (row i of each state = entity ids[i])."""

    def __init__(self, specs: list[EntitySpec], params: dict):
        self.p = params
        hs = [s for s in specs if s.cls == "HELO"]
        self.helo_ids = [s.id for s in hs]
        self.helo = helo.HeloState.create([s.x for s in hs], [s.y for s in hs], [s.z for s in hs],
                                          [s.heading for s in hs], [s.speed for s in hs], n=len(hs))
        self.helo_p = helo.HeloParams.create(len(hs))
        self.h_heading = self.helo.heading.copy()  # ordered values
        self.h_speed = self.helo.speed.copy()
        self.h_alt = self.helo.z.copy()
        self.h_mode = np.array(["fly"] * len(hs), dtype=object)
        self.h_on = np.array([None] * len(hs), dtype=object)
        # helo index -> last logged (heading, speed, altitude, mode): the start values first
        self._logged = {k: (float(self.h_heading[k]), float(self.h_speed[k]), float(self.h_alt[k]), "fly")
                        for k in range(len(hs))}
        ac = [s for s in specs if s.cls == "AIR"]
        self.air_ids = [s.id for s in ac]
        self.air = aircraft.AirState.create([s.x for s in ac], [s.y for s in ac], [s.z for s in ac],
                                            [s.heading for s in ac], [s.speed for s in ac], n=len(ac))
        self.air_p = aircraft.AirParams.create(len(ac))
        self.air_home = np.array([s.target for s in ac], dtype=object)  # ship id or None
        self.sam_ids: list[str] = []
        self.sam_target = np.array([], dtype=object)
        self.sam_shooter = np.array([], dtype=object)
        self.sam = None  # MissileState once the first one is fired
        self.sam_p = None
        self.sam_orders = None
        self.shots = 0
        self.gone: dict[str, str] = {}  # aircraft destroyed -> how (for the reason a later command is refused)
        self.counts = {"launches": 0, "impacts": 0, "misses": 0, "landings": 0, "takeoffs": 0}

    # ------------------------------------------------------------------ who is here
    @property
    def ids(self) -> list[str]:
        return list(self.helo_ids) + list(self.air_ids) + list(self.sam_ids)

    def classes(self) -> dict[str, str]:
        return {**{i: "HELO" for i in self.helo_ids}, **{i: "AIR" for i in self.air_ids},
                **{i: "SAM" for i in self.sam_ids}}

    def __len__(self) -> int:
        return len(self.helo_ids) + len(self.air_ids) + len(self.sam_ids)

    def pose(self) -> dict:
        """Every air entity's ids, classes and x, y, z, heading, pitch, roll, speed (kt), climb (kt) arrays."""
        h, a = self.helo, self.air
        parts = [(self.helo_ids, "HELO", h.x, h.y, h.z, h.heading, h.pitch, h.roll, h.speed,
                  units.yds_to_kts(h.climb_rate)),
                 (self.air_ids, "AIR", a.x, a.y, a.z, a.heading, a.pitch, a.roll, a.speed,
                  units.yds_to_kts(a.climb_rate))]
        if self.sam is not None and len(self.sam_ids):
            m = self.sam
            rad = np.radians(m.pitch)
            parts.append((self.sam_ids, "SAM", m.x, m.y, m.z, m.heading, m.pitch, 0.0 * m.x,
                          m.speed * np.cos(rad), m.speed * np.sin(rad)))
        out = {"ids": [], "classes": []}
        keys = ("x", "y", "z", "heading", "pitch", "roll", "speed", "climb")
        cols = {k: [] for k in keys}
        for ids, cls, *vals in parts:
            out["ids"] += list(ids)
            out["classes"] += [cls] * len(ids)
            for k, v in zip(keys, vals):
                cols[k].append(np.asarray(v, dtype=float))
        out.update({k: np.concatenate(v) if v else np.zeros(0) for k, v in cols.items()})
        return out

    # ------------------------------------------------------------------ facts for the OOD
    def _decks(self, fleet):
        """Aim point (x, y), heading, speed, z and footprint of every ship's deck (arrays over ships)."""
        s = fleet.state
        spec = [DECKS[c] for c in fleet.classes]
        fwd = np.array([d.aim_fwd for d in spec]) * fleet.length
        ax, ay = helo.deck_point(s.x, s.y, s.heading, fwd, 0.0)
        return (ax, ay, s.heading, fleet.speed_kts, np.array([d.z for d in spec]),
                np.array([d.half_length for d in spec]), np.array([d.half_width for d in spec]))

    def facts(self, fleet, area=None) -> dict:
        """Fact arrays for OODEngine.decide: helos, decks, missiles, threats and the helos' boxes."""
        out = {"helos": None, "decks": None, "missiles": None, "threats": None, "boxes": None}
        nh, ns = len(self.helo_ids), len(fleet)
        h = self.helo
        if nh:
            out["helos"] = {"id": self.helo_ids, "x": h.x, "y": h.y, "z": h.z, "heading": h.heading,
                            "speed": h.speed, "ordered_heading": self.h_heading, "ordered_speed": self.h_speed,
                            "ordered_altitude": self.h_alt, "mode": self.h_mode,
                            "riding": np.where(h.riding, "yes", "no")}
            ax, ay, dh, dv, dz, hl, hw = self._decks(fleet)
            hi, si = np.repeat(np.arange(nh), ns), np.tile(np.arange(ns), nh)
            fwd, stbd = helo.deck_offset(h.x[hi], h.y[hi], ax[si], ay[si], dh[si])
            bx, by = helo.deck_point(ax[si], ay[si], dh[si], -self.p["helo_astern"], 0.0)
            ih, ispd = self._closing(h.x[hi], h.y[hi], ax[si], ay[si], dh[si], dv[si])
            out["decks"] = {
                "helo": [self.helo_ids[i] for i in hi], "ship": [fleet.ids[j] for j in si],
                "class": [fleet.classes[j] for j in si],
                "bearing": units.bearing_to(ax[si] - h.x[hi], ay[si] - h.y[hi]),
                "range": np.hypot(ax[si] - h.x[hi], ay[si] - h.y[hi]), "fwd": fwd, "stbd": stbd, "z": dz[si],
                "ship_heading": dh[si], "ship_speed": dv[si],
                "heading_error": units.norm180(dh[si] - h.heading[hi]),
                "over": np.where((np.abs(fwd) <= hl[si]) & (np.abs(stbd) <= hw[si]), "yes", "no"),
                "astern_bearing": units.bearing_to(bx - h.x[hi], by - h.y[hi]),
                "astern_range": np.hypot(bx - h.x[hi], by - h.y[hi]),
                "intercept_heading": ih, "intercept_speed": ispd}
            if area is not None:
                out["boxes"] = {"own": self.helo_ids, "kind": "helo", "heading": h.heading,
                                "ordered_heading": self.h_heading,
                                "cell": box_cells(h.x, h.y, area, self.p["box_helo_margin"])}
        shooters = [j for j, c in enumerate(fleet.classes) if c in VLS]
        na = len(self.air_ids)
        if shooters and na:
            si, ai = np.repeat(shooters, na), np.tile(np.arange(na), len(shooters))
            s = fleet.state
            d = self.air.position()[ai] - np.stack([s.x[si], s.y[si], np.zeros(len(si))], axis=-1)
            horiz = np.hypot(d[:, 0], d[:, 1])
            out["threats"] = {"own": [fleet.ids[j] for j in si], "other": [self.air_ids[i] for i in ai],
                              "class": "AIR", "range": np.hypot(horiz, d[:, 2]),
                              "bearing": units.bearing_to(d[:, 0], d[:, 1]),
                              "elevation": np.degrees(np.arctan2(d[:, 2], horiz))}
        if self.sam is not None and len(self.sam_ids):
            m = self.sam
            ti = self._target_index()
            ok = ti >= 0
            tpos = np.where(ok[:, None], self.air.position()[np.maximum(ti, 0)] if na else 0.0, m.position())
            tvel = np.where(ok[:, None], self.air.velocity()[np.maximum(ti, 0)] if na else 0.0, 0.0)
            brg, elev, rng = sam.line_of_sight(m.position(), tpos)
            mv = m.velocity()
            bd, ed, closing = sam.los_rates(m.position(), mv, tpos, tvel)
            r = tpos - m.position()
            cosang = np.sum(r * mv, axis=-1) / np.maximum(np.linalg.norm(r, axis=-1) * np.linalg.norm(mv, axis=-1),
                                                          1e-9)
            off = np.where(np.linalg.norm(mv, axis=-1) > 1e-6, np.degrees(np.arccos(np.clip(cosang, -1, 1))),
                           LOS_OFF_NONE)
            out["missiles"] = {"id": self.sam_ids, "target": [str(t) for t in self.sam_target],
                               "phase": np.where(m.phase == sam.BOOST, "boost", "guided"),
                               "heading": m.heading, "pitch": m.pitch, "speed": m.speed, "target_bearing": brg,
                               "target_elevation": elev, "target_range": rng, "bearing_rate": bd,
                               "elevation_rate": ed, "closing": closing, "los_off": off, "time": m.time}
        return out

    def _closing(self, x, y, ax, ay, ship_heading, ship_kts):
        """Heading (deg) and speed (kt) of the velocity that keeps the ship's velocity and closes on her
        aim point at min(range / helo_close_time, the approach speed - her speed): v = v_ship + c r^."""
        p = self.p
        vs = units.kts_to_yds(ship_kts)
        c_max = np.maximum(units.kts_to_yds(np.maximum(p["helo_speed_factor"] * ship_kts, p["helo_min_approach"])) - vs,
                           0.0)
        dx, dy = ax - x, ay - y
        r = np.hypot(dx, dy)
        c = np.minimum(c_max, r / p["helo_close_time"]) / np.maximum(r, 1e-9)
        psi = np.radians(ship_heading)
        vx, vy = vs * np.sin(psi) + c * dx, vs * np.cos(psi) + c * dy
        return np.where(np.hypot(vx, vy) > 1e-6, units.bearing_to(vx, vy), ship_heading), \
            units.yds_to_kts(np.hypot(vx, vy))

    def _target_index(self) -> np.ndarray:
        index = {a: i for i, a in enumerate(self.air_ids)}
        return np.array([index.get(t, -1) for t in self.sam_target], dtype=int)

    # ------------------------------------------------------------------ orders from the OOD
    def apply(self, sim, air_orders, launches) -> None:
        """Carry out this cycle's air orders (helo flight/ride/hover, missile guidance) and launches."""
        hindex = {i: k for k, i in enumerate(self.helo_ids)}
        mindex = {i: k for k, i in enumerate(self.sam_ids)}
        for o in air_orders:
            if o.entity in hindex:
                self._order_helo(sim, hindex[o.entity], o)
            elif o.entity in mindex:
                k = mindex[o.entity]
                so = self.sam_orders
                rates = np.isfinite(o.turn_rate) and np.isfinite(o.pitch_rate)
                so.heading[k] = np.nan if rates else o.heading
                so.pitch[k] = np.nan if rates else o.pitch
                so.turn_rate[k] = o.turn_rate if rates else np.nan
                so.pitch_rate[k] = o.pitch_rate if rates else np.nan
        for la in launches:
            self.launch(sim, la.shooter, la.target, la.rules, la.why)

    def _order_helo(self, sim, k: int, o) -> None:
        """Apply a helo's air order; log it when it moved beyond REPORT from the last one logged."""
        h = self.helo
        mode = o.mode or self.h_mode[k]
        before = self.h_mode[k]
        if before == "ride" and mode != "ride":  # lifting off: fly on from the deck's heading and speed
            self.h_heading[k], self.h_speed[k], self.h_alt[k] = h.heading[k], h.speed[k], h.z[k]
        if np.isfinite(o.heading):
            self.h_heading[k] = units.norm360(o.heading)
        if np.isfinite(o.speed):
            self.h_speed[k] = o.speed
        if np.isfinite(o.altitude):
            self.h_alt[k] = o.altitude
        if o.on is not None:
            self.h_on[k] = o.on
        self.h_mode[k] = mode
        now = (float(self.h_heading[k]), float(self.h_speed[k]), float(self.h_alt[k]), mode)
        last = self._logged[k]
        moved = last[3] != mode or abs(units.norm180(now[0] - last[0])) > REPORT[0] \
            or abs(now[1] - last[1]) > REPORT[1] or abs(now[2] - last[2]) > REPORT[2]
        if not moved:
            return
        self._logged[k] = now
        t = round(sim.t, 3)
        sim.stats.orders += 1
        sim.emit({"t": t, "entity": self.helo_ids[k], "kind": "order", "heading": round(now[0], 1),
                  "speed": round(now[1], 2), "altitude": round(now[2], 1), "mode": mode,
                  "prev_heading": round(last[0], 1), "prev_speed": round(last[1], 2),
                  "rules": list(o.rules), "why": o.why})
        if mode == "ride" and before != "ride":
            self.counts["landings"] += 1
            sim.emit({"t": t, "entity": self.helo_ids[k], "kind": "land", "on": self.h_on[k],
                      "x": float(h.x[k]), "y": float(h.y[k]), "z": float(h.z[k])})
        elif before == "ride" and mode != "ride":
            self.counts["takeoffs"] += 1
            sim.emit({"t": t, "entity": self.helo_ids[k], "kind": "takeoff", "from": self.h_on[k],
                      "x": float(h.x[k]), "y": float(h.y[k]), "z": float(h.z[k])})
        if mode == "hover" and before != "hover":
            sim.emit({"t": t, "entity": self.helo_ids[k], "kind": "hover", "on": self.h_on[k],
                      "x": float(h.x[k]), "y": float(h.y[k]), "z": float(h.z[k])})

    def launch(self, sim, shooter: str, target: str, rules=(), why: str = "") -> str:
        """A SAM leaves the shooter's VLS toward `target` (an AIR id); returns its id."""
        f = sim.fleet
        j = f.ids.index(shooter)
        s = f.state
        frac, z = VLS.get(f.classes[j], (0.0, 8.0))
        x, y = helo.deck_point(s.x[j], s.y[j], s.heading[j], frac * f.length[j], 0.0)
        ti = self.air_ids.index(target)
        bearing = float(units.bearing_to(self.air.x[ti] - x, self.air.y[ti] - y))
        self.shots += 1
        mid = f"SAM-{self.shots}"
        p1 = sam.MissileParams.create(1)
        m1 = sam.MissileState.launch(p1, x, y, z, bearing)
        o1 = sam.MissileOrders.steer(bearing, 90.0, n=1)  # keep rising until the rules pitch it over
        if self.sam is None or not self.sam_ids:
            self.sam, self.sam_p, self.sam_orders = m1, p1, o1
        else:
            self.sam, self.sam_p, self.sam_orders = concat(self.sam, m1), concat(self.sam_p, p1), \
                concat(self.sam_orders, o1)
        self.sam_ids.append(mid)
        self.sam_target = np.append(self.sam_target, np.array([target], dtype=object))
        self.sam_shooter = np.append(self.sam_shooter, np.array([shooter], dtype=object))
        self.counts["launches"] += 1
        sim.emit({"t": round(sim.t, 3), "entity": mid, "kind": "launch", "shooter": shooter, "target": target,
                  "x": float(x), "y": float(y), "z": float(z), "heading": round(bearing, 1),
                  "rules": list(rules), "why": why})
        return mid

    # ------------------------------------------------------------------ physics
    def step(self, sim, dt: float) -> None:
        """Advance helos, aircraft and missiles by dt (after the ships: decks are at the end of the step)."""
        f = sim.fleet
        if self.helo_ids:
            o = helo.HeloOrders.hold(self.helo)
            o.heading, o.speed, o.altitude = self.h_heading.copy(), self.h_speed.copy(), self.h_alt.copy()
            o.ride = self.h_mode == "ride"
            if o.ride.any():
                ax, ay, dh, dv, dz, _, _ = self._decks(f)
                j = np.array([f.ids.index(s) if s in f.ids else 0 for s in self.h_on])
                o.deck_x, o.deck_y, o.deck_heading, o.deck_speed, o.deck_z = ax[j], ay[j], dh[j], dv[j], dz[j]
            self.helo = helo.step(self.helo, self.helo_p, o, dt)
        a0 = self.air.position()
        if self.air_ids:
            o = aircraft.AirOrders.hold(self.air)
            index = {sid: i for i, sid in enumerate(f.ids)}
            j = np.array([index.get(t, -1) if t is not None else -1 for t in self.air_home])
            homing = j >= 0
            o.home_x = np.where(homing, f.state.x[np.maximum(j, 0)], np.nan)
            o.home_y = np.where(homing, f.state.y[np.maximum(j, 0)], np.nan)
            self.air = aircraft.step(self.air, self.air_p, o, dt)
        if self.sam is not None and self.sam_ids:
            self._step_missiles(sim, a0, dt)

    def _step_missiles(self, sim, a0, dt: float) -> None:
        m0 = self.sam
        flying0 = m0.flying
        m1 = sam.step(m0, self.sam_p, self.sam_orders, dt)
        ti = self._target_index()
        has = ti >= 0
        a1 = self.air.position()
        if len(self.air_ids):
            t0, t1 = a0[np.maximum(ti, 0)], a1[np.maximum(ti, 0)]
            dist, s_star = sam.closest_approach(m0.position(), m1.position(), t0, t1)
        else:
            dist, s_star = np.full(len(ti), np.inf), np.zeros(len(ti))
        hit = flying0 & has & (dist <= self.sam_p.lethal_radius)
        t = round(sim.t + dt, 3)
        destroyed = set()
        for k in np.flatnonzero(hit):
            tg = self.sam_target[k]
            if tg in destroyed:  # two missiles on one target in the same step: the first one counts
                hit[k] = False
                continue
            destroyed.add(tg)
            self.gone[tg] = f"destroyed by {self.sam_ids[k]} at {t:g} s"
            p = m0.position()[k] + s_star[k] * (m1.position()[k] - m0.position()[k])
            self.counts["impacts"] += 1
            sim.emit({"t": t, "entity": self.sam_ids[k], "kind": "impact", "target": tg,
                      "shooter": self.sam_shooter[k], "miss_distance_yd": round(float(dist[k]), 2),
                      "flight_time_s": round(float(m1.time[k]), 2),
                      "x": float(p[0]), "y": float(p[1]), "z": float(p[2])})
        lost = flying0 & ~hit & (~has | np.isin(self.sam_target, list(destroyed)))
        ended = flying0 & ~hit & (m1.phase == sam.MISS)
        for k in np.flatnonzero(ended | lost):
            reason = "target lost" if lost[k] else ("sea" if m1.z[k] < 0 else "flight time")
            self.counts["misses"] += 1
            sim.emit({"t": t, "entity": self.sam_ids[k], "kind": "miss", "target": self.sam_target[k],
                      "shooter": self.sam_shooter[k], "reason": reason,
                      "flight_time_s": round(float(m1.time[k]), 2),
                      "x": float(m1.x[k]), "y": float(m1.y[k]), "z": float(m1.z[k])})
        keep = ~(hit | ended | lost) & m1.flying
        self.sam = take(m1, keep)
        self.sam_p, self.sam_orders = take(self.sam_p, keep), take(self.sam_orders, keep)
        self.sam_ids = [i for i, k in zip(self.sam_ids, keep) if k]
        self.sam_target, self.sam_shooter = self.sam_target[keep], self.sam_shooter[keep]
        if destroyed:
            alive = ~np.isin(np.array(self.air_ids, dtype=object), list(destroyed))
            self.air, self.air_p = take(self.air, alive), take(self.air_p, alive)
            self.air_home = self.air_home[alive]
            self.air_ids = [i for i, k in zip(self.air_ids, alive) if k]

    # ------------------------------------------------------------------ outputs
    def track_columns(self) -> tuple[list, list, dict]:
        """ids, classes and tracks.csv columns (x, y, z, heading, speed, turn_rate, roll, pitch)."""
        p = self.pose()
        sam_rows = np.array([c == "SAM" for c in p["classes"]], dtype=bool)
        speed = np.where(sam_rows, np.hypot(p["speed"], p["climb"]), p["speed"])  # SAM: along its path
        return p["ids"], p["classes"], {"x": p["x"], "y": p["y"], "z": p["z"], "heading": p["heading"],
                                        "speed": speed, "roll": p["roll"], "pitch": p["pitch"]}
