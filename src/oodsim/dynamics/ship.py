"""Surface-ship dynamics: the fleet's arrays and the step over them (the models: ship_kernels.py).

`FleetParams` (per-ship coefficients) and `FleetState` (state and standing orders) hold one float array
per field, and may hold them as the rows of one 2-D block: `step` then passes the two blocks to one
compiled kernel instead of 35 arrays.  The rows are named once, by the fields' order: `STATE_ROW.heading`
is the row of FleetState's block that holds the headings, and the kernel that unpacks the blocks
(`_step_block`) reads them by those names.  `helmsman`, `lee_helmsman`, `norrbin_steady_rate` and
`propagate_speed` loop the kernel's own scalar pieces over arrays, for other code and the tests.
"""

from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass, field
from functools import cache

import numpy as np

from .. import units
from ..kernels import jit
from . import ship_kernels as kernels
from .ship_kernels import STOP_HEADWAY_KTS, U_MIN_YDS

__all__ = ["FleetParams", "FleetState", "PARAM_ROW", "STATE_ROW", "STOP_HEADWAY_KTS", "U_MIN_YDS", "block_rows",
           "helmsman", "lee_helmsman", "load_kernels", "norrbin_steady_rate", "propagate_speed", "step"]


@cache
def block_rows(cls):
    """The row of each field of a `_Blocked` dataclass in its block, by name: a namedtuple of ints, field
    order (make_block lays the block out by it; numba reads a global one as constants)."""
    names = tuple(cls.__dataclass_fields__)
    return namedtuple(f"{cls.__name__}Rows", names)(*range(len(names)))


class _Blocked:
    """A dataclass of equal-length float arrays that may hold them as the rows of one 2-D `block`
    (one kernel argument instead of one per field, ~60 ns each, its rows named by `block_rows`);
    assigning a field drops the block."""

    def __setattr__(self, name, value):
        if name in self.__dataclass_fields__ and self.__dict__.get("block") is not None:
            object.__setattr__(self, "block", None)
        object.__setattr__(self, name, value)

    def make_block(self):
        """Copy the fields into one (fields, n) block and make them its rows."""
        names = block_rows(type(self))._fields
        block = np.array([np.asarray(getattr(self, k), dtype=float) for k in names])
        for k, row in zip(names, block):
            object.__setattr__(self, k, row)
        object.__setattr__(self, "block", block)
        return self


@dataclass
class FleetParams(_Blocked):
    """Per-ship coefficients as arrays (yards, seconds, degrees, rpm)."""

    length_yd: np.ndarray
    beam_yd: np.ndarray
    k_prime: np.ndarray
    t_prime: np.ndarray
    alpha: np.ndarray
    drift_coeff: np.ndarray
    speed_loss_coeff: np.ndarray
    rudder_normal: np.ndarray
    rudder_hard: np.ndarray
    rudder_rate: np.ndarray
    k1: np.ndarray
    helm_zeta: np.ndarray
    u_max: np.ndarray  # yd/s
    n_max: np.ndarray
    accel_max: np.ndarray  # yd/s^2, full-power thrust over virtual mass
    feedback_gain: np.ndarray
    astern_thrust: np.ndarray
    astern_rpm: np.ndarray  # rpm (positive number)
    shaft_rate: np.ndarray  # rpm/s
    roll_omega: np.ndarray  # rad/s
    roll_zeta: np.ndarray
    heel_arm: np.ndarray  # (KG - d/2) / GM, dimensionless

    @classmethod
    def from_classes(cls, classes: list) -> "FleetParams":
        def col(fn):
            return np.array([fn(c) for c in classes], dtype=float)

        return cls(
            length_yd=col(lambda c: c.length_yd),
            beam_yd=col(lambda c: c.beam_yd),
            k_prime=col(lambda c: c.nomoto_k),
            t_prime=col(lambda c: c.nomoto_t),
            alpha=col(lambda c: c.norrbin_alpha),
            drift_coeff=col(lambda c: c.drift_coeff),
            speed_loss_coeff=col(lambda c: c.speed_loss_coeff),
            rudder_normal=col(lambda c: c.rudder_normal_deg),
            rudder_hard=col(lambda c: c.rudder_hard_over_deg),
            rudder_rate=col(lambda c: c.rudder_rate_dps),
            k1=col(lambda c: c.helm_k1),
            helm_zeta=col(lambda c: c.helm_damping),
            u_max=col(lambda c: units.kts_to_yds(c.max_speed_kts)),
            n_max=col(lambda c: c.max_rpm),
            accel_max=col(lambda c: units.m_to_yd(c.max_accel_ms2)),
            feedback_gain=col(lambda c: c.speed_feedback_gain),
            astern_thrust=col(lambda c: c.astern_thrust_ratio),
            astern_rpm=col(lambda c: c.astern_rpm_ratio * c.max_rpm),
            shaft_rate=col(lambda c: c.shaft_rate_rpm_s),
            roll_omega=col(lambda c: 2.0 * np.pi / c.roll_period_s),
            roll_zeta=col(lambda c: c.roll_damping),
            heel_arm=col(lambda c: (c.kg_m - 0.5 * c.draft_m) / c.gm_m),
        ).make_block()


