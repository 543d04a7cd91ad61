"""tracks.png: the chart, every entity's track, start and end marks, orders and incidents."""

from __future__ import annotations

import csv
from collections import defaultdict
from pathlib import Path

import numpy as np

from ..sensing.hulls import hull_outline
from ..shipclass import SHIP_CLASSES, ClassNames, ClassTable, load_class
from .recorder import read_events
from .style import plt

LAND = "#b5c4a1"
WATER = "#e4f0fa"
CLASS_COLOURS = ClassTable(ClassNames(), lambda c: c.plot_colour, ship=False)  # [display] plot_colour


def read_tracks(run_dir: Path) -> dict:
    """tracks.csv -> {id: {"class": str, "t": array, "x": ..., "y": ..., "heading": ...}}."""
    cols = defaultdict(lambda: defaultdict(list))
    classes = {}
    with open(Path(run_dir) / "tracks.csv", newline="", encoding="utf-8") as f:
        for row in csv.DictReader(f):
            try:
                vals = [float(row[k]) for k in ("t", "x", "y", "heading")]
            except (TypeError, ValueError):
                continue  # a half-written last row of an interrupted run
            c = cols[row["id"]]
            for k, v in zip(("t", "x", "y", "heading"), vals):
                c[k].append(v)
            classes[row["id"]] = row["class"]
    return {i: {"class": classes[i], **{k: np.array(v) for k, v in c.items()}} for i, c in cols.items()}


def draw_chart(ax, chart=None, area=None) -> None:
    if chart is not None:
        xmin, ymin, xmax, ymax = chart.bounds
        pad = 0.06 * max(xmax - xmin, ymax - ymin)
        ax.add_patch(plt.Rectangle((xmin - pad, ymin - pad), xmax - xmin + 2 * pad, ymax - ymin + 2 * pad,
                                   color=LAND, zorder=0))
        ax.fill(chart.shore[:, 0], chart.shore[:, 1], color=WATER, zorder=0.5)
        for isl in chart.islands:
            ax.fill(isl[:, 0], isl[:, 1], color=LAND, ec="#55704a", zorder=0.6)
        for name, poly in chart.zones.items():
            ax.plot(*np.vstack([poly, poly[:1]]).T, color="0.6", lw=0.5, ls=":", zorder=0.7)
            cx, cy = chart.zone_centers[name]
            ax.text(cx, cy, name, color="0.45", fontsize=9, ha="center", va="center", zorder=0.7)
        for name, (bx, by) in chart.beacons.items():
            ax.plot(bx, by, marker="^", color="tab:red", ms=6, zorder=3)
            ax.annotate(f"beacon {name}", (bx, by), fontsize=7, color="tab:red", xytext=(4, 4),
                        textcoords="offset points")
    if area is not None:
        draw_box(ax, area)


def draw_box(ax, area, margins=None) -> None:
    """The box world's operating area and the inner edges of its edge boxes (ships', helicopter's)."""
    from ..ood.params import DEFAULT_PARAMS

    x0, y0, x1, y1 = area
    ax.add_patch(plt.Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec="tab:gray", lw=1.2, zorder=1))
    if margins is None:
        margins = (DEFAULT_PARAMS["box_margin"], DEFAULT_PARAMS["box_helo_margin"])
    for m, ls, what in zip(margins, ("--", ":"), ("ships'", "helo's")):
        m = min(m, min(x1 - x0, y1 - y0) / 3.0)
        ax.add_patch(plt.Rectangle((x0 + m, y0 + m), x1 - x0 - 2 * m, y1 - y0 - 2 * m, fill=False, ec="0.55",
                                   lw=0.7, ls=ls, zorder=1, label=f"edge boxes ({what}, {m:,.0f} yd)"))


AIR_EVENTS = {"launch": ("^", "tab:red"), "land": ("v", "tab:green"), "takeoff": ("^", "tab:green"),
              "hover": ("D", "tab:green")}


