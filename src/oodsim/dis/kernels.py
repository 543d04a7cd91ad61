"""Compiled per-entity loops of the DIS publisher and receiver (the numpy forms in deadreckon.py and geo.py).

At thousands of entities a step's numpy version spent most of its time in stacks of 3 x 3 matrix
products (tens of ms for 5,000 entities); these loops do the same arithmetic per entity without the
temporaries.  Angles are normalised by oodsim.kernels.angles (the cache is keyed on every file a
kernel depends on, so that is free).

Conventions as in deadreckon.py (IEEE 1278.1-2012 Annex E): C is the ECEF -> body direction-cosine
matrix, DR algorithm 1 static, 3/4 rotating, 4/5 accelerating; positions in ECEF metres.
"""

from __future__ import annotations

import math

import numpy as np
from .. import units
from ..kernels import kernel
from ..kernels.angles import norm360
from ..kernels import row_kernel as inline_kernel  # helpers of the per-entity loops, inlined into them
from .enums import DRM_FVW, DRM_RPW, DRM_RVW, DRM_STATIC

_YD_M = units.METRES_PER_YARD
_KT_MS = units.KNOT_IN_MS
_RAD = math.pi / 180.0
_DEG = 180.0 / math.pi


@inline_kernel
def _euler_dcm(psi, theta, phi, out):
    """Z-Y-X Euler angles (rad) to the DCM reference -> body (geo.euler_to_dcm), into out (3, 3)."""
    cps, sps = math.cos(psi), math.sin(psi)
    cth, sth = math.cos(theta), math.sin(theta)
    cph, sph = math.cos(phi), math.sin(phi)
    out[0, 0], out[0, 1], out[0, 2] = cth * cps, cth * sps, -sth
    out[1, 0], out[1, 1], out[1, 2] = sph * sth * cps - cph * sps, sph * sth * sps + cph * cps, sph * cth
    out[2, 0], out[2, 1], out[2, 2] = cph * sth * cps + sph * sps, cph * sth * sps - sph * cps, cph * cth


@inline_kernel
def _matmul3(a, b, out):
    for i in range(3):
        for j in range(3):
            out[i, j] = a[i, 0] * b[0, j] + a[i, 1] * b[1, j] + a[i, 2] * b[2, j]


@inline_kernel
def _rotate_dr(w, dt, c0, dr, out):
    """Dead-reckoned DCM of a rotating entity: DR(w, dt) @ c0 (E.7), into out (dr: scratch 3 x 3)."""
    rate = math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    a = rate * dt
    u0 = u1 = u2 = 0.0
    if rate > 1e-12:
        u0, u1, u2 = w[0] / rate, w[1] / rate, w[2] / rate
    ca, sa = math.cos(a), math.sin(a)
    k = 1.0 - ca
    dr[0, 0], dr[0, 1], dr[0, 2] = ca + k * u0 * u0, k * u0 * u1 + sa * u2, k * u0 * u2 - sa * u1
    dr[1, 0], dr[1, 1], dr[1, 2] = k * u1 * u0 - sa * u2, ca + k * u1 * u1, k * u1 * u2 + sa * u0
    dr[2, 0], dr[2, 1], dr[2, 2] = k * u2 * u0 + sa * u1, k * u2 * u1 - sa * u0, ca + k * u2 * u2
    _matmul3(dr, c0, out)


