"""Tunable numbers of the OOD rules, and the resolution of the facts Python writes.

Every parameter becomes a CLIPS global `?*name-with-dashes*` (declared and documented in
rules/templates.clp); Python defines them before the rule files load, so a user rule file loaded
afterwards can redefine one.  Units are in the names' comments below.
"""

from __future__ import annotations

from ..errors import UserError

DEFAULT_PARAMS: dict[str, float] = {
    # COLREG (collision.clp)
    "act_range": 12000.0,  # yd: contacts farther than this are not assessed for risk
    "cpa_risk": 2000.0,  # yd: CPA under this with TCPA in [0, tcpa_act) = risk of collision
    "tcpa_act": 900.0,  # s
    "cpa_danger": 800.0,  # yd: close quarters (slow down; the stand-on vessel acts)
    "tcpa_danger": 300.0,  # s
    "tcpa_stand_on": 420.0,  # s: stand-on acts alone when CPA < cpa_risk and TCPA under this
    "clear_range": 2500.0,  # yd: past CPA and farther than this = clear, resume
    "no_intercept": 1.0e8,  # yd: intercept_range at or over this = no intercept fwd of both beams
    "meet_sector": 10.0,  # deg: half-width of the head-on sector
    "stern_sector": 112.5,  # deg rel: 112.5..247.5 = stern sector (22.5 deg abaft the beam)
    "alter": 30.0,  # deg: smallest alteration (Rule 8; the seed's 30)
    "not_acting_turn": 10.0,  # deg: a give-way vessel that turned less than this ...
    "not_acting_speed": 2.0,  # kt: ... and changed speed less than this is not keeping clear
    "turn_settle": 5.0,  # deg: within this of the ordered heading = turn finished
    "colav_replan": 5.0,  # s: the avoidance plans (colav-plan, ood/colav.py) are made again this often
    # (each class's crash-stop head reach / speed, colav-plan's speed lag, is head_reach_time_s in
    # the [ood] section of its class file; tcpa_danger / 4 for a class without a file)
    # shoreline.clp / zones.clp
    "gnct_factor": 2.0,  # get-no-closer-than = max(gnct_min, gnct_factor * tactical diameter)
    "gnct_min": 600.0,  # yd
    "shore_bow_factor": 0.5,  # nearest shore fwd of the beam under this * gnct is near too
    "shore_flank_factor": 0.8,  # shore on a 30-degree bow ray under this * gnct is near too
    "shore_emergency_factor": 0.5,  # shore under this * gnct: shore avoidance outranks COLREG
    "stand_on_wait": 60.0,  # s the stand-on vessel gives the give-way vessel to act
    "shore_clear_factor": 1.5,  # a side is open when its ray is clear beyond this * gnct
    "shore_min_turn": 10.0,  # deg: smaller zone turns are not used
    "shore_fit_factor": 1.2,  # a turn fits a side when its 30/60/90 rays clear this * TD * 1.1/1.15/1.0 (her path)
    "shore_stop_factor": 0.75,  # x TD, her advance: shore ahead nearer -> the whole 90 at once (stop: head reach)
    "shore_swing_min_rate": 0.25,  # deg/s: a ship swinging this fast is judged on her circle (swing-fits)
    "shore_turn_ending": 15.0,  # deg: a shore turn with less to go may be reversed to the side that fits
    "shore_away_min_rel": 5.0,  # deg: a near shore point further off the bow picks the open side (away)
    "zone_divisor": 3.0,  # zones I-III: turn = centre relative bearing / this (seed)
    "beacon_d_from": 340.0,  # deg true: headings from here ...
    "beacon_d_to": 160.0,  # ... to here steer at beacon D in zones IV-V, else beacon F
    # transit.clp
    "goal_tolerance": 2.0,  # deg
    "goal_slow_range": 2000.0,  # yd
    "goal_slow_speed": 5.0,  # kt
    "goal_arrive": 200.0,  # yd
    # box.clp (box world)
    "box_margin": 1500.0,  # yd: depth of the ships' edge boxes inside the area
    "box_helo_margin": 3000.0,  # yd: depth of the helicopter's (larger) edge boxes
    "box_tolerance": 45.0,  # deg: ordered heading within this of the inward heading = on station
    "box_max_left": 150.0,  # deg: largest left turn in one order (longer turns in stages)
    "box_table": 1.0,  # 1 = the seed's crude collision table, 0 = off (COLREG rules instead)
    "box_collision_range": 3000.0,  # yd: collision flag range dead ahead (sectors scale it)
    "box_avoid_turn": 60.0,  # deg: turn this far away from a flagged contact (again while flagged)
    # helo.clp
    "helo_speed_factor": 3.0,  # approach at this times the ship's speed (seed) ...
    "helo_min_approach": 40.0,  # kt: ... and at least this
    "helo_approach_height": 40.0,  # yd above the deck while approaching
    "helo_close_time": 8.0,  # s: closing speed = range / this near the ship (Python: intercept-*)
    "helo_align": 15.0,  # deg: heading matched within this
    "helo_goaround_speed": 60.0,  # kt
    "helo_astern": 600.0,  # yd: approach point astern of the aim point (Python computes its bearing)
    "helo_astern_capture": 150.0,  # yd
    "helo_station_time": 10.0,  # s: close the along-deck offset in about this
    "helo_lateral_gain": 1.0,  # deg per yd of athwartships offset ...
    "helo_lateral_max": 20.0,  # deg: ... at most
    "helo_touchdown": 1.0,  # yd above the deck = on deck
    "helo_hover_height": 15.0,  # yd above the deck when hovering
    "helo_launch_altitude": 150.0,  # yd
    "helo_launch_speed": 100.0,  # kt
    "helo_launch_tolerance": 5.0,  # yd and kt
    # missile.clp
    "missile_pn": 0.0,  # 1 = proportional navigation after the pitch-over, 0 = tail chase (seed)
    "missile_pn_capture": 20.0,  # deg: PN takes over inside this angle between path and LOS
    "missile_nav_gain": 4.0,  # N: turn rates = N x line-of-sight rates
}