def plot_run(run_dir: Path, title: str, chart=None, area=None, out_name: str = "tracks.png") -> Path:
    """tracks.png; with air entities flying beyond the area a second, wide panel shows their paths."""
    run_dir = Path(run_dir)
    tracks = read_tracks(run_dir)
    events = read_events(run_dir)
    air = {i: tr for i, tr in tracks.items() if tr["class"] in ("SAM", "AIR")}
    wide = area is not None and any(
        len(tr["x"]) and (tr["x"].min() < area[0] or tr["x"].max() > area[2] or tr["y"].min() < area[1]
                          or tr["y"].max() > area[3]) for tr in air.values())
    if wide:
        fig, (ax, ax2) = plt.subplots(1, 2, figsize=(16, 8), gridspec_kw={"width_ratios": [1.2, 1]})
        _draw_tracks(ax2, tracks, events, None, area, legend=False)
        ax2.set_title("all air entities (missiles, aircraft)")
        g = 0.15 * max(area[2] - area[0], area[3] - area[1])
    else:
        fig, ax = plt.subplots(figsize=(10, 8))
    _draw_tracks(ax, tracks, events, chart, area)
    if wide:
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlim(area[0] - g, area[2] + g)
        ax.set_ylim(area[1] - g, area[3] + g)
    ax.set_title(title)
    fig.tight_layout()
    path = run_dir / out_name
    fig.savefig(path)
    plt.close(fig)
    return path


def _draw_tracks(ax, tracks, events, chart, area, legend=True) -> None:
    draw_chart(ax, chart, area)
    last = {}
    for ident, tr in tracks.items():
        colour = CLASS_COLOURS.get(tr["class"], "tab:gray")
        ax.plot(tr["x"], tr["y"], color=colour, lw=1.0, label=f"{ident} ({tr['class']})", zorder=2)
        ax.plot(tr["x"][0], tr["y"][0], "o", color=colour, ms=5, zorder=3)
        if tr["class"] in SHIP_CLASSES:  # end mark: the hull outline at twice its size
            cls = load_class(tr["class"])
            poly = hull_outline(tr["x"][-1], tr["y"][-1], tr["heading"][-1], 2 * cls.length_yd, 2 * cls.beam_yd)[0]
            ax.fill(poly[:, 0], poly[:, 1], color=colour, zorder=3)
        last[ident] = tr
    for ev in events:
        tr = last.get(ev.get("entity"))
        if tr is None or len(tr["t"]) == 0:
            continue
        px = float(np.interp(ev["t"], tr["t"], tr["x"]))
        py = float(np.interp(ev["t"], tr["t"], tr["y"]))
        kind = ev.get("kind")
        if kind == "order":
            ax.plot(px, py, ".", color="k", ms=3, zorder=4)
        elif kind in ("collision", "grounding", "miss", "impact"):
            if "x" in ev and kind in ("miss", "impact"):
                px, py = ev["x"], ev["y"]
            ax.plot(px, py, "x", color="red", ms=10, mew=2, zorder=5)
            ax.annotate(f"{kind} t={ev['t']:.0f}s", (px, py), color="red", fontsize=8, xytext=(5, -10),
                        textcoords="offset points")
        elif kind in AIR_EVENTS:
            marker, colour = AIR_EVENTS[kind]
            ax.plot(px, py, marker, color=colour, mec="k", ms=7, zorder=5)
            ax.annotate(f"{kind} t={ev['t']:.0f}s", (px, py), color=colour, fontsize=7, xytext=(5, 5),
                        textcoords="offset points")
    ax.plot([], [], ".", color="k", label="order given")
    ax.plot([], [], "o", color="0.3", label="start")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x, yards east")
    ax.set_ylabel("y, yards north")
    if legend:
        ax.legend(loc="upper right", fontsize=7, framealpha=0.85)