@dataclass
class FleetState(_Blocked):
    """State and standing orders of N ships, one array each (yards, degrees true, knots at the API)."""

    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray  # deg true
    course: np.ndarray  # deg true, direction of motion (heading - drift)
    r: np.ndarray  # turn rate, deg/s, positive to starboard
    u: np.ndarray  # speed through the water along the course, yd/s (negative = astern)
    n: np.ndarray  # shaft rpm (negative = astern)
    rudder: np.ndarray  # deg, positive = right rudder
    roll: np.ndarray  # deg, positive = starboard side down
    roll_rate: np.ndarray  # deg/s
    ordered_heading: np.ndarray  # deg true
    ordered_speed: np.ndarray  # knots
    rudder_order: np.ndarray = field(default=None)  # deg; NaN = helmsman steers the ordered heading
    rudder_limit: np.ndarray = field(default=None)  # deg; helmsman's limit (normal 30, a rudder order may raise it)
    rpm_order: np.ndarray = field(default=None)  # rpm; NaN = lee helmsman makes the ordered speed

    @classmethod
    def create(cls, params: FleetParams, x, y, heading, speed_kts) -> "FleetState":
        """Ships steady on `heading` at `speed_kts`, shafts at the matching rpm."""
        n = len(params.length_yd)
        arr = lambda v: np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy()  # noqa: E731
        u = units.kts_to_yds(arr(speed_kts))
        hdg = units.norm360(arr(heading))
        return cls(x=arr(x), y=arr(y), heading=hdg, course=hdg.copy(), r=np.zeros(n), u=u,
                   n=u / params.u_max * params.n_max, rudder=np.zeros(n), roll=np.zeros(n),
                   roll_rate=np.zeros(n), ordered_heading=hdg.copy(), ordered_speed=arr(speed_kts),
                   rudder_order=np.full(n, np.nan), rudder_limit=params.rudder_normal.copy(),
                   rpm_order=np.full(n, np.nan)).make_block()

    @property
    def speed_kts(self) -> np.ndarray:
        return units.yds_to_kts(self.u)


STATE_ROW = block_rows(FleetState)  # STATE_ROW.x: the row of FleetState.block holding x, ...
PARAM_ROW = block_rows(FleetParams)


def _flat(*arrays):
    """Broadcast to one shape; return it and 1-D float64 copies."""
    arrays = [np.asarray(a, dtype=float) for a in arrays]
    shape = np.broadcast_shapes(*(a.shape for a in arrays))
    return shape, [np.broadcast_to(a, shape).flatten() for a in arrays]


def norrbin_steady_rate(delta_rad, k_prime, alpha):
    """Real root r' of alpha r'^3 + r' = K' delta (broadcast over arrays; a 0-d array for scalars)."""
    shape, (d, k, a) = _flat(delta_rad, k_prime, alpha)
    out = np.empty(d.shape[0])
    kernels.norrbin_loop(d, k, a, out)
    return out.reshape(shape)