@kernel
def publish_check(t, slots, x, y, z, heading, speed, course, climb, pitch, roll, origin, r_enu, c_local,
                  prev_t, prev_c, prev_v, true_p, true_v, sent_t, sent_drm, sent_p, sent_v, sent_a, sent_c,
                  sent_w, heartbeat_s, pos_thr, ori_thr, out_p, out_v, out_c, out_w, out_a, need):
    """One publisher step for n entities at their slots: true ECEF position/velocity/DCM (local yards,
    knots, degrees in), body rates by finite differences from the previous step (zero without one),
    the previous-step and true-state arrays updated, and need[k] = a PDU is due (new, heartbeat, or
    the receiver's dead-reckoned position/orientation off by more than the thresholds, 5.3.2.3).
    c_local: (R_enu N)^T, the local NED axes -> ECEF rotation transposed (geo.Frame.dcm)."""
    n = slots.shape[0]
    cnb = np.empty((3, 3))
    c_dr = np.empty((3, 3))
    r = np.empty((3, 3))
    due = 0
    for k in range(n):
        s = slots[k]
        ex, ny, up = x[k] * _YD_M, y[k] * _YD_M, z[k] * _YD_M
        hs = speed[k] * _KT_MS
        crs = course[k] * _RAD
        ve, vn, vu = hs * math.sin(crs), hs * math.cos(crs), climb[k] * _KT_MS
        for i in range(3):
            out_p[k, i] = origin[i] + (ex * r_enu[i, 0] + ny * r_enu[i, 1] + up * r_enu[i, 2])
            out_v[k, i] = ve * r_enu[i, 0] + vn * r_enu[i, 1] + vu * r_enu[i, 2]
        _euler_dcm(heading[k] * _RAD, pitch[k] * _RAD, roll[k] * _RAD, cnb)
        _matmul3(cnb, c_local, out_c[k])
        # body rates: R = c0 c1^T (Rodrigues R(u, a)), w = u a / dt
        dtp = t - prev_t[s]
        if math.isfinite(dtp) and dtp > 0:
            for i in range(3):
                for j in range(3):
                    r[i, j] = (prev_c[s, i, 0] * out_c[k, j, 0] + prev_c[s, i, 1] * out_c[k, j, 1]
                               + prev_c[s, i, 2] * out_c[k, j, 2])
            s0, s1, s2 = 0.5 * (r[2, 1] - r[1, 2]), 0.5 * (r[0, 2] - r[2, 0]), 0.5 * (r[1, 0] - r[0, 1])
            cos_a = min(max((r[0, 0] + r[1, 1] + r[2, 2] - 1.0) * 0.5, -1.0), 1.0)
            a = math.atan2(math.sqrt(s0 * s0 + s1 * s1 + s2 * s2), cos_a)
            sin_a = math.sin(a)
            scale = (a / sin_a if sin_a > 1e-12 else 1.0) / dtp
            out_w[k, 0], out_w[k, 1], out_w[k, 2] = s0 * scale, s1 * scale, s2 * scale
            for i in range(3):
                out_a[k, i] = (out_v[k, i] - prev_v[s, i]) / dtp
        else:
            for i in range(3):
                out_w[k, i] = 0.0
                out_a[k, i] = 0.0
        prev_t[s] = t
        for i in range(3):
            prev_v[s, i] = out_v[k, i]
            true_p[s, i] = out_p[k, i]
            true_v[s, i] = out_v[k, i]
            for j in range(3):
                prev_c[s, i, j] = out_c[k, i, j]
        # what a receiver holds now, dead-reckoned from our last PDU
        dts = t - sent_t[s]
        never = not math.isfinite(dts)
        dtf = 0.0 if never else dts
        drm = sent_drm[s]
        moving = 1.0 if drm != DRM_STATIC else 0.0
        accel = 1.0 if (drm == DRM_RVW or drm == DRM_FVW) else 0.0
        err2 = 0.0
        for i in range(3):
            p_dr = sent_p[s, i] + moving * (sent_v[s, i] * dtf + accel * 0.5 * sent_a[s, i] * dtf * dtf)
            d = out_p[k, i] - p_dr
            err2 += d * d
        if drm == DRM_RPW or drm == DRM_RVW:
            _rotate_dr(sent_w[s], dtf, sent_c[s], r, c_dr)
        else:
            for i in range(3):
                for j in range(3):
                    c_dr[i, j] = sent_c[s, i, j]
        tr = 0.0
        for i in range(3):
            for j in range(3):
                tr += out_c[k, i, j] * c_dr[i, j]
        ori_err = math.acos(min(max((tr - 1.0) * 0.5, -1.0), 1.0))
        need[k] = (never or dts >= heartbeat_s - 1e-9 or math.sqrt(err2) > pos_thr or ori_err > ori_thr)
        if need[k]:
            due += 1
    return due


