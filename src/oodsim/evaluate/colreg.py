"""Encounters found in the tracks, and COLREG scores (Rules 8, 14, 15, 17) from orders + tracks.

An encounter is a run of samples where a pair has risk of collision by the rules' own test
(range < act_range, CPA < cpa_risk, 0 < TCPA < tcpa_act), gaps up to `MERGE_GAP_S` merged, up to
the closest approach that follows.  The situation is classified from the geometry at its onset.
How each rule is scored is written out in docs/eval.md.
"""

from __future__ import annotations

import re

import numpy as np

from ..errors import UserError
from ..ood.params import DEFAULT_PARAMS
from ..shipclass import load_class
from ..units import heading_vector, norm180
from .tracks import PairGeometry, Tracks, classify, episodes, pair_geometry

MERGE_GAP_S = 120.0  # s: risk that lapses for less than this is the same encounter
MIN_TURN_DEG = 5.0  # an order turning less than this is not a course alteration
MIN_SPEED_KT = 1.0  # ... changing speed by less than this is not a speed alteration
RULE8_TURN_DEG = 30.0  # Rule 8: readily apparent course alteration
RULE8_SPEED_FRACTION = 0.25  # ... or a speed change of at least this fraction
ATTRIBUTED_LEAD_S = 30.0  # an order naming the other may come this long before the track onset
UNATTRIBUTED_LEAD_S = 2.0  # other orders count from this long before the onset
TOL_CPA_YD, TOL_TCPA_S = 25.0, 5.0  # tracks (1 Hz) vs the OOD's sensing (10 Hz, deadbands)

_SITUATION = re.compile(r"^\s*(meeting|crossing|overtaking|overtaken|close-quarters)\s*:\s*(\S+?)[,\s]")
_CLEAR = re.compile(r"^\s*clear of\s+(\S+?)\s*:")


_PLANNED = re.compile(r"(?:^|;)\s*(?:meeting|crossing|overtaking|overtaken|close-quarters)\s*:\s*(\S+?)\s+\(")


def named_vessel(order: dict) -> str | None:
    """The contact an order's `why` names ("crossing: B bearing ..." or "clear of B: ..."), else None."""
    why = order.get("why") or ""
    m = _SITUATION.match(why) or _CLEAR.match(why)
    return m.group(2 if m.re is _SITUATION else 1) if m else None


def named_vessels(order: dict) -> set[str]:
    """Every contact an order is about: the one its `why` names and, for a plan (colav-plan weighs
    all of own ship's encounters at once: "crossing: B (hold); meeting: C (head-on) → plan: ..."),
    every encounter it lists; empty for an order naming nobody."""
    why = order.get("why") or ""
    named = named_vessel(order)
    out = {named} if named is not None else set()
    if "→ plan:" in why:
        out.update(_PLANNED.findall(why.split("→ plan:")[0]))
    return out


def course_change(order: dict) -> float:
    """Signed alteration of the ordered course, degrees (+ = starboard)."""
    try:
        return float(norm180(float(order["heading"]) - float(order["prev_heading"])))
    except (KeyError, TypeError, ValueError):
        return 0.0


def speed_change(order: dict) -> float:
    """Change of the ordered speed, knots."""
    try:
        return float(order["speed"]) - float(order["prev_speed"])
    except (KeyError, TypeError, ValueError):
        return 0.0


STARBOARD_FIRST = ("head-on", "crossing-starboard")  # a first course change must be to starboard


def first_course_change(orders, ship: str):
    """The ship's first order (by time) that alters the ordered course by >= MIN_TURN_DEG, else None."""
    mine = sorted((o for o in orders if o.get("entity") == ship and o.get("kind", "order") == "order"),
                  key=lambda o: float(o["t"]))
    return next((o for o in mine if abs(course_change(o)) >= MIN_TURN_DEG), None)


def first_action_check(situations, direction: str | None) -> tuple[str, bool | None]:
    """Is a first course change in `direction` ('starboard', 'port', None = none) COLREG-correct for
    targets in these situations (at the start)?  Starboard if any is head-on or crossing from
    starboard (Rules 14, 15/16), else not to port if any crosses from port (Rule 17 c); else no check."""
    sits = set(situations)
    if sits & set(STARBOARD_FIRST):
        return "starboard", direction == "starboard"
    if "crossing-port" in sits:
        return "not port", direction != "port"
    return "-", None