def helmsman(state: FleetState, p: FleetParams) -> np.ndarray:
    """Rudder the helmsman orders for each ship (see ship_kernels._helm): steering or a held rudder order, deg."""
    s = state
    out = np.empty(len(s.heading))
    kernels.helm_loop(*(np.asarray(a, dtype=float) for a in (
        s.ordered_heading, s.heading, s.r, s.u, s.rudder_order, s.rudder_limit, p.k1, p.helm_zeta, p.k_prime,
        p.t_prime, p.length_yd, p.rudder_hard)), out)
    return out


def lee_helmsman(state: FleetState, p: FleetParams) -> np.ndarray:
    """Shaft rpm ordered for each ship (see ship_kernels._lee): feedback + feed-forward, or an rpm order."""
    s = state
    out = np.empty(len(s.u))
    kernels.lee_loop(*(np.asarray(a, dtype=float) for a in (
        s.ordered_speed, s.u, s.rpm_order, p.u_max, p.n_max, p.feedback_gain, p.astern_rpm)), out)
    return out


def propagate_speed(u0, thrust, drag, h):
    """Exact signed speed and distance over h for u' = thrust - drag u|u| (arrays; see ship_kernels._propagate_speed)."""
    shape, (u0, thrust, drag) = _flat(u0, thrust, drag)
    u1, dist = np.empty(u0.shape[0]), np.empty(u0.shape[0])
    kernels.speed_loop(u0, thrust, drag, float(h), u1, dist)
    return u1.reshape(shape), dist.reshape(shape)


@jit
def _step_block(h, S, P):
    """step_kernel on the blocks of FleetState (S) and FleetParams (P), their rows by name."""
    s, p = STATE_ROW, PARAM_ROW
    kernels.step_kernel(
        h, S[s.x], S[s.y], S[s.heading], S[s.course], S[s.r], S[s.u], S[s.n], S[s.rudder], S[s.roll],
        S[s.roll_rate], S[s.ordered_heading], S[s.ordered_speed], S[s.rudder_order], S[s.rudder_limit],
        S[s.rpm_order],
        P[p.length_yd], P[p.k_prime], P[p.t_prime], P[p.alpha], P[p.drift_coeff], P[p.speed_loss_coeff],
        P[p.rudder_hard], P[p.rudder_rate], P[p.k1], P[p.helm_zeta], P[p.u_max], P[p.n_max], P[p.accel_max],
        P[p.feedback_gain], P[p.astern_thrust], P[p.astern_rpm], P[p.shaft_rate], P[p.roll_omega],
        P[p.roll_zeta], P[p.heel_arm])


def load_kernels() -> None:
    """Load (or compile) the step kernel now rather than in the first step."""
    from numba import types

    block = types.float64[:, ::1]
    _step_block.compile((types.float64, block, block))


def step(state: FleetState, p: FleetParams, h: float) -> None:
    """Advance every ship by h seconds in place (orders held over the step).

    The state arrays are updated in place (they must be float64 and contiguous, as `FleetState.create`
    makes them); the work is `ship_kernels.step_kernel`, on the blocks when both have one.
    """
    s = state
    sb, pb = s.__dict__.get("block"), p.__dict__.get("block")
    if sb is not None and pb is not None:
        _step_block(float(h), sb, pb)
        return
    kernels.step_kernel(
        float(h), s.x, s.y, s.heading, s.course, s.r, s.u, s.n, s.rudder, s.roll, s.roll_rate,
        s.ordered_heading, s.ordered_speed, s.rudder_order, s.rudder_limit, s.rpm_order,
        p.length_yd, p.k_prime, p.t_prime, p.alpha, p.drift_coeff, p.speed_loss_coeff, p.rudder_hard,
        p.rudder_rate, p.k1, p.helm_zeta, p.u_max, p.n_max, p.accel_max, p.feedback_gain,
        p.astern_thrust, p.astern_rpm, p.shaft_rate, p.roll_omega, p.roll_zeta, p.heel_arm)