@kernel
def dead_reckon_local(t, slots, num, drm_of, c0_of, origin, r_enu, ned, out):
    """Receiver snapshot: every track at its slot dead-reckoned to t (Annex E, the sender's algorithm)
    and put in the local plane: out rows x, y, z (yd), heading, pitch, roll (deg), speed, course
    (kts over the ground, deg true), climb (kts), age (s).  num columns as Receiver._num (p0, v0,
    a0, w, Euler angles, receive time); ned: our NED axes in ECEF (heading = Z-Y-X of C ned)."""
    c = np.empty((3, 3))
    cl = np.empty((3, 3))
    pe = np.empty(3)
    ve = np.empty(3)
    for k in range(slots.shape[0]):
        s = slots[k]
        dt = t - num[s, 15]
        drm = drm_of[s]
        moving = 1.0 if drm != DRM_STATIC else 0.0
        accel = 1.0 if (drm == DRM_RVW or drm == DRM_FVW) else 0.0
        for i in range(3):
            p = num[s, i] + moving * (num[s, 3 + i] * dt + accel * 0.5 * num[s, 6 + i] * dt * dt)
            pe[i] = p - origin[i]
            ve[i] = num[s, 3 + i] + num[s, 6 + i] * dt if accel else num[s, 3 + i]
        if drm == DRM_RPW or drm == DRM_RVW:
            _rotate_dr(num[s, 9:12], dt, c0_of[s], cl, c)
        else:
            for i in range(3):
                for j in range(3):
                    c[i, j] = c0_of[s, i, j]
        _matmul3(c, ned, cl)
        for j in range(3):  # enu_j = sum_i (p - origin)_i R_enu[i, j]
            e = pe[0] * r_enu[0, j] + pe[1] * r_enu[1, j] + pe[2] * r_enu[2, j]
            out[j, k] = e / _YD_M
        v_e = ve[0] * r_enu[0, 0] + ve[1] * r_enu[1, 0] + ve[2] * r_enu[2, 0]
        v_n = ve[0] * r_enu[0, 1] + ve[1] * r_enu[1, 1] + ve[2] * r_enu[2, 1]
        v_u = ve[0] * r_enu[0, 2] + ve[1] * r_enu[1, 2] + ve[2] * r_enu[2, 2]
        # geo.dcm_to_euler of C ned->body
        cth = math.hypot(cl[0, 0], cl[0, 1])
        theta = math.atan2(-cl[0, 2], cth)
        if cth < 1e-12:
            psi, phi = math.atan2(-cl[1, 0], cl[1, 1]), 0.0
        else:
            psi, phi = math.atan2(cl[0, 1], cl[0, 0]), math.atan2(cl[1, 2], cl[2, 2])
        out[3, k] = norm360(psi * _DEG)
        out[4, k] = theta * _DEG
        out[5, k] = phi * _DEG
        out[6, k] = math.hypot(v_e, v_n) / _KT_MS
        out[7, k] = norm360(math.atan2(v_e, v_n) * _DEG)
        out[8, k] = v_u / _KT_MS
        out[9, k] = dt


def load_kernels() -> None:
    """Load (or, the first time, compile) the kernels now, for the argument types the publisher and
    receiver pass, rather than in the first step -- a `listen --duration 3` must not spend its
    seconds compiling."""
    from numba import types

    f, vec, mat, st = types.float64, types.float64[::1], types.float64[:, ::1], types.float64[:, :, ::1]
    idx, ints = types.intp[::1], types.int64[::1]
    publish_check.compile((f, idx, *(vec,) * 9, vec, mat, mat, vec, st, mat, mat, mat, vec, ints,
                           mat, mat, mat, st, mat, f, f, f, mat, mat, st, mat, mat, types.boolean[::1]))
    dead_reckon_local.compile((f, idx, mat, ints, st, vec, mat, mat, mat))