def is_avoiding(order: dict) -> bool:
    """An order from the COLREG rules that avoids (not a resume after the encounter)."""
    rules = [str(r) for r in order.get("rules") or []]
    return (any(r.startswith("colreg-") for r in rules) and not any("resume" in r for r in rules)
            and not _CLEAR.match(order.get("why") or ""))


def is_navigational(order: dict) -> bool:
    """An order that only grounding avoidance (shore/zone rules) gave: excused under Rule 2(b)."""
    rules = [str(r) for r in order.get("rules") or []]
    return bool(rules) and all(r.startswith(("shore-", "zone-")) for r in rules)


def orders_by_ship(events) -> dict:
    """Order events per entity, sorted by time."""
    out: dict = {}
    for ev in events:
        if ev.get("kind") == "order" and "t" in ev:
            out.setdefault(ev.get("entity"), []).append(ev)
    for v in out.values():
        v.sort(key=lambda e: float(e["t"]))
    return out


def first_alteration(orders, other: str, t0: float, t1: float, course_only: bool = False):
    """First order in [t0, t1] that alters course (or speed) and is not about a third vessel."""
    for o in orders:
        t = float(o["t"])
        named = named_vessels(o)
        lead = ATTRIBUTED_LEAD_S if other in named else UNATTRIBUTED_LEAD_S
        if t < t0 - lead or t > t1:
            continue
        if named and other not in named:
            continue
        turned = abs(course_change(o)) >= MIN_TURN_DEG
        if turned or (not course_only and abs(speed_change(o)) >= MIN_SPEED_KT):
            return o
    return None


def first_avoiding(orders, other: str, t0: float, t1: float):
    """First COLREG avoiding order about `other` in the window."""
    for o in orders:
        t = float(o["t"])
        if t0 - ATTRIBUTED_LEAD_S <= t <= t1 and is_avoiding(o):
            named = named_vessels(o)
            if other in named or not named:
                return o
    return None


def _score(outcome: str, ship: str, detail: str, t=None) -> dict:
    return {"ship": ship, "outcome": outcome, "detail": detail, "t": None if t is None else round(float(t), 1)}


def _describe(o: dict) -> str:
    rules = ",".join(o.get("rules") or []) or "?"
    return (f"t={float(o['t']):.0f}s course {course_change(o):+.0f}°, speed {speed_change(o):+.1f} kt ({rules})")


def score_rule8(ship, orders, other, t0, t1, tr: Tracks) -> dict:
    """Rule 8: the first avoiding action is a course change >= 30° or a substantial speed change."""
    o = first_avoiding(orders, other, t0, t1)
    if o is None:
        return _score("na", ship, "no avoiding order")
    dc, ds = abs(course_change(o)), abs(speed_change(o))
    prev = max(float(o.get("prev_speed") or 0.0), 0.1)
    k0 = tr.index_at(float(o["t"]))
    k1 = tr.index_at(float(o["t"]) + 300.0)
    achieved = float(np.max(np.abs(norm180(tr.heading[ship][k0:k1 + 1] - tr.heading[ship][k0])))) if k1 >= k0 else 0.0
    ok = dc >= RULE8_TURN_DEG - 0.05 or ds / prev >= RULE8_SPEED_FRACTION
    return _score("pass" if ok else "fail", ship, f"{_describe(o)}; turned {achieved:.0f}° in 5 min", o["t"])


def score_rule14(ship, orders, other, t0, t1, closest_yd, params) -> dict:
    """Rule 14 (head-on): the first course alteration is to starboard."""
    o = first_alteration(orders, other, t0, t1, course_only=True)
    if o is None:
        if closest_yd < params["cpa_danger"]:
            return _score("fail", ship, f"no course alteration, closest {closest_yd:,.0f} yd")
        return _score("na", ship, f"no course alteration needed (closest {closest_yd:,.0f} yd)")
    if course_change(o) > 0:
        return _score("pass", ship, _describe(o), o["t"])
    if is_navigational(o):
        return _score("excused", ship, "to port for the shore: " + _describe(o), o["t"])
    return _score("fail", ship, "to port: " + _describe(o), o["t"])


