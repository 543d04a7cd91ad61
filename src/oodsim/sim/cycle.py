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
from ..kernels import kernel
from ..sensing.hulls import BOW_FRACTION
from ..sensing.shore import BEAM_CUTOFF_DEG, DR_LENGTH_YD, LOOKAHEAD_YD, RAYS_REL_DEG, _ray_angles
from .situation import _contact_rows, _ship_rows, _shore_rows, _zone_rows, ray_columns

_NS, _NC, _NSH, _NZ = (len(L.num_slots) for L in (SHIP, CONTACT, SHORE, ZONE))  # row widths
_EMPTY_F = np.empty(0)
_EMPTY_I = np.empty(0, np.int64)
_EMPTY_E = np.empty((0, 4))
_EMPTY_V = np.empty((0, 2), np.int64)
_EMPTY_C = np.empty((1, 2))
_EMPTY_B = np.empty((0, 2))


@kernel
def cycle_kernel(x, y, heading, u, ordered_heading, ordered_speed, max_speed, length, beam, td, goal_x, goal_y, r,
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
    clean(_ship_rows(x, y, heading, u, ordered_heading, ordered_speed, max_speed, length, td, goal_x, goal_y, r,
                     out.ship))
    ids, f = geometry.contacts_kernel(x, y, heading, speed, kts, max_range, geometry.NO_PAIRS, True,
                                      x.shape[0])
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


# ---------------------------------------------------------------- packing: few arguments per call
# A numba call costs ~60 ns per array argument; cycle_kernel has 46.  The static ones (chart grids,
# fleet dimensions, scalars) and the output buffers travel as a few flat arrays instead, cut back
# into views inside the compiled code (piece1/piece2), so a call passes 14.

def pack(pieces, dtype) -> tuple[np.ndarray, np.ndarray]:
    """Flat array of the pieces (raveled, in order) and their (start, length) pairs."""
    arrs = [np.ascontiguousarray(p, dtype=dtype).reshape(-1) for p in pieces]
    lay = np.zeros(2 * len(arrs), np.int64)
    start = 0
    for k, a in enumerate(arrs):
        lay[2 * k], lay[2 * k + 1] = start, a.shape[0]
        start += a.shape[0]
    return (np.concatenate(arrs) if arrs else np.empty(0, dtype)), lay


def _piece_view(flat, lay, k, cols=None):
    """Piece k of a packed array as a view (rows of `cols` if given): piece1/piece2 in Python."""
    a = flat[lay[2 * k]:lay[2 * k] + lay[2 * k + 1]]
    return a if cols is None else a.reshape(-1, cols)


@kernel
def piece1(flat, lay, k):
    """Piece k of a packed array, 1-D."""
    return flat[lay[2 * k]:lay[2 * k] + lay[2 * k + 1]]


@kernel
def piece2(flat, lay, k, cols):
    """Piece k of a packed array as rows of `cols`."""
    return piece1(flat, lay, k).reshape((lay[2 * k + 1] // cols, cols))


# float pieces: 0 grid, 1 edges, 2 angles, 3 zone grid, 4 zone edges, 5 centres, 6 beacons, 7 max speed,
# 8 length, 9 beam, 10 tactical diameter, 11 scalars (kts, range, lookahead, DR length, cutoff, bow);
# int pieces: 0 grid index, 1 vertex segments, 2 ray columns, 3 zone index, 4 zone groups,
# 5 scalars (chart?, zones?, zone groups, beacon D, beacon F);
# outputs: float 0 ship, 1 contacts, 2 shore, 3 zone, 4 info; int 0 ids, 1 zone index, 2 pairs;
# bool 0 has goal, 1 aground.

@kernel
def packed_cycle(x, y, heading, u, ordered_heading, ordered_speed, goal_x, goal_y, r, sf, lf, si, li, of, lof,
                 oi, loi, ob, lob):
    """cycle_kernel with its static arguments and buffers cut out of packed arrays."""
    sc, ic = piece1(sf, lf, 11), piece1(si, li, 5)
    n = x.shape[0]
    out = CycleBuffers(piece2(of, lof, 0, _NS), piece1(ob, lob, 0), piece2(oi, loi, 0, max(n * (n - 1), 1)),
                       piece2(of, lof, 1, _NC), piece2(of, lof, 2, _NSH), piece1(oi, loi, 1), piece2(of, lof, 3, _NZ),
                       piece2(oi, loi, 2, 2), piece1(ob, lob, 1), piece1(of, lof, 4))
    cycle_kernel(x, y, heading, u, ordered_heading, ordered_speed, piece1(sf, lf, 7), piece1(sf, lf, 8),
                 piece1(sf, lf, 9), piece1(sf, lf, 10), goal_x, goal_y, r, sc[0], sc[1], ic[0] != 0, piece1(sf, lf, 2),
                 sc[2], sc[3], sc[4], piece1(sf, lf, 0), piece1(si, li, 0), piece2(sf, lf, 1, 4),
                 piece2(si, li, 1, 2), piece1(si, li, 2), ic[1] != 0, piece1(sf, lf, 3), piece1(si, li, 3),
                 piece2(sf, lf, 4, 4), piece1(si, li, 4), ic[2], piece2(sf, lf, 5, 2), piece2(sf, lf, 6, 2), ic[3],
                 ic[4], sc[5], out)


class FusedCycle:
    """The packed static arguments and buffers of `cycle_kernel` for one simulation, and one call per
    cycle."""

    def __init__(self, sim):
        self.sim = sim
        chart = sim.scenario.chart
        f = sim.fleet
        n = len(f)
        rays, angles = _ray_angles(RAYS_REL_DEG)
        ray_cols = ray_columns(rays)
        self.chart = chart is not None
        if self.chart:
            g = chart.edge_grid()
            grid, index, edges, vseg = g.params, g.index, g.edges, chart.vertex_segments
        else:
            grid, index, edges, vseg = _EMPTY_F, _EMPTY_I, _EMPTY_E, _EMPTY_V
        self.zones = bool(chart is not None and chart.zones)
        if self.zones:
            zg, za = chart.zone_grid(), chart.zone_arrays
            names = za["beacon_names"]
            zgrid, zindex, zedges, zgroup, zn = zg.params, zg.index, zg.edges, zg.group, int(zg.n_groups)
            centers, beacons = za["centers"], za["beacons"]
            bd, bf = (names.index(b) if b in names else -1 for b in ("D", "F"))
            self.zone_names = za["names"]
        else:
            zgrid, zindex, zedges, zgroup, zn, centers, beacons, bd, bf = (
                _EMPTY_F, _EMPTY_I, _EMPTY_E, _EMPTY_I, 0, _EMPTY_C, _EMPTY_B, -1, -1)
        assert _NSH == 4 + len(ray_cols)
        self._ships = self._contacts = self._shore = self._zones = None  # last cycle's frames
        self._goals = self._pairs = self._zi = None
        scalars = [units.KNOT_IN_YDS, float(sim.opt.sensor_range_yd), LOOKAHEAD_YD, DR_LENGTH_YD, BEAM_CUTOFF_DEG,
                   BOW_FRACTION]
        self.sf, self.lf = pack([grid, edges, angles, zgrid, zedges, centers, beacons, f.max_speed,
                                 f.params.length_yd, f.params.beam_yd, f.tactical_diameter, scalars], np.float64)
        self.si, self.li = pack([index, vseg, ray_cols, zindex, zgroup,
                                 [int(self.chart), int(self.zones), zn, bd, bf]], np.int64)
        pairs = n * (n - 1)
        self.of, self.lof = pack([np.zeros((n, _NS)), np.zeros((pairs, _NC)),
                                  np.zeros((n, _NSH)), np.zeros((n, _NZ)),
                                  np.zeros(4)], np.float64)
        self.oi, self.loi = pack([np.zeros((2, max(pairs, 1))), np.full(n, -1), np.zeros((pairs // 2, 2))], np.int64)
        self.ob, self.lob = pack([np.zeros(n), np.zeros(n)], np.bool_)
        v = _piece_view
        self.out = CycleBuffers(v(self.of, self.lof, 0, _NS), v(self.ob, self.lob, 0),
                                v(self.oi, self.loi, 0, max(pairs, 1)), v(self.of, self.lof, 1, _NC),
                                v(self.of, self.lof, 2, _NSH), v(self.oi, self.loi, 1),
                                v(self.of, self.lof, 3, _NZ), v(self.oi, self.loi, 2, 2),
                                v(self.ob, self.lob, 1), v(self.of, self.lof, 4))

    def run(self) -> CycleBuffers:
        """cycle_kernel on the present state; the buffers (rewritten by the next call)."""
        f = self.sim.fleet
        s = f.state
        packed_cycle(s.x, s.y, s.heading, s.u, s.ordered_heading, s.ordered_speed, f.goal_x, f.goal_y, s.r, self.sf,
                     self.lf, self.si, self.li, self.of, self.lof, self.oi, self.loi, self.ob, self.lob)
        return self.out

    def frames(self, inputs):
        """Run, then the (ships, contacts, shore, zones) frames for OODEngine.decide from the buffers,
        with `inputs` (the simulation's OODInputs) keeping their keys and symbols between cycles.
        The frames' numbers are the buffers themselves, so a frame whose keys and symbols did not
        change is last cycle's object again (the engine then skips its re-key checks)."""
        o = self.run()
        m = int(o.info[0])
        goals = o.has_goal.tobytes()
        if self._ships is None or goals != self._goals:
            self._ships, self._goals = inputs.ship_frame(o.ship, o.has_goal), goals
            self._contacts = self._shore = self._zones = None
        ships = self._ships
        pairs = o.ids[:, :m].tobytes()
        if self._contacts is None or pairs != self._pairs:
            self._contacts, self._pairs = inputs.contact_frame(ships, o.ids[0, :m], o.ids[1, :m], o.con[:m]), pairs
        if self.chart and self._shore is None:
            self._shore = inputs.shore_frame(ships, o.shore)
        if self.zones:
            zi = o.zidx.tobytes()
            if self._zones is None or zi != self._zi:
                names, zidx = self.zone_names, o.zidx
                self._zones, self._zi = inputs.zone_frame(ships, o.zone, zidx, lambda: names[zidx]), zi
        return ships, self._contacts, self._shore, self._zones
