"""Dead reckoning as a receiver computes it (IEEE 1278.1-2012 Annex E), vectorised over entities.

Position, world coordinates:  P = P0 + V0 dt            (FPW 2, RPW 3)
                              P = P0 + V0 dt + A0 dt^2/2 (RVW 4, FVW 5);  static (1) stays at P0.
Orientation (R = rotating: RPW 3, RVW 4), with w the body angular velocity, |w| = a / dt:
  C(t) = DR C0,  DR = cos(a) I + (1 - cos a) u u^T - sin(a) [u x]   (E.7, u = w / |w|)
where C is the ECEF -> body direction-cosine matrix of psi/theta/phi.
"""

from __future__ import annotations

import numpy as np

from .enums import DRM_FVW, DRM_RPW, DRM_RVW, DRM_STATIC

ROTATING = (DRM_RPW, DRM_RVW)
ACCELERATING = (DRM_RVW, DRM_FVW)


def position(drm, p0, v0, a0, dt):
    """Dead-reckoned ECEF positions (N, 3) after dt seconds (N,) for algorithms drm (N,)."""
    drm = np.asarray(drm)
    dt = np.asarray(dt, dtype=float)[..., None]
    moving = (drm != DRM_STATIC)[..., None]
    accel = np.isin(drm, ACCELERATING)[..., None]
    return p0 + moving * (v0 * dt + accel * 0.5 * a0 * dt * dt)


def rotation(w, dt):
    """DR matrices (N, 3, 3) for body angular velocities w (N, 3) rad/s over dt (N,) s (E.7)."""
    w = np.asarray(w, dtype=float)
    dt = np.asarray(dt, dtype=float)
    rate = np.linalg.norm(w, axis=-1)
    a = rate * dt
    u = np.divide(w, rate[..., None], out=np.zeros_like(w), where=rate[..., None] > 1e-12)
    ca, sa = np.cos(a)[..., None, None], np.sin(a)[..., None, None]
    skew = np.zeros(w.shape[:-1] + (3, 3))
    skew[..., 0, 1], skew[..., 0, 2], skew[..., 1, 2] = -u[..., 2], u[..., 1], -u[..., 0]
    skew[..., 1, 0], skew[..., 2, 0], skew[..., 2, 1] = u[..., 2], -u[..., 1], u[..., 0]
    return ca * np.eye(3) + (1.0 - ca) * u[..., :, None] * u[..., None, :] - sa * skew


def orientation(drm, c0, w, dt):
    """Dead-reckoned ECEF -> body DCMs (N, 3, 3): rotated for RPW/RVW, held otherwise."""
    rot = np.isin(np.asarray(drm), ROTATING)[..., None, None]
    return np.where(rot, rotation(w, dt) @ c0, c0)


def angular_velocity(c0, c1, dt):
    """Body angular velocity (N, 3) rad/s that takes DCM c0 to c1 in dt s (inverse of E.7)."""
    r = np.swapaxes(c1 @ np.swapaxes(c0, -1, -2), -1, -2)  # = Rodrigues R(u, a), DR = R^T
    s = 0.5 * np.stack([r[..., 2, 1] - r[..., 1, 2], r[..., 0, 2] - r[..., 2, 0], r[..., 1, 0] - r[..., 0, 1]], axis=-1)
    cos_a = np.clip((np.trace(r, axis1=-2, axis2=-1) - 1.0) * 0.5, -1.0, 1.0)
    a = np.arctan2(np.linalg.norm(s, axis=-1), cos_a)
    sin_a = np.sin(a)
    scale = np.divide(a, sin_a, out=np.ones_like(a), where=sin_a > 1e-12)
    dt = np.asarray(dt, dtype=float)
    return s * (scale / np.where(dt > 0, dt, np.inf))[..., None]


def angle_between(c_a, c_b):
    """Rotation angle (rad, N) between two stacks of DCMs: acos((tr(Ca Cb^T) - 1) / 2)."""
    tr = np.einsum("...ij,...ij->...", c_a, c_b)
    return np.arccos(np.clip((tr - 1.0) * 0.5, -1.0, 1.0))