def crossed_ahead(tr: Tracks, give_way: str, stand_on: str, t0: float, t1: float):
    """Where the give-way ship crossed the stand-on ship's course line: list of (t, along_yd); + = ahead."""
    k0, k1 = tr.index_at(t0), tr.index_at(t1)
    e, n = heading_vector(tr.heading[stand_on][k0:k1 + 1])
    dx = tr.x[give_way][k0:k1 + 1] - tr.x[stand_on][k0:k1 + 1]
    dy = tr.y[give_way][k0:k1 + 1] - tr.y[stand_on][k0:k1 + 1]
    along, lateral = dx * e + dy * n, dx * n - dy * e
    out = []
    for i in np.flatnonzero(np.sign(lateral[:-1]) * np.sign(lateral[1:]) < 0):
        f = lateral[i] / (lateral[i] - lateral[i + 1])
        t = tr.t[k0 + i] + f * (tr.t[k0 + i + 1] - tr.t[k0 + i])
        out.append((float(t), float(along[i] + f * (along[i + 1] - along[i]))))
    return out


def _half_tactical_diameter(tr: Tracks, ship: str) -> float:
    """Half her class's tactical diameter (yd; 0 for a class without a file): the transfer of a turn."""
    try:
        return 0.5 * float(load_class(str(tr.classes[ship])).tactical_diameter_yd)
    except (UserError, KeyError):
        return 0.0


def score_rule15(give_way, stand_on, tr: Tracks, t0, t1, turn_limit: float = 10.0) -> dict:
    """Rule 15 (crossing): the give-way ship does not cross ahead of the stand-on ship "if the
    circumstances of the case admit".  Excused: a crossing ahead of a stand-on ship that had herself
    turned `turn_limit` degrees or more since the onset (her new course line, not the give-way ship,
    put the crossing there); and one by a give-way ship that was already ahead of her within half
    her own tactical diameter of that course line at the onset (the transfer of any turn, to either
    side, carries her across it: the circumstances did not admit keeping off it)."""
    crossings = crossed_ahead(tr, give_way, stand_on, t0, t1)
    ahead = [(t, a) for t, a in crossings if a > 0]
    if ahead:
        t, a = ahead[0]
        what = f"crossed {stand_on}'s course line {a:,.0f} yd ahead of her at t={t:.0f}s"
        h = tr.heading[stand_on]
        k0 = tr.index_at(t0)
        turned = abs(float(norm180(h[tr.index_at(t)] - h[k0])))
        if turned >= turn_limit:
            return _score("excused", give_way, f"{what}, after she had turned {turned:.0f}°", t)
        e, n = heading_vector(h[k0])
        dx, dy = tr.x[give_way][k0] - tr.x[stand_on][k0], tr.y[give_way][k0] - tr.y[stand_on][k0]
        along, off_line = float(dx * e + dy * n), abs(float(dx * n - dy * e))
        if along > 0.0 and off_line < _half_tactical_diameter(tr, give_way):
            return _score("excused", give_way, f"{what}; at the onset she was {off_line:,.0f} yd off that line "
                          f"{along:,.0f} yd ahead of her, inside half her tactical diameter", t)
        return _score("fail", give_way, what, t)
    if crossings:
        t, a = crossings[0]
        return _score("pass", give_way, f"crossed {stand_on}'s course line {-a:,.0f} yd astern at t={t:.0f}s", t)
    return _score("pass", give_way, f"did not cross {stand_on}'s course line before the closest approach")


def free_to_act(stand_on, give_way, geo: PairGeometry, tr: Tracks, k_onset, t, params):
    """Rule 17 a ii / b at time t for one pair: (free, why not, the geometry as text).  Free when the
    give-way ship has not acted since the onset (turned < not_acting_turn, speed changed <
    not_acting_speed) and CPA < cpa_risk within tcpa_stand_on, or at close quarters (CPA < cpa_danger
    within tcpa_danger)."""
    k = tr.index_at(t)
    turned = abs(float(norm180(tr.heading[give_way][k] - tr.heading[give_way][k_onset])))
    slowed = abs(float(tr.speed[give_way][k] - tr.speed[give_way][k_onset]))
    acted = turned >= params["not_acting_turn"] or slowed >= params["not_acting_speed"]
    cpa, tcpa = float(geo.cpa_yd[k]), float(geo.tcpa_s[k])
    inside = cpa < params["cpa_risk"] + TOL_CPA_YD and -TOL_TCPA_S <= tcpa <= params["tcpa_stand_on"] + TOL_TCPA_S
    close = cpa < params["cpa_danger"] + TOL_CPA_YD and tcpa <= params["tcpa_danger"] + TOL_TCPA_S
    detail = f"CPA {cpa:,.0f} yd, TCPA {tcpa / 60:.1f} min; {give_way} had turned {turned:.0f}°"
    if close or (inside and not acted):
        return True, "", detail
    return False, "give-way vessel was acting" if acted and inside else "too early", detail


