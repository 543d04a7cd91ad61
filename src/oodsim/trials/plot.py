"""Trial plot: the track with hull outlines, and time histories of heading, rate, rudder, speed, roll."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..outputs.style import plt
from ..sensing.hulls import hull_outline
from ..shipclass import ShipClass
from .runner import History


def plot_trial(kind: str, cls: ShipClass, hist: History, result: dict, speed_kts: float, path: Path) -> Path:
    fig = plt.figure(figsize=(12, 6.5))
    grid = fig.add_gridspec(4, 2, width_ratios=[1.1, 1.0])
    ax = fig.add_subplot(grid[:, 0])
    ax.plot(hist.x, hist.y, color="tab:blue", lw=1.2, label="track (reference point)")
    every = max(1, len(hist.t) // 14)
    for i in range(0, len(hist.t), every):
        poly = hull_outline(hist.x[i], hist.y[i], hist.heading[i], cls.length_yd, cls.beam_yd)[0]
        ax.fill(poly[:, 0], poly[:, 1], color="0.35", alpha=0.6, lw=0)
    if kind == "turn":
        adv, tr, td = result["advance_yd"], result["transfer_yd"], result["tactical_diameter_yd"]
        side = np.sign(hist.x[-1] if hist.x[-1] != 0 else 1.0)
        ax.plot([0, 0], [0, adv], "k--", lw=0.8)
        ax.plot([0, side * tr], [adv, adv], "k--", lw=0.8)
        ax.annotate(f"advance {adv:.0f} yd", (0, adv / 2), textcoords="offset points", xytext=(6, 0))
        ax.annotate(f"transfer {tr:.0f} yd", (side * tr / 2, adv), textcoords="offset points", xytext=(-30, 6))
        ax.axvline(side * td, color="tab:red", lw=0.8, ls=":")
        ax.annotate(f"tactical diameter {td:.0f} yd", (side * td, 0), color="tab:red",
                    textcoords="offset points", xytext=(-150 * (side > 0), -12))
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x, yards east")
    ax.set_ylabel("y, yards north")
    ax.set_title(f"{cls.name} {kind} trial at {speed_kts:.1f} kt")
    series = [
        ("heading change, deg", hist.turned),
        ("rudder, deg / turn rate, deg/s x10", None),
        ("speed, kt", hist.speed),
        ("roll, deg", hist.roll),
    ]
    for row, (label, data) in enumerate(series):
        a = fig.add_subplot(grid[row, 1])
        if data is None:
            a.plot(hist.t, hist.rudder, label="rudder")
            a.plot(hist.t, 10 * hist.r, label="r x10")
            a.legend(loc="upper right", fontsize=7)
        else:
            a.plot(hist.t, data)
        a.set_ylabel(label, fontsize=8)
        if row == len(series) - 1:
            a.set_xlabel("time, s")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return path
