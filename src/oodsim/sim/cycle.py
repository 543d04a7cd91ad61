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
from ..kernels import kernel
from ..ood.facts import CONTACT, SHIP, SHORE, ZONE, clean
from ..sensing import geometry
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


# ---------------------------------------------------------------- cycle_kernel's inputs, by name
Fleet = namedtuple("Fleet", "max_speed length beam td")  # particulars (N,): knots, yards, yards, yards
Shore = namedtuple("Shore", "on grid index edges vertex_segments angles ray_cols lookahead dr_length cutoff")
Shore.__doc__ = """The chart's edge grid (on: there is a chart) and the shore rays: angles, the frame columns
of the rays, look-ahead and DR-line length (yards), beam cut-off (degrees)."""
Zones = namedtuple("Zones", "on grid index edges group n_groups centers beacons beacon_d beacon_f")
Zones.__doc__ = """The zones' edge grid (on: the chart has zones), centres, beacons and the indices of
beacons D and F among them (-1: none)."""
CycleBuffers = namedtuple("CycleBuffers", "ship has_goal ids con shore zidx zone pairs aground info")
CycleBuffers.__doc__ = """cycle_kernel's outputs: ship rows and has-goal, contact ids and rows, shore rows,
zone index and rows, overlapping hull pairs, aground, and `info` (contacts, pairs, nearest, aground)."""


@kernel
def cycle_kernel(x, y, heading, u, ordered_heading, ordered_speed, goal_x, goal_y, r, fleet, shore, zones, kts,
                 max_range, bow, out):
    """Everything a decision cycle computes from the fleet state, for N ships of our own, into the
    buffers of `out` (a CycleBuffers): ship rows and has-goal, contact ids and rows, shore rows, zone
    index and rows, overlapping hull pairs, aground, and in `info` the number of contacts, the number
    of pairs, the nearest centre-to-centre distance of two ships and the number of ships aground.

    The rows are those of sim/situation.py, NaN/inf cleaned; the sensing is geometry's contacts_kernel
    (dense), shore_kernel and zone_kernel; the incidents hull_pairs_kernel (dense) and aground_kernel,
    pointed hulls (`bow` the entrance's share of the length)."""
    n = x.shape[0]
    speed = np.empty(n)
    for i in range(n):
        speed[i] = u[i] / kts
        out.has_goal[i] = np.isfinite(goal_x[i])
    clean(_ship_rows(x, y, heading, u, ordered_heading, ordered_speed, fleet.max_speed, fleet.length, fleet.td,
                     goal_x, goal_y, r, out.ship))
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
    na = shore.angles.shape[0]
    if shore.on:
        sf, _, _ = geometry.shore_kernel(x, y, heading, shore.angles, shore.lookahead, shore.dr_length, shore.cutoff,
                                         shore.grid, shore.index, shore.edges, shore.vertex_segments)
        clean(_shore_rows(sf[0], sf[na + 6], sf[na + 7], sf[1:na].T, shore.ray_cols, sf[na], out.shore))
        out.aground[:] = geometry.aground_kernel(x, y, heading, fleet.length, fleet.beam, True, bow, shore.grid,
                                                 shore.index, shore.edges)
    else:
        out.aground[:] = False
    aground = 0
    for i in range(n):
        aground += out.aground[i]
    if zones.on:
        zidx, zf = geometry.zone_kernel(x, y, heading, zones.grid, zones.index, zones.edges, zones.group,
                                        zones.n_groups, zones.centers, zones.beacons)
        out.zidx[:] = zidx
        zero = np.zeros(n)
        clean(_zone_rows(zf[3], zf[5 + zones.beacon_d] if zones.beacon_d >= 0 else zero,
                         zf[5 + zones.beacon_f] if zones.beacon_f >= 0 else zero, out.zone))
    pairs = geometry.hull_pairs_kernel(x, y, heading, fleet.length, fleet.beam, True, bow, geometry.NO_PAIRS, True)
    out.pairs[:pairs.shape[0]] = pairs
    out.info[0], out.info[1], out.info[2], out.info[3] = m, pairs.shape[0], nearest, aground


