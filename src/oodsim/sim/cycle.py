"""One compiled call per decision cycle for a small fleet of our own: sensing, fact rows, incidents.

With three ships the arithmetic of a cycle (contacts, shore rays, zones, the rows CLIPS reads, hull
overlaps and groundings) is a few microseconds; a dozen separate kernels with their Python glue cost
ten times that.  `FusedCycle` makes the same numbers as the general path (sense -> OODInputs.frames
-> check_incidents: tests/test_cycle.py compares them cycle by cycle) in one kernel call.  The
simulation uses it while the picture holds only its own surface ships (no remote ships, no air
entities, not the box world) and there are at most geometry.DENSE_SHIPS of them.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from .. import units
from ..ood.facts import CONTACT, SHIP, SHORE, ZONE, clean
from ..sensing import geometry
from ..sensing.geometry import kernel
from ..sensing.hulls import BOW_FRACTION
from ..sensing.shore import BEAM_CUTOFF_DEG, DR_LENGTH_YD, LOOKAHEAD_YD, RAYS_REL_DEG, _ray_angles
from .situation import _contact_rows, _ship_rows, _shore_rows, _zone_rows, ray_columns

_EMPTY_F = np.empty(0)
_EMPTY_I = np.empty(0, np.int64)
_EMPTY_E = np.empty((0, 4))
_EMPTY_V = np.empty((0, 2), np.int64)
_EMPTY_C = np.empty((1, 2))
_EMPTY_B = np.empty((0, 2))


@kernel
def cycle_kernel(x, y, heading, u, ordered_heading, ordered_speed, max_speed, length, beam, td, goal_x, goal_y,
                 kts, max_range, chart, angles, lookahead, dr_length, cutoff, grid, index, edges, vertex_segments,
                 ray_cols, zones, zgrid, zindex, zedges, zgroup, zn_groups, centers, beacons, beacon_d, beacon_f,
                 bow, out):
    """Everything a decision cycle computes from the fleet state, for N ships of our own, into the
    buffers of `out` (a CycleBuffers): ship rows and has-goal, contact ids and rows, shore rows, zone
    index and rows, overlapping hull pairs, aground, and in `info` the number of contacts, the number
    of pairs, the nearest centre-to-centre distance of two ships and the number of ships aground.

    The rows are those of sim/situation.py, NaN/inf cleaned; the sensing is geometry's contacts_kernel
    (dense), shore_kernel and zone_kernel; the incidents hull_pairs_kernel (dense) and aground_kernel,
    pointed hulls."""
    n = x.shape[0]
    speed = np.empty(n)
    for i in range(n):
        speed[i] = u[i] / kts
        out.has_goal[i] = np.isfinite(goal_x[i])
    clean(_ship_rows(x, y, heading, u, ordered_heading, ordered_speed, max_speed, length, td, goal_x, goal_y,
                     out.ship))
    ids, f = geometry.contacts_kernel(x, y, heading, speed, kts, max_range, geometry.NO_PAIRS, True)
    m = ids.shape[1]
    out.ids[:, :m] = ids
    clean(_contact_rows(f[0], f[1], f[2], f[3], f[4], f[5], f[8], ids[1], heading, speed, out.con[:m]))
    nearest = np.inf
    for k in range(m):
        nearest = min(nearest, f[0, k])
    if m == 0:  # nobody within sensor range: the nearest pair all the same
        for i in range(n):
            for j in range(i + 1, n):
                nearest = min(nearest, math.hypot(x[j] - x[i], y[j] - y[i]))
    na = angles.shape[0]
    if chart:
        sf, _, _ = geometry.shore_kernel(x, y, heading, angles, lookahead, dr_length, cutoff, grid, index, edges,
                                         vertex_segments)
        clean(_shore_rows(sf[0], sf[na + 6], sf[na + 7], sf[1:na].T, ray_cols, sf[na], out.shore))
        out.aground[:] = geometry.aground_kernel(x, y, heading, length, beam, True, bow, grid, index, edges)
    else:
        out.aground[:] = False
    aground = 0
    for i in range(n):
        aground += out.aground[i]
    if zones:
        zidx, zf = geometry.zone_kernel(x, y, heading, zgrid, zindex, zedges, zgroup, zn_groups, centers, beacons)
        out.zidx[:] = zidx
        zero = np.zeros(n)
        clean(_zone_rows(zf[3], zf[5 + beacon_d] if beacon_d >= 0 else zero,
                         zf[5 + beacon_f] if beacon_f >= 0 else zero, out.zone))
    pairs = geometry.hull_pairs_kernel(x, y, heading, length, beam, True, bow, geometry.NO_PAIRS, True)
    out.pairs[:pairs.shape[0]] = pairs
    out.info[0], out.info[1], out.info[2], out.info[3] = m, pairs.shape[0], nearest, aground


CycleBuffers = namedtuple("CycleBuffers", "ship has_goal ids con shore zidx zone pairs aground info")


def cycle_buffers(n: int) -> CycleBuffers:
    """Output buffers of cycle_kernel for n ships (every ordered pair a contact, every pair touching)."""
    return CycleBuffers(np.zeros((n, len(SHIP.num_slots))), np.zeros(n, np.bool_), np.zeros((2, n * (n - 1)), np.int64),
                        np.zeros((n * (n - 1), len(CONTACT.num_slots))), np.zeros((n, len(SHORE.num_slots))),
                        np.full(n, -1, np.int64), np.zeros((n, len(ZONE.num_slots))),
                        np.zeros((n * (n - 1) // 2, 2), np.int64), np.zeros(n, np.bool_), np.zeros(4))


class FusedCycle:
    """The static arguments of `cycle_kernel` for one simulation (chart grids, ray columns, beacon
    indices), its buffers, and one call per cycle."""

    def __init__(self, sim):
        self.sim = sim
        chart = sim.scenario.chart
        self.range = float(sim.opt.sensor_range_yd)
        self.rays, self.angles = _ray_angles(RAYS_REL_DEG)
        self.ray_cols = ray_columns(self.rays)
        self.chart = chart is not None
        if self.chart:
            g = chart.edge_grid()
            self.shore_args = (g.params, g.index, g.edges, chart.vertex_segments)
        else:
            self.shore_args = (_EMPTY_F, _EMPTY_I, _EMPTY_E, _EMPTY_V)
        self.zones = bool(chart is not None and chart.zones)
        if self.zones:
            zg, za = chart.zone_grid(), chart.zone_arrays
            names = za["beacon_names"]
            self.zone_args = (zg.params, zg.index, zg.edges, zg.group, int(zg.n_groups), za["centers"], za["beacons"],
                              names.index("D") if "D" in names else -1, names.index("F") if "F" in names else -1)
            self.zone_names = za["names"]
        else:
            self.zone_args = (_EMPTY_F, _EMPTY_I, _EMPTY_E, _EMPTY_I, 0, _EMPTY_C, _EMPTY_B, -1, -1)
        self.out = cycle_buffers(len(sim.fleet))
        assert len(SHORE.num_slots) == 4 + len(self.ray_cols)

    def run(self) -> CycleBuffers:
        """cycle_kernel on the present state; the buffers (rewritten by the next call)."""
        f = self.sim.fleet
        s, p = f.state, f.params
        cycle_kernel(s.x, s.y, s.heading, s.u, s.ordered_heading, s.ordered_speed, f.max_speed, p.length_yd,
                     p.beam_yd, f.tactical_diameter, f.goal_x, f.goal_y, units.KNOT_IN_YDS, self.range, self.chart,
                     self.angles, LOOKAHEAD_YD, DR_LENGTH_YD, BEAM_CUTOFF_DEG, *self.shore_args, self.ray_cols,
                     self.zones, *self.zone_args, BOW_FRACTION, self.out)
        return self.out

    def frames(self, inputs):
        """Run, then the (ships, contacts, shore, zones) frames for OODEngine.decide from the buffers,
        with `inputs` (the simulation's OODInputs) keeping their keys and symbols between cycles."""
        o = self.run()
        m = int(o.info[0])
        ships = inputs.ship_frame(o.ship, o.has_goal)
        names = self.zone_names if self.zones else None
        zidx = o.zidx
        return (ships, inputs.contact_frame(ships, o.ids[0, :m], o.ids[1, :m], o.con[:m]),
                inputs.shore_frame(ships, o.shore) if self.chart else None,
                inputs.zone_frame(ships, o.zone, zidx, lambda: names[zidx]) if names is not None else None)