def score_rule17(stand_on, give_way, orders, geo: PairGeometry, tr: Tracks, k_onset, t0, t1, params,
                 situation, elsewhere=None) -> dict:
    """Rule 17: the stand-on ship's first action comes only when she must act (and not to port
    for a crossing vessel on her port side).  An early action is excused when, at that moment,
    `elsewhere(t)` names a duty to a third vessel (Rule 17 does not relieve her of it)."""
    o = first_alteration(orders, give_way, t0, t1)
    if o is None:
        return _score("pass", stand_on, "held course and speed")
    if is_navigational(o):
        return _score("excused", stand_on, "acted for the shore: " + _describe(o), o["t"])
    ta = float(o["t"])
    k = tr.index_at(ta)
    free, why_not, detail = free_to_act(stand_on, give_way, geo, tr, k_onset, ta, params)
    rel = float(geo.rel_bearing_ab[k] if geo.a == stand_on else geo.rel_bearing_ba[k])  # give-way seen from her
    what = f"{_describe(o)} at {detail}"
    if not free:
        duty = elsewhere(ta) if elsewhere is not None else None
        if duty:
            return _score("excused", stand_on, f"{duty}: {_describe(o)}; for {give_way} {detail}", ta)
        return _score("fail", stand_on, f"{why_not}: {what}", ta)
    if situation == "crossing" and rel >= 180.0 and course_change(o) <= -MIN_TURN_DEG:
        return _score("fail", stand_on, f"turned to port for a vessel on her port side: {what}", ta)
    return _score("pass", stand_on, what, ta)


def _still_closing(g: PairGeometry, eps: list[tuple[int, int]]) -> list[tuple[int, int]]:
    """Risk episodes of one pair, an episode joined to the one before when the two ships have not
    reached a closest approach in between (the range still falling when the risk comes back): an
    encounter lasts until the ships are past (Rules 8 d, 16, 17: until finally past and clear), so a
    CPA that drifted above cpa_risk for a while does not end it, nor start a new one with the roles
    read afresh from a geometry the manoeuvres made."""
    out: list[tuple[int, int]] = []
    for s, e in eps:
        if out:
            s0 = out[-1][0]
            if int(np.argmin(g.range_yd[s0:s])) == s - 1 - s0:  # nearest at the new onset: still closing
                out[-1] = (s0, e)
                continue
        out.append((s, e))
    return out


def find_encounters(tr: Tracks, ood: set, params=None) -> list[tuple[PairGeometry, int, int, int]]:
    """(pair geometry, onset, risk end, closest-approach index) for every encounter of a pair with an OOD ship."""
    p = {**DEFAULT_PARAMS, **(params or {})}
    dt = float(np.median(np.diff(tr.t))) if len(tr.t) > 1 else 1.0
    out = []
    ids = tr.surface_ids()
    for i, a in enumerate(ids):
        for b in ids[i + 1:]:
            if a not in ood and b not in ood:
                continue
            g = pair_geometry(tr, a, b)
            risk = ((g.range_yd < p["act_range"]) & (g.cpa_yd < p["cpa_risk"]) & (g.tcpa_s > 0)
                    & (g.tcpa_s < p["tcpa_act"]))
            eps = _still_closing(g, episodes(risk, max_gap=int(round(MERGE_GAP_S / dt))))
            for j, (s, e) in enumerate(eps):
                limit = min(eps[j + 1][0] if j + 1 < len(eps) else len(tr.t),
                            e + int(round(p["tcpa_act"] / dt)) + 1, len(tr.t))
                k = s + int(np.argmin(g.range_yd[s:limit]))
                out.append((g, s, e, k))
    return out


_MIRROR = {"crossing-starboard": "crossing-port", "crossing-port": "crossing-starboard",
           "overtaking": "overtaken", "overtaken": "overtaking", "head-on": "head-on", "none": "none"}


def _situations(g: PairGeometry, s: int, p) -> tuple[str, str]:
    """The situation at the onset as each ship of the pair sees it: (a's, b's)."""
    return (classify(g.rel_bearing_ab[s], g.rel_bearing_ba[s], p["meet_sector"], p["stern_sector"]),
            classify(g.rel_bearing_ba[s], g.rel_bearing_ab[s], p["meet_sector"], p["stern_sector"]))


