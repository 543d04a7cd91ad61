"""The simulation loop: sense -> decide (CLIPS) -> act (dynamics) -> publish, on one clock.

Time is t = k * dt (no accumulated drift).  Physics runs every step; the OOD decides every
`physics_hz / decision_hz` steps.  Observers (recorder, DIS, viewer) read the state after each step;
the core never imports them.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree


from ..dynamics.ship import load_kernels as load_physics_kernels, step as physics_step
from ..errors import CommandRefused, UserError
from ..sensing.contacts import contacts as sense_contacts
from ..sensing.hulls import hull_aground, hull_overlaps
from ..sensing.shore import shore_ahead
from ..sensing.zones import zone_info
from ..shipclass import ClassTable
from ..world.scenario import SURFACE_CLASSES, Scenario
from ..sensing.box import box_cells
from ..sensing.geometry import DENSE_SHIPS
from ..sensing.neighbours import NeighbourList
from .air_ops import AirOps
from .cycle import FusedCycle
from .fleet import Fleet
from .refusal import why_refused
from .scripted import PortTurns
from .situation import OODInputs

SENSOR_RANGE_YD = 12000.0  # contacts reported to the OOD: the rules act inside 12,000 yd (act-range)
# hull length x beam (yd) of remote ships by guessed class, for collision checks
REMOTE_DIMENSIONS = ClassTable(SURFACE_CLASSES, lambda c: (c.length_yd, c.beam_yd))


@dataclass
class RunStats:
    decision_cycles: int = 0
    orders: int = 0
    rule_firings: int = 0
    collisions: int = 0
    groundings: int = 0
    refused: int = 0  # user commands no rule could carry out
    min_separation_yd: float = float("inf")
    wall_seconds: float = 0.0


@dataclass
class SimOptions:
    decision_hz: float = 10.0
    physics_hz: float = 10.0
    rule_files: tuple = ()
    builtin_rules: bool = True
    sensor_range_yd: float = SENSOR_RANGE_YD
    fused_cycle: bool = True  # small fleets of our own: one kernel call a cycle (sim/cycle.py)
    engines: str | None = None  # "shared" | "per-ship" (ood/per_ship.py); None: the scenario's
    params: dict = field(default_factory=dict)


class Simulation:
    """One scenario's world: the fleet, its OODs and the clock."""

    def __init__(self, scenario: Scenario, options: SimOptions | None = None):
        from ..ood.per_ship import make_engine  # (ood/: the package that owns clipspy)

        self.scenario = scenario
        self.opt = options or SimOptions()
        ratio = self.opt.physics_hz / self.opt.decision_hz
        if self.opt.decision_hz <= 0 or ratio < 1 or abs(ratio - round(ratio)) > 1e-9:
            raise UserError(f"--physics-hz {self.opt.physics_hz:g} must be a whole multiple of "
                            f"--decision-hz {self.opt.decision_hz:g}")
        self.steps_per_decision = int(round(ratio))
        self.dt = 1.0 / self.opt.physics_hz
        self.fleet = Fleet.from_specs([e for e in scenario.entities if e.cls in SURFACE_CLASSES])
        self.port_turns = PortTurns(self.fleet, [e for e in scenario.entities if e.cls in SURFACE_CLASSES])
        air_specs = [e for e in scenario.entities if e.cls not in SURFACE_CLASSES]
        params = dict(self.opt.params or {})
        if scenario.guidance == "pn":
            params.setdefault("missile_pn", 1.0)
        self.engine = make_engine(self.opt.engines or scenario.engines, world=scenario.world,
                                  extra_rule_files=tuple(scenario.rules) + tuple(self.opt.rule_files),
                                  builtin=self.opt.builtin_rules, params=params or None,
                                  avoidance=scenario.avoidance, air=bool(air_specs), chart=scenario.chart)
        self.inputs = OODInputs(self.fleet)
        self.air = AirOps(air_specs, self.engine.params)  # helicopters, hostile aircraft, SAMs in flight
        self.k = 0
        self.stats = RunStats()
        self.observers: list = []
        self._touching: set = set()
        self._aground = np.zeros(len(self.fleet), dtype=bool)
        self._any_aground = False
        self._ood_bytes, self._ood_any = None, False
        self._last_contacts = None  # the general path's contact table of the last cycle
        self._fused = FusedCycle(self) if self.opt.fused_cycle and 0 < len(self.fleet) <= DENSE_SHIPS else None
        if self._fused is not None:
            self._fused.run()  # load its compiled code now (it only reads the state), not in the first cycle
        load_physics_kernels()
        self._fused_k = -1  # step of the last fused cycle
        self._fused_incidents = None  # (hull pairs, aground, any aground) of that cycle
        self._picture = None  # (step k, surface_picture() result, the remote tracks it saw) cache
        self._step_pairs = (-1, None, 0.0)  # (step k, ship pairs within the sensor range, that range)
        self.remote = None  # remote entities (e.g. heard on DIS): ids, classes, x, y, z, heading, speed arrays
        self._remote_cache = None  # see _remote_rows
        self._neighbours = NeighbourList()  # ship pairs within the sensor range, kept between cycles
        self._fleet_index = (None, {})  # (fleet.ids, id -> index) for applying orders
        self._pending: list[dict] = []  # user commands waiting for the next decision cycle
        self._scripted = sorted(scenario.commands, key=lambda c: c.t)

    @property
    def t(self) -> float:
        return self.k * self.dt

    # -- events -------------------------------------------------------------------------------
    def emit(self, record: dict) -> None:
        for obs in self.observers:
            obs.on_event(self, record)

    # -- user commands (scenario [[command]] entries, the viewer, the console) -----------------

    def command(self, entity: str, order: str, on: str | None = None, target: str | None = None) -> dict:
        """Queue a user command for the next decision cycle; it reaches CLIPS as a `command` fact.

        One that cannot be carried out now (unknown or gone entity, wrong order ...) is a `refused`
        event and raises CommandRefused (a UserError); the run goes on.
        """
        reason = why_refused(self, entity, order, on, target)
        if reason:
            raise self.refuse(entity, order, on or target, reason)
        record = {"t": round(self.t, 3), "entity": entity, "order": order, "on": on or target}
        self._pending.append(record)
        self.emit({**record, "kind": "command"})
        return record

    def refuse(self, entity, order, ref, reason: str) -> CommandRefused:
        """Log and count a command that cannot be carried out; returns the error for the caller to raise."""
        self.stats.refused += 1
        self.emit({"t": round(self.t, 3), "entity": entity or "", "kind": "refused", "order": order,
                   "on": ref, "reason": reason})
        return CommandRefused(f"{order} refused: {reason}")

    def _due_commands(self) -> list[dict]:
        while self._scripted and self._scripted[0].t <= self.t + 1e-9:
            c = self._scripted.pop(0)
            try:
                self.command(c.entity, c.order, c.on, c.target)
            except CommandRefused:  # logged and counted: a stale order never ends the run
                pass
        out, self._pending = self._pending, []
        return out

    # -- one decision cycle ------------------------------------------------------------------
    def surface_picture(self):
        """Local ships followed by remote surface ships: ids, x, y, heading, speed, length, beam arrays
        (built once per step: sensing, orders, separation and collision checks share it)."""
        if self._picture is not None and self._picture[0] == self.k and self._picture[2] is self.remote:
            return self._picture[1]
        # keyed by the remote tracks too: an observer may hand over new ones after this step's picture was made
        self._picture = (self.k, self._build_picture(), self.remote)
        return self._picture[1]

    def _build_picture(self):
        f, s = self.fleet, self.fleet.state
        pic = {"ids": f.ids, "x": s.x, "y": s.y, "heading": s.heading, "speed": f.speed_kts,
               "length": f.length, "beam": f.beam}
        r = self.remote
        if r is None or len(r) == 0:
            return pic, 0
        idx, ids, dims = self._remote_rows(r)
        if not len(idx):
            return pic, 0
        pic = {"ids": ids, "x": np.concatenate([s.x, r.x[idx]]), "y": np.concatenate([s.y, r.y[idx]]),
               "heading": np.concatenate([s.heading, r.course[idx]]),
               "speed": np.concatenate([f.speed_kts, r.speed[idx]]),
               "length": np.concatenate([f.length, dims[:, 0]]), "beam": np.concatenate([f.beam, dims[:, 1]])}
        return pic, len(idx)

    def _remote_rows(self, r):
        """The remote surface ships' rows in r, the picture's ids (ours, then theirs) and their guessed
        hull dimensions; kept while the receiver's track set (r.view) and the surface subset stay the
        same, so the picture's id list is the same object from cycle to cycle (the frames' keys too)."""
        c = self._remote_cache
        same_tracks = c is not None and r.view is not None and r.view is c[0] and self.fleet.ids is c[1]
        if same_tracks:
            surface_class = c[2]
        else:
            surface_class = np.array([cls in SURFACE_CLASSES for cls in r.classes], dtype=bool)
        idx = np.flatnonzero(surface_class & (np.asarray(r.z) < 20.0))
        if same_tracks and np.array_equal(idx, c[3]):
            return c[3], c[4], c[5]
        dims = np.array([REMOTE_DIMENSIONS[r.classes[i]] for i in idx.tolist()]).reshape(-1, 2)
        ids = list(self.fleet.ids) + [r.ids[i] for i in idx.tolist()]
        self._remote_cache = (r.view, self.fleet.ids, surface_class, idx, ids, dims)
        return idx, ids, dims

    def sense(self):
        f, s = self.fleet, self.fleet.state
        pic, _ = self.surface_picture()
        r = self.opt.sensor_range_yd
        # rows for our own ships only: remote ships are contacts, they decide for themselves
        if len(pic["ids"]) > DENSE_SHIPS:
            nl = self._neighbours
            ids = nl.contact_ids(pic["ids"], pic["x"], pic["y"], r, len(f))
            self._step_pairs = (self.k, nl.candidates, r)  # (every pair within r: the hull check's candidates)
        else:
            ids = None
            self._step_pairs = (self.k, None, r)
        con = sense_contacts(pic["x"], pic["y"], pic["heading"], pic["speed"], r, observers=len(f), ids=ids)
        heading = s.heading
        chart = self.scenario.chart
        shore = shore_ahead(s.x, s.y, heading, chart) if chart is not None else None
        zones = zone_info(s.x, s.y, heading, chart) if chart is not None and chart.zones else None
        return con, shore, zones

    def air_inputs(self) -> dict:
        """Box, helo, deck, missile and threat fact arrays for the OOD (None where there are none)."""
        area = self.scenario.area if self.scenario.world == "box" else None
        facts = self.air.facts(self.fleet, area)
        if area is not None:
            s = self.fleet.state
            ships = {"own": self.fleet.ids, "kind": "ship", "heading": s.heading, "ordered_heading": s.ordered_heading,
                     "cell": box_cells(s.x, s.y, area, self.engine.params["box_margin"])}
            helos = facts["boxes"]
            facts["boxes"] = ships if helos is None else {
                k: (list(ships[k]) + list(helos[k]) if k in ("own", "cell") else
                    np.concatenate([np.broadcast_to(ships[k], len(ships["own"])),
                                    np.broadcast_to(helos[k], len(helos["own"]))])) for k in ships}
        return facts

    @property
    def last_contacts(self):
        """The contact table of the last decision cycle (after a fused cycle: of the present picture,
        computed on first use)."""
        if self._fused_k >= 0 and self._last_contacts is None:
            pic, _ = self.surface_picture()
            self._last_contacts = sense_contacts(pic["x"], pic["y"], pic["heading"], pic["speed"],
                                                 self.opt.sensor_range_yd)
        return self._last_contacts

    def _any_ood(self) -> bool:
        """Does the OOD drive any of our ships (fleet.ood, re-read only when it changed)?"""
        b = self.fleet.ood.tobytes()
        if b != self._ood_bytes:
            self._ood_bytes, self._ood_any = b, bool(self.fleet.ood.any())
        return self._ood_any

    def _fusable(self) -> bool:
        """This cycle can be one FusedCycle call: our own surface ships only, not the box world."""
        return (self._fused is not None and (self.remote is None or len(self.remote) == 0) and not len(self.air)
                and self.scenario.world != "box")

    def _fused_frames(self):
        """Sensing, fact frames and incident checks of this cycle in one kernel call (sim/cycle.py)."""
        frames = self._fused.frames(self.inputs)
        o = self._fused.out
        self._fused_k, self._last_contacts = self.k, None
        self._fused_incidents = (o.pairs[:int(o.info[1])], o.aground, o.info[3] > 0)
        nearest = o.info[2]
        if nearest < self.stats.min_separation_yd:
            self.stats.min_separation_yd = float(nearest)
        return frames

    def decide(self) -> None:
        if self._fusable():
            frames = self._fused_frames()
            commands = self._due_commands()
            if not commands and not self._any_ood():
                return
            air = {}
        else:
            self._fused_k = -1
            con, shore, zones = self.sense()
            self._last_contacts = con
            self._track_separation(con)
            commands = self._due_commands()
            if not self._any_ood() and not len(self.air) and not commands:
                return
            pic, n_remote = self.surface_picture()
            frames = self.inputs.frames(con, shore, zones, pic if n_remote else None)
            air = self.air_inputs() if len(self.air) or self.scenario.world == "box" else {}
        ships, contacts, shore_f, zones_f = frames
        orders = self.engine.decide(self.t, ships, contacts, shore_f, zones_f, commands=commands, **air)
        if self.engine.air_orders or self.engine.launches:
            self.air.apply(self, self.engine.air_orders, self.engine.launches)
        for n in self.engine.notices:
            self.stats.refused += n["kind"] == "refused"
            self.emit({"t": round(self.t, 3), **n, **({"reason": n["why"]} if n["kind"] == "refused" else {})})
        self.stats.decision_cycles += 1
        self.stats.rule_firings = self.engine.rule_firings
        if not orders:
            return
        if self._fleet_index[0] is not self.fleet.ids:
            self._fleet_index = (self.fleet.ids, {sid: i for i, sid in enumerate(self.fleet.ids)})
        index = self._fleet_index[1]
        s = self.fleet.state
        for o in orders:
            i = index[o.ship]
            if not self.fleet.ood[i]:
                continue
            prev_h, prev_s = float(s.ordered_heading[i]), float(s.ordered_speed[i])
            self.fleet.order(i, o.heading, o.speed)
            self.stats.orders += 1
            self.emit({"t": round(self.t, 3), "entity": o.ship, "kind": "order",
                       "heading": round(float(s.ordered_heading[i]), 1), "speed": round(float(s.ordered_speed[i]), 2),
                       "prev_heading": round(prev_h, 1), "prev_speed": round(prev_s, 2),
                       "rules": list(o.rules), "why": o.why})

    def _track_separation(self, con) -> None:
        """Smallest centre-to-centre distance between two surface ships (local or remote) so far."""
        if len(con.range_yd):
            closest = float(con.range_yd.min())
        else:  # nobody within sensor range: the nearest pair all the same
            pic, _ = self.surface_picture()
            if len(pic["ids"]) < 2:
                return
            closest = float(cKDTree(np.column_stack([pic["x"], pic["y"]])).query(
                np.column_stack([pic["x"], pic["y"]]), k=2)[0][:, 1].min())
        self.stats.min_separation_yd = min(self.stats.min_separation_yd, closest)

    # -- incidents -----------------------------------------------------------------------------
    def check_incidents(self) -> None:
        if self._fused_k == self.k:
            pairs, aground, any_aground = self._fused_incidents
            if not len(pairs) and not self._touching and not any_aground and not self._any_aground:
                return  # the usual cycle: nothing touching, nothing was
        else:
            pairs = aground = None
        f, s = self.fleet, self.fleet.state
        pic, _ = self.surface_picture()
        x, y = pic["x"], pic["y"]
        if pairs is None:
            k, candidates, r = self._step_pairs
            pairs = hull_overlaps(x, y, pic["heading"], pic["length"], pic["beam"],
                                  candidates=candidates if k == self.k else None, candidates_range=r)
        now = {(pic["ids"][i], pic["ids"][j]): (i, j) for i, j in pairs}
        for a, b in sorted(now.keys() - self._touching):
            i, j = now[a, b]
            self.stats.collisions += 1
            self.emit({"t": round(self.t, 3), "entity": a, "kind": "collision", "other": b,
                       "x": float(x[i]), "y": float(y[i]), "range_yd": float(np.hypot(x[i] - x[j], y[i] - y[j]))})
        self._touching = set(now)
        chart = self.scenario.chart
        if chart is not None:
            if aground is None:
                aground = hull_aground(s.x, s.y, s.heading, f.length, f.beam, chart)
            for i in np.flatnonzero(aground & ~self._aground):
                self.stats.groundings += 1
                self.emit({"t": round(self.t, 3), "entity": f.ids[i], "kind": "grounding",
                           "x": float(s.x[i]), "y": float(s.y[i])})
            self._aground = aground.copy()  # (the fused cycle's is a buffer)
            self._any_aground = bool(aground.any())

    # -- the loop ------------------------------------------------------------------------------
    def step(self) -> None:
        if self.k % self.steps_per_decision == 0:
            self.decide()
            self.check_incidents()
            if self.port_turns:
                self.port_turns.apply(self)
        physics_step(self.fleet.state, self.fleet.params, self.dt)
        if len(self.air):
            self.air.step(self, self.dt)  # after the ships: a helo riding a deck needs its end-of-step pose
        self.k += 1
        for obs in self.observers:
            obs.on_step(self)

    def run(self, duration: float, progress=None, realtime_rate: float | None = None) -> RunStats:
        """Run for `duration` simulated seconds; `progress(t)` is called about once per simulated second."""
        n_steps = int(round(duration / self.dt))
        start = time.perf_counter()
        per_second = max(1, int(round(1.0 / self.dt)))
        try:
            for _ in range(n_steps):
                self.step()
                if self.k % per_second == 0:
                    if progress is not None:
                        progress(self.t)
                    if realtime_rate:
                        ahead = self.t / realtime_rate - (time.perf_counter() - start)
                        if ahead > 0:
                            time.sleep(ahead)
        finally:
            self.stats.wall_seconds = time.perf_counter() - start
        return self.stats

    def summary(self, complete: bool = True) -> dict:
        st = self.stats
        return {
            "scenario": self.scenario.name,
            "world": self.scenario.world,
            "seed": self.scenario.seed,
            "sim_seconds": round(self.t, 3),
            "wall_seconds": round(st.wall_seconds, 3),
            "realtime_factor": round(self.t / st.wall_seconds, 1) if st.wall_seconds > 0 else None,
            "entities": len(self.scenario.entities),
            "decision_hz": self.opt.decision_hz,
            "engines": self.opt.engines or self.scenario.engines,
            "physics_hz": self.opt.physics_hz,
            "decision_cycles": st.decision_cycles,
            "orders": st.orders,
            "rule_firings": st.rule_firings,
            "collisions": st.collisions,
            "groundings": st.groundings,
            "min_separation_yd": round(st.min_separation_yd, 1) if np.isfinite(st.min_separation_yd) else None,
            **self.air.counts, "refused_commands": st.refused,
            "complete": complete,
        }


