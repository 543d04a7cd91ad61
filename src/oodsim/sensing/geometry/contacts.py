"""Contact kernels: one row per (own, other) pair within sensor range (range, bearings, CPA, TCPA)."""

from __future__ import annotations

import math

import numpy as np

from scipy.spatial import cKDTree

from ...kernels import kernel, row_kernel
from .plane import EPS, RAD, bearing, cross, norm360


@kernel
def contacts_kernel(x, y, heading, speed, kts, max_range, pairs, dense, n_own):
    """Contacts, one row per ordered pair (own, other) with centres within max_range and own < n_own
    (the ships that decide; the others, e.g. remote ships, are contacts only), sorted by own then
    other.  dense: test every pair; else pairs (P, 2), i < j in any order, are the candidates.

    Returns (ids (2, R): own, other; f (10, R): range, true bearing, relative bearing, target angle,
    CPA, TCPA, relative speed (kt), range rate (kt), intercept range of own and of the other).
    Speeds are converted to yd/s with kts (yd/s per knot).

    The pairs are placed in (i, j) order (dense: as enumerated; else after two stable counting
    sorts), each at the write heads of ships i and j, so every ship's rows come out in order of the
    other ship; then the rows are computed in sequence (_contact_row; computing both rows of a pair
    at once is cheaper in arithmetic, but writing them far apart costs more).
    """
    n = len(x)
    deg = np.zeros(n + 1, np.int64)
    if dense:
        for i in range(n):
            for j in range(i + 1, n):
                if math.hypot(x[j] - x[i], y[j] - y[i]) <= max_range:
                    deg[i + 1] += 1
                    deg[j + 1] += 1
    else:
        for p in range(len(pairs)):
            deg[pairs[p, 0] + 1] += 1
            deg[pairs[p, 1] + 1] += 1
    deg[n_own + 1:] = 0  # no rows of their own for ships from n_own on
    head = np.cumsum(deg)[:n]
    rows = deg.sum()
    ids = np.empty((2, rows), np.int64)
    if dense:
        for i in range(n):
            for j in range(i + 1, n):
                if math.hypot(x[j] - x[i], y[j] - y[i]) <= max_range:
                    _place(i, j, head, ids, n_own)
    else:
        order = _counting_sort(pairs[:, 1], n, np.arange(len(pairs)))
        for p in _counting_sort(pairs[:, 0], n, order):
            _place(pairs[p, 0], pairs[p, 1], head, ids, n_own)
    return ids, contact_rows_kernel(ids, x, y, heading, speed, kts)


@kernel
def contact_rows_kernel(ids, x, y, heading, speed, kts):
    """contacts_kernel's f for given rows ids (2, R) (own, other)."""
    n = len(x)
    hx, hy, v = np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        r = heading[i] * RAD
        hx[i], hy[i], v[i] = math.sin(r), math.cos(r), speed[i] * kts
    f = np.empty((10, ids.shape[1]))
    for k in range(ids.shape[1]):
        _contact_row(k, ids[0, k], ids[1, k], f, x, y, heading, hx, hy, v, kts)
    return f


@row_kernel
def _place(i, j, head, ids, n_own):
    """Rows (i, j) and (j, i) at the write heads of ships i and j (each only if that ship is < n_own)."""
    if i < n_own:
        k = head[i]
        head[i] += 1
        ids[0, k], ids[1, k] = i, j
    if j < n_own:
        m = head[j]
        head[j] += 1
        ids[0, m], ids[1, m] = j, i


@kernel
def _counting_sort(key, n, order):
    """order (indices into key, values 0..n-1) stably sorted by key."""
    start = np.zeros(n + 1, np.int64)
    for p in order:
        start[key[p] + 1] += 1
    start = np.cumsum(start)
    out = np.empty_like(order)
    for p in order:
        out[start[key[p]]] = p
        start[key[p]] += 1
    return out


@row_kernel
def _contact_row(k, o, t, f, x, y, heading, hx, hy, v, kts):
    """Row k: own ship o, contact t (hx, hy heading vectors, v speeds in yd/s).

    Relative-motion plot: r = p_t - p_o, v = v_t - v_o, t_cpa = -(r . v)/|v|^2 (0 without relative
    motion), cpa = |r + v t_cpa|, range rate = r . v / |r|.  Seed intercept: p_o + t1 h_o = p_t + t2 h_t
    by Cramer's rule, t1 = (r x h_t)/(h_o x h_t), t2 = (r x h_o)/(h_o x h_t), valid only ahead of
    both (t1, t2 > 0; course lines not parallel), else inf.  Target angle: own ship's relative
    bearing seen from the contact.
    """
    dx, dy = x[t] - x[o], y[t] - y[o]
    rng = math.hypot(dx, dy)
    tb = bearing(dx, dy)
    rvx, rvy = v[t] * hx[t] - v[o] * hx[o], v[t] * hy[t] - v[o] * hy[o]
    rv2 = rvx * rvx + rvy * rvy
    rdv = dx * rvx + dy * rvy
    tcpa = -rdv / rv2 if rv2 > EPS else 0.0
    den = cross(hx[o], hy[o], hx[t], hy[t])
    t1 = cross(dx, dy, hx[t], hy[t]) / den
    t2 = cross(dx, dy, hx[o], hy[o]) / den
    ok = abs(den) > 1e-9 and t1 > 0 and t2 > 0
    f[0, k] = rng
    f[1, k] = tb
    f[2, k] = norm360(tb - heading[o])
    f[3, k] = norm360(bearing(-dx, -dy) - heading[t])
    f[4, k] = math.hypot(dx + rvx * tcpa, dy + rvy * tcpa)
    f[5, k] = tcpa
    f[6, k] = math.sqrt(rv2) / kts
    f[7, k] = (rdv / rng if rng > 0 else 0.0) / kts
    f[8, k] = t1 if ok else np.inf
    f[9, k] = t2 if ok else np.inf


def pairs_within(x, y, radius):
    """Unordered ship pairs (i < j, any order) with centres within radius, (P, 2) int64, from a cKDTree."""
    if len(x) < 2:
        return np.empty((0, 2), np.int64)
    tree = cKDTree(np.column_stack([x, y]))
    return np.ascontiguousarray(tree.query_pairs(radius, output_type="ndarray"), dtype=np.int64).reshape(-1, 2)


NO_PAIRS = np.empty((0, 2), np.int64)