def _roles(a: str, b: str, sit: str, sit_b: str) -> tuple[str, str] | None:
    """(give-way, stand-on) of a crossing or overtaking the two ships see alike, else None."""
    roles = {"crossing-starboard": (a, b), "crossing-port": (b, a), "overtaking": (a, b), "overtaken": (b, a)}
    return roles[sit] if sit in roles and sit_b == _MIRROR[sit] else None


def duty_elsewhere(found, tr: Tracks, ship: str, other: str, t: float, p) -> str | None:
    """A duty `ship` has at time t to a vessel other than `other`, from the tracks' encounters (onset
    up to the closest approach): she gives way to her (crossing, overtaking), meets her head-on, or
    stands on for her and is free to act (Rule 17 a ii / b); as text, else None."""
    for g, s, _, k, sit, sit_b in found:
        if ship not in (g.a, g.b) or other in (g.a, g.b) or not tr.t[s] - UNATTRIBUTED_LEAD_S <= t <= tr.t[k]:
            continue
        third = g.b if g.a == ship else g.a
        roles = _roles(g.a, g.b, sit, sit_b)
        if sit == "head-on" and sit_b == "head-on":
            return f"meeting {third} head-on (Rule 14)"
        if roles is not None and roles[0] == ship:
            return f"giving way to {third} (Rule {15 if sit.startswith('crossing') else 13})"
        if roles is not None and free_to_act(ship, third, g, tr, s, t, p)[0]:
            return f"free to act for {third} (Rule 17 a ii)"
    return None


def score_encounters(tr: Tracks, events, ood, params=None) -> list[dict]:
    """Every encounter with its situation, closest approach and Rule 8/14/15/17 scores."""
    p = {**DEFAULT_PARAMS, **(params or {})}
    ood = set(ood)
    orders = orders_by_ship(events)
    out = []
    found = [(g, s, e, k) + _situations(g, s, p) for g, s, e, k in find_encounters(tr, ood, p)]
    for g, s, e, k, sit, sit_b in found:
        a, b = g.a, g.b
        t0, t1 = float(tr.t[s]), float(tr.t[k])
        closest = float(g.range_yd[k])
        rec = {"a": a, "b": b, "t_onset": round(t0, 1), "t_closest": round(t1, 1),
               "closest_yd": round(closest, 1), "situation": sit, "give_way": None, "stand_on": None,
               "ood_view": {}, "scores": {"rule8": [], "rule14": [], "rule15": [], "rule17": []}}
        for ship, other in ((a, b), (b, a)):
            first = first_avoiding(orders.get(ship, []), other, t0, t1)
            if first is not None:
                rec["ood_view"][ship] = (first.get("rules") or ["?"])[0]
        roles = _roles(a, b, sit, sit_b)
        if roles is not None:
            rec["give_way"], rec["stand_on"] = roles
        elif sit != "head-on":
            rec["situation"] = f"{sit} (ambiguous: {b} sees {sit_b})"
        for ship, other in ((a, b), (b, a)):
            if ship in ood:
                rec["scores"]["rule8"].append(score_rule8(ship, orders.get(ship, []), other, t0, t1, tr))
        if sit == "head-on":
            for ship, other in ((a, b), (b, a)):
                if ship in ood:
                    rec["scores"]["rule14"].append(
                        score_rule14(ship, orders.get(ship, []), other, t0, t1, closest, p))
        gw, so = rec["give_way"], rec["stand_on"]
        if gw is not None and sit.startswith("crossing") and gw in ood:
            rec["scores"]["rule15"].append(score_rule15(gw, so, tr, t0, t1 + 10.0, p["not_acting_turn"]))
        if so is not None and so in ood:
            rec["scores"]["rule17"].append(score_rule17(
                so, gw, orders.get(so, []), g, tr, s, t0, t1, p,
                "crossing" if sit.startswith("crossing") else "overtaking",
                lambda t, so=so, gw=gw: duty_elsewhere(found, tr, so, gw, t, p)))
        out.append(rec)
    return out


def tally(encounters) -> dict:
    """Per rule: pass/fail/excused/na counts and the pass rate (pass / (pass + fail))."""
    out = {}
    for rule in ("rule8", "rule14", "rule15", "rule17"):
        c = {"pass": 0, "fail": 0, "excused": 0, "na": 0}
        for enc in encounters:
            for sc in enc["scores"][rule]:
                c[sc["outcome"]] += 1
        judged = c["pass"] + c["fail"]
        out[rule] = {**c, "pass_rate": round(c["pass"] / judged, 3) if judged else None}
    return out