# Deadband of each fact slot Python writes: a slot is rewritten only when its value moved by more
# than this since it was last written (0 = on any change), so every slot a rule sees is within
# this of the current value, and a quiet cycle costs almost nothing.  Units of the slot.
# Bearings of other ships and of the shore to the degree, as an OOD reads them off a radar repeater
# (a radar bearing is good to about 1 degree); own heading, goal and beacon bearings to half a degree.
# Every modified fact costs CLIPS about 7 us and re-fires the rules that depend on it (docs/benchmarks.md).
DEFAULT_RESOLUTION: dict[str, float] = {
    "x": 2.0, "y": 2.0, "heading": 0.5, "speed": 0.05, "ordered-heading": 0.0,
    "ordered-speed": 0.0, "max-speed": 0.0, "length": 0.0, "tactical-diameter": 0.0,
    "goal-x": 0.0, "goal-y": 0.0, "goal-bearing": 0.5, "goal-range": 2.0, "turn-rate": 0.05,
    "range": 2.0, "true-bearing": 1.0, "rel-bearing": 1.0, "target-angle": 1.0, "cpa": 5.0,
    "tcpa": 0.5, "intercept-range": 5.0, "other-heading": 1.0, "other-speed": 0.05,
    "ahead-range": 5.0, "fwd-range": 5.0, "fwd-rel-bearing": 1.0, "clear-port-90": 5.0,
    "clear-port-60": 5.0, "clear-port-30": 5.0, "clear-stbd-30": 5.0, "clear-stbd-60": 5.0,
    "clear-stbd-90": 5.0, "nearest-range": 5.0,
    "center-rel-bearing": 1.0, "beacon-d-true-bearing": 0.5, "beacon-f-true-bearing": 0.5,
}

# ... plus, for a contact, this much per yard of her range: a plotted contact's numbers are as good
# as its bearing, and a bearing's error grows with the range (0.1 degree is 0.0017 yd per yd).  At
# 10,000 yd: CPA and intercept range to 25 yd, TCPA to 10.5 s, range to 7 yd; at 2,000 yd: 9 yd,
# 2.5 s, 3 yd.  Distant contacts that drift slowly through a rule's thresholds (cpa-risk 2,000 yd,
# tcpa-act 900 s) were a third of a 1,000-ship fleet's fact writes.
DEFAULT_RANGE_RESOLUTION: dict[str, float] = {"range": 0.0005, "cpa": 0.002, "tcpa": 0.001, "intercept-range": 0.002}


def clips_global(name: str) -> str:
    """Python parameter name -> CLIPS global name without the ?* *: `cpa_risk` -> `cpa-risk`."""
    return name.replace("_", "-")


def merge_params(params: dict | None, source: str = "params") -> dict[str, float]:
    """Defaults updated with `params`; unknown names or non-numbers raise UserError."""
    out = dict(DEFAULT_PARAMS)
    for key, value in (params or {}).items():
        k = key.replace("-", "_")
        if k not in DEFAULT_PARAMS:
            raise UserError(f"{source}: unknown OOD parameter {key!r} (known: {', '.join(sorted(DEFAULT_PARAMS))})")
        try:
            out[k] = float(value)
        except (TypeError, ValueError):
            raise UserError(f"{source}: OOD parameter {key!r} must be a number, got {value!r}") from None
    return out


def merge_range_resolution(resolution: dict | float | None) -> dict[str, float]:
    """Per-yard-of-range deadbands of contact slots: the defaults, none when `resolution` is one
    number (0 = every slot exact), none for a slot `resolution` sets itself."""
    if isinstance(resolution, (int, float)):
        return {}
    given = {k.replace("_", "-") for k in (resolution or {})}
    return {k: v for k, v in DEFAULT_RANGE_RESOLUTION.items() if k not in given}


def merge_resolution(resolution: dict | float | None) -> dict[str, float]:
    """Default deadbands, all set to one number (0 = exact) or updated per slot."""
    if resolution is None:
        return dict(DEFAULT_RESOLUTION)
    if isinstance(resolution, (int, float)):
        return {k: float(resolution) for k in DEFAULT_RESOLUTION}
    out = dict(DEFAULT_RESOLUTION)
    for k, v in resolution.items():
        k = k.replace("_", "-")
        if k not in out:
            raise UserError(f"resolution: unknown fact slot {k!r}")
        out[k] = float(v)
    return out
