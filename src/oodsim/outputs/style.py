"""Matplotlib set-up shared by every plot: headless backend, one look."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

plt.rcParams.update({"figure.dpi": 110, "axes.grid": True, "grid.alpha": 0.3, "font.size": 9})


def hull_outline(x, y, heading_deg, length, beam):
    """Pointed-bow hull outline (closed polygon, yards) at a position and heading, for drawing."""
    import numpy as np

    half_l, half_b = length / 2.0, beam / 2.0
    local = np.array([[0.0, half_l], [half_b, 0.25 * half_l], [half_b, -half_l], [-half_b, -half_l],
                      [-half_b, 0.25 * half_l], [0.0, half_l]])  # (east, north) for heading 000
    h = np.radians(heading_deg)
    c, s = np.cos(h), np.sin(h)
    ex = local[:, 0] * c + local[:, 1] * s
    ny = -local[:, 0] * s + local[:, 1] * c
    return x + ex, y + ny