# ---------------------------------------------------------------- packing: few arguments per call
# A numba call costs ~60 ns per array argument.  The static inputs (chart grids, fleet particulars,
# scalars) and the output buffers travel as a few flat arrays, one per dtype, each with its layout of
# (start, length) pairs; the layouts below name their pieces (FLOATS.grid is piece 0 of the float
# array), and both sides cut the pieces out by those names: FusedCycle packs them, packed_cycle and
# buffers unpack them into the named groups above.  So a call passes 19 arguments.


def layout(name: str, fields: str):
    """The pieces of one packed array, numbered in order: a namedtuple of ints (numba freezes it)."""
    cls = namedtuple(name, fields)
    return cls(*range(len(cls._fields)))


FLOATS = layout("Floats", "grid edges angles zone_grid zone_edges centers beacons max_speed length beam td scalars")
FLOAT_SCALARS = layout("FloatScalars", "kts max_range lookahead dr_length cutoff bow")  # FLOATS.scalars
INTS = layout("Ints", "index vertex_segments ray_cols zone_index zone_group scalars")
INT_SCALARS = layout("IntScalars", "chart zones n_groups beacon_d beacon_f")  # INTS.scalars
OUT_FLOATS = layout("OutFloats", "ship con shore zone info")
OUT_INTS = layout("OutInts", "ids zidx pairs")
OUT_BOOLS = layout("OutBools", "has_goal aground")


def pack(lay, pieces: dict, dtype) -> tuple[np.ndarray, np.ndarray]:
    """Flat array of the pieces named by layout `lay` (raveled, in its order) and their (start, length) pairs."""
    assert set(pieces) == set(lay._fields), sorted(set(pieces) ^ set(lay._fields))
    arrs = [np.ascontiguousarray(pieces[name], dtype=dtype).reshape(-1) for name in lay._fields]
    spans = np.zeros(2 * len(arrs), np.int64)
    start = 0
    for k, a in enumerate(arrs):
        spans[2 * k], spans[2 * k + 1] = start, a.shape[0]
        start += a.shape[0]
    return (np.concatenate(arrs) if arrs else np.empty(0, dtype)), spans


@kernel
def piece1(flat, lay, k):
    """Piece k of a packed array, 1-D."""
    return flat[lay[2 * k]:lay[2 * k] + lay[2 * k + 1]]


@kernel
def piece2(flat, lay, k, cols):
    """Piece k of a packed array as rows of `cols`."""
    return piece1(flat, lay, k).reshape((lay[2 * k + 1] // cols, cols))


@kernel
def buffers(of, lof, oi, loi, ob, lob, n):
    """The CycleBuffers of n ships as views of the packed output arrays (from Python too: the same views)."""
    F, I, B = OUT_FLOATS, OUT_INTS, OUT_BOOLS  # noqa: E741
    return CycleBuffers(ship=piece2(of, lof, F.ship, _NS),
                        has_goal=piece1(ob, lob, B.has_goal),
                        ids=piece2(oi, loi, I.ids, max(n * (n - 1), 1)),
                        con=piece2(of, lof, F.con, _NC),
                        shore=piece2(of, lof, F.shore, _NSH),
                        zidx=piece1(oi, loi, I.zidx),
                        zone=piece2(of, lof, F.zone, _NZ),
                        pairs=piece2(oi, loi, I.pairs, 2),
                        aground=piece1(ob, lob, B.aground),
                        info=piece1(of, lof, F.info))


@kernel
def packed_cycle(x, y, heading, u, ordered_heading, ordered_speed, goal_x, goal_y, r, sf, lf, si, li, of, lof,
                 oi, loi, ob, lob):
    """cycle_kernel with its static inputs and buffers cut out of the packed arrays, by name."""
    F, I, FS, IS = FLOATS, INTS, FLOAT_SCALARS, INT_SCALARS  # noqa: E741
    sc, ic = piece1(sf, lf, F.scalars), piece1(si, li, I.scalars)
    fleet = Fleet(max_speed=piece1(sf, lf, F.max_speed),
                  length=piece1(sf, lf, F.length),
                  beam=piece1(sf, lf, F.beam),
                  td=piece1(sf, lf, F.td))
    shore = Shore(on=ic[IS.chart] != 0,
                  grid=piece1(sf, lf, F.grid),
                  index=piece1(si, li, I.index),
                  edges=piece2(sf, lf, F.edges, 4),
                  vertex_segments=piece2(si, li, I.vertex_segments, 2),
                  angles=piece1(sf, lf, F.angles),
                  ray_cols=piece1(si, li, I.ray_cols),
                  lookahead=sc[FS.lookahead],
                  dr_length=sc[FS.dr_length],
                  cutoff=sc[FS.cutoff])
    zones = Zones(on=ic[IS.zones] != 0,
                  grid=piece1(sf, lf, F.zone_grid),
                  index=piece1(si, li, I.zone_index),
                  edges=piece2(sf, lf, F.zone_edges, 4),
                  group=piece1(si, li, I.zone_group),
                  n_groups=ic[IS.n_groups],
                  centers=piece2(sf, lf, F.centers, 2),
                  beacons=piece2(sf, lf, F.beacons, 2),
                  beacon_d=ic[IS.beacon_d],
                  beacon_f=ic[IS.beacon_f])
    cycle_kernel(x, y, heading, u, ordered_heading, ordered_speed, goal_x, goal_y, r, fleet, shore, zones,
                 sc[FS.kts], sc[FS.max_range], sc[FS.bow], buffers(of, lof, oi, loi, ob, lob, x.shape[0]))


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
        scalars = dict(kts=units.KNOT_IN_YDS, max_range=float(sim.opt.sensor_range_yd), lookahead=LOOKAHEAD_YD,
                       dr_length=DR_LENGTH_YD, cutoff=BEAM_CUTOFF_DEG, bow=BOW_FRACTION)
        self.sf, self.lf = pack(FLOATS, dict(
            grid=grid, edges=edges, angles=angles, zone_grid=zgrid, zone_edges=zedges, centers=centers,
            beacons=beacons, max_speed=f.max_speed, length=f.params.length_yd, beam=f.params.beam_yd,
            td=f.tactical_diameter, scalars=[scalars[k] for k in FLOAT_SCALARS._fields]), np.float64)
        int_scalars = dict(chart=int(self.chart), zones=int(self.zones), n_groups=zn, beacon_d=bd, beacon_f=bf)
        self.si, self.li = pack(INTS, dict(
            index=index, vertex_segments=vseg, ray_cols=ray_cols, zone_index=zindex, zone_group=zgroup,
            scalars=[int_scalars[k] for k in INT_SCALARS._fields]), np.int64)
        pairs = n * (n - 1)
        self.of, self.lof = pack(OUT_FLOATS, dict(ship=np.zeros((n, _NS)), con=np.zeros((pairs, _NC)),
                                                  shore=np.zeros((n, _NSH)), zone=np.zeros((n, _NZ)),
                                                  info=np.zeros(4)), np.float64)
        self.oi, self.loi = pack(OUT_INTS, dict(ids=np.zeros((2, max(pairs, 1))), zidx=np.full(n, -1),
                                                pairs=np.zeros((pairs // 2, 2))), np.int64)
        self.ob, self.lob = pack(OUT_BOOLS, dict(has_goal=np.zeros(n), aground=np.zeros(n)), np.bool_)
        self.out = buffers(self.of, self.lof, self.oi, self.loi, self.ob, self.lob, n)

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
