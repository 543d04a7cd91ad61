"""The avoidance core (ood/colav.py): the predictive evaluation of course offsets and speeds, the chart's
distance grid, and the plan's why.  Properties, not the numbers one set of weights gives: the weights
are tuned."""

import numpy as np
import pytest

from oodsim.ood import OODEngine
from oodsim.ood.colav import OFFSETS_DEG, ROLE_CODES, SPEED_FACTORS, Choice, Planner, Weights, distance_grid, \
    evaluate, why_plan
from oodsim.ood.params import DEFAULT_PARAMS
from oodsim.units import KNOT_IN_YDS
from oodsim.world.chart import load_chart
from test_ood_support import contacts, ships

NF = SPEED_FACTORS.shape[0]
NO_GRID = (np.zeros((0, 0)), 0.0, 0.0, 1.0)


@pytest.fixture(scope="module")
def planner():
    return Planner(dict(DEFAULT_PARAMS))


def own(x=0.0, y=0.0, heading=0.0, speed=15.0, td=1000.0, tau=60.0, length=180.0):
    gnct = max(DEFAULT_PARAMS["gnct_min"], DEFAULT_PARAMS["gnct_factor"] * td)
    return np.array([x, y, heading, speed, 0.0, td, tau, length, 1.5 * gnct, 0.4 * gnct])


def contact_arrays(*cs):
    """(x, y, heading, speed kt, role) per contact -> evaluate's contact arrays."""
    cx = np.array([c[0] for c in cs], float)
    cy = np.array([c[1] for c in cs], float)
    v = np.array([c[3] for c in cs], float) * KNOT_IN_YDS
    h = np.radians([c[2] for c in cs])
    return cx, cy, v * np.sin(h), v * np.cos(h), np.full(len(cs), 180.0), \
        np.array([ROLE_CODES[c[4]] for c in cs], dtype=np.int64)


def costs(planner, ownv, cs, last=(0.0, -1.0), grid=NO_GRID, w=None, heading=None, speed=None):
    """evaluate's (cost, near, who, shore), each as an (offset, factor) table."""
    out = evaluate(ownv, float(ownv[2] if heading is None else heading), float(ownv[3] if speed is None else speed),
                   *contact_arrays(*cs), OFFSETS_DEG, SPEED_FACTORS, float(last[0]), float(last[1]),
                   *grid, planner._w if w is None else w, False)
    return [a.reshape(OFFSETS_DEG.shape[0], NF) for a in out]


def best(cost):
    k = int(np.argmin(cost))
    return float(OFFSETS_DEG[k // NF]), float(SPEED_FACTORS[k % NF])


def test_head_on_the_best_candidate_is_a_starboard_alteration_of_at_least_30(planner):
    cost, near, _, _ = costs(planner, own(), [(0.0, 8000.0, 180.0, 15.0, "head-on")])
    off, fac = best(cost)
    assert off >= 30.0, (off, fac)
    hold = cost[OFFSETS_DEG.tolist().index(0.0), 0]
    assert hold > cost.min() + 1.0  # holding course and speed into her is far worse
    assert near.ravel()[int(np.argmin(cost))] > near[OFFSETS_DEG.tolist().index(0.0), 0] + 500.0


def test_give_way_to_a_crossing_from_starboard_passes_astern_at_a_safe_distance(planner):
    # B bears 045 at 8,485 yd heading 270, on a collision course (as test_ood_collision's crossing)
    b = (6000.0, 6000.0, 270.0, 15.0, "give-way")
    cost, near, _, _ = costs(planner, own(), [b])
    off, fac = best(cost)
    k = int(np.argmin(cost))
    assert off > 0.0  # to starboard
    assert near.ravel()[k] >= 0.5 * planner.weights.safe_yd
    # astern of her: own ship on the chosen course reaches B's track (y = 6,000) after B has passed
    # the crossing point, i.e. B is west of it then
    course = np.radians(off)
    t_cross = 6000.0 / (15.0 * fac * KNOT_IN_YDS * np.cos(course)) if np.cos(course) > 0.05 else np.inf
    if np.isfinite(t_cross):
        x_cross = 15.0 * fac * KNOT_IN_YDS * np.sin(course) * t_cross
        x_b = 6000.0 - 15.0 * KNOT_IN_YDS * t_cross
        assert x_cross > x_b, (off, fac, x_cross, x_b)


@pytest.mark.parametrize("rel, heading", [(20.0, 250.0), (45.0, 270.0), (70.0, 290.0), (90.0, 300.0)])
def test_a_give_way_vessel_is_never_given_a_port_alteration_while_a_starboard_one_exists(planner, rel, heading):
    r = 6000.0
    tb = np.radians(rel)
    cost, _, _, _ = costs(planner, own(), [(r * np.sin(tb), r * np.cos(tb), heading, 15.0, "give-way")])
    off, _ = best(cost)
    assert off >= 0.0
    port = cost[OFFSETS_DEG < 0.0]
    stbd = cost[OFFSETS_DEG > 0.0]
    assert port.min() > stbd.min()


def test_the_stand_on_role_forbids_port_only_for_a_vessel_on_her_port_side(planner):
    # a crossing stand-on contact on the port side (forward of the beam or abaft it) keeps the
    # port-alteration penalty (Rule 17 c); on the starboard side, or overtaking, the planner weighs
    # her as close quarters (either side)
    from oodsim.ood.colav import _role_for
    for rel in (300.0, 200.0):
        assert _role_for(ROLE_CODES["stand-on"], rel, "crossing") == ROLE_CODES["stand-on"]
    assert _role_for(ROLE_CODES["stand-on"], 60.0, "crossing") == ROLE_CODES["close-quarters"]
    assert _role_for(ROLE_CODES["stand-on"], 300.0, "overtaking") == ROLE_CODES["close-quarters"]
    cost, _, _, _ = costs(planner, own(), [(-5000.0, 5000.0, 90.0, 15.0, "stand-on")])
    off, _ = best(cost)
    assert off >= 0.0  # never to port for a vessel on her port side


def test_a_stand_on_vessel_that_must_hold_is_planned_to_keep_her_present_course_and_speed(planner):
    # she steers 60° off the nominal course at full speed (another encounter's plan); the hold
    # contact is no risk on any candidate, so the hold term speaks: keeping what she steers is
    # cheapest, though a smaller offset costs less manoeuvre, and each step back costs more
    ownv = np.append(own(), [60.0, 1.0])
    hold = [(-30000.0, 30000.0, 90.0, 15.0, "hold")]
    cost, _, _, _ = costs(planner, ownv, hold)
    assert best(cost) == (60.0, 1.0)
    i = OFFSETS_DEG.tolist().index
    assert cost[i(60.0), 0] < cost[i(45.0), 0] < cost[i(30.0), 0]
    assert cost[i(60.0), 0] < cost[i(60.0), 1] < cost[i(60.0), 2]  # nor slow down
    slowed = np.append(own(), [60.0, 0.5])  # slowed for another encounter: the way back up costs no hold
    w = planner._w.copy()
    w[14] = 0.0
    assert costs(planner, slowed, hold)[0][i(60.0), 0] == pytest.approx(costs(planner, slowed, hold, w=w)[0][i(60.0), 0])
    assert best(costs(planner, ownv, hold, w=w)[0])[0] < 60.0  # without the hold term the cheaper manoeuvre wins


def test_rule8b_a_course_change_short_of_alter_from_the_present_order_pays_the_small_step(planner):
    # a give-way contact: with the small-step weight at 0 and at its value, only candidates 1-30°
    # from the course she is ordered now at her present speed differ, by exactly that weight
    ownv = np.append(own(), [15.0, 1.0])
    b = [(6000.0, 6000.0, 270.0, 15.0, "give-way")]
    w0 = planner._w.copy()
    w0[13] = 0.0
    with_step, _, _, _ = costs(planner, ownv, b)
    without, _, _, _ = costs(planner, ownv, b, w=w0)
    step = np.abs((OFFSETS_DEG - 15.0 + 180.0) % 360.0 - 180.0)
    small = (step > 1.0) & (step < DEFAULT_PARAMS["alter"])
    diff = with_step - without
    assert np.allclose(diff[small, 0], planner.weights.small_step)
    assert np.allclose(diff[~small, 0], 0.0) and np.allclose(diff[:, 1:], 0.0)


def test_getting_under_way_from_a_stop_is_itself_a_readily_apparent_alteration(planner):
    # the base course at full speed pays the Rule 8 b term for a give-way contact while she steams at
    # full speed (nothing apparent changes), not when she lies stopped (the speed change is apparent)
    b = [(30000.0, 30000.0, 270.0, 10.0)]  # far off: no proximity on any candidate
    i0 = OFFSETS_DEG.tolist().index(0.0)
    for cur_fac, extra in ((1.0, planner.weights.colreg), (0.0, 0.0)):
        ownv = np.append(own(), [0.0, cur_fac])
        give, _, _, _ = costs(planner, ownv, [b[0] + ("give-way",)])
        mon, _, _, _ = costs(planner, ownv, [b[0] + ("monitor",)])
        assert give[i0, 0] - mon[i0, 0] == pytest.approx(extra), cur_fac


def test_a_give_way_vessel_pays_for_crossing_ahead_even_when_she_would_pass_far_off(planner):
    # B crosses from starboard, 8,000 yd east and 3,000 yd north, heading west at 10 kt: 30° to
    # starboard crosses her course line ahead of her yet passes over 2,400 yd off
    b = (8000.0, 3000.0, 270.0, 10.0)
    give, near, _, _ = costs(planner, own(), [b + ("give-way",)])
    mon, _, _, _ = costs(planner, own(), [b + ("monitor",)])
    i30 = OFFSETS_DEG.tolist().index(30.0)
    assert near[i30, 0] > 2.0 * planner.weights.safe_yd
    assert give[i30, 0] - mon[i30, 0] == pytest.approx(planner.weights.ahead)


def test_no_contact_no_chart_holds_course_and_speed(planner):
    cost, _, who, _ = costs(planner, own(), [(30000.0, 30000.0, 0.0, 10.0, "monitor")])
    assert best(cost) == (0.0, 1.0)


def test_hysteresis_the_last_choice_is_kept_when_costs_are_equal(planner):
    # a stationary contact dead ahead, weighed only for proximity (monitor), no port factor: the
    # picture is symmetric, the turn 45 to port costs what 45 to starboard does
    w = planner._w.copy()
    w[9] = 1.0  # port_factor
    ahead = [(0.0, 3000.0, 0.0, 0.0, "monitor")]
    cost0, _, _, _ = costs(planner, own(), ahead, w=w)
    i45, im45 = OFFSETS_DEG.tolist().index(45.0), OFFSETS_DEG.tolist().index(-45.0)
    assert cost0[i45, 0] == pytest.approx(cost0[im45, 0], rel=1e-9)
    for last in (45.0, -45.0):
        cost, _, _, _ = costs(planner, own(), ahead, last=(last, 1.0), w=w)
        assert cost[OFFSETS_DEG.tolist().index(last), 0] == pytest.approx(cost0[OFFSETS_DEG.tolist().index(last), 0])
        assert (cost >= cost0 - 1e-9).all()  # changing from the last choice only ever costs
        if best(cost0)[0] in (45.0, -45.0):
            assert best(cost) == (last, 1.0)
    # whatever the best is, last = best keeps it
    b = best(cost0)
    assert best(costs(planner, own(), ahead, last=b, w=w)[0]) == b


def test_distance_grid_is_zero_on_land_and_grows_away_from_the_shore():
    chart = load_chart("roys_lake")
    grid, x0, y0, cell = distance_grid(chart)
    assert distance_grid(chart)[0] is grid  # built once per chart
    rng = np.random.default_rng(7)
    xmin, ymin, xmax, ymax = chart.bounds
    i = rng.integers(2, grid.shape[0] - 2, 400)
    j = rng.integers(2, grid.shape[1] - 2, 400)
    x, y = x0 + (i + 0.5) * cell, y0 + (j + 0.5) * cell
    water = np.asarray(chart.is_water(x, y), dtype=bool)
    assert water.any() and (~water).any()
    assert (grid[i[~water], j[~water]] == 0.0).all()
    assert (grid[i[water], j[water]] > 0.0).all()
    # growing away from the shore: a water cell is at least as far from land as each neighbour less a cell
    for a, b in zip(i[water], j[water]):
        nb = grid[a - 1:a + 2, b - 1:b + 2]
        assert (np.abs(nb - grid[a, b]) <= 1.5 * cell + 1e-6).all()
    # the grid's distance is a true distance to land: no land within it (checked on a ring)
    k = int(np.argmax(grid[i, j] * water))
    cx, cy, d = x[k], y[k], grid[i[k], j[k]]
    ang = np.linspace(0.0, 2 * np.pi, 72, endpoint=False)
    inside = np.asarray(chart.is_water(cx + 0.9 * (d - cell) * np.sin(ang), cy + 0.9 * (d - cell) * np.cos(ang)), bool)
    assert inside.all()


def test_with_the_chart_a_candidate_leading_onto_land_costs_more_than_one_into_open_water():
    # the oiler of lake-aor-swing-island-se: a water point 300-600 yd off the shore, heading along
    # it with the land on her starboard beam; a turn toward the land costs more than the same turn away
    chart = load_chart("roys_lake")
    grid, x0, y0, cell = distance_grid(chart)
    p = Planner(dict(DEFAULT_PARAMS), chart)
    ii, jj = np.nonzero((grid > 300.0) & (grid < 600.0))
    k = len(ii) // 3
    a, b = ii[k], jj[k]
    x, y = x0 + (a + 0.5) * cell, y0 + (b + 0.5) * cell
    gx = grid[min(a + 1, grid.shape[0] - 1), b] - grid[max(a - 1, 0), b]
    gy = grid[a, min(b + 1, grid.shape[1] - 1)] - grid[a, max(b - 1, 0)]
    to_land = np.degrees(np.arctan2(-gx, -gy)) % 360.0  # down the distance gradient
    heading = (to_land - 90.0) % 360.0  # land on her starboard beam
    ownv = own(x, y, heading, 12.0, td=820.0, tau=234.0, length=180.0)
    cost, _, _, shore = costs(p, ownv, [(x + 30000.0, y + 30000.0, 0.0, 0.0, "monitor")], grid=(grid, x0, y0, cell))
    for off in (60.0, 90.0):
        i_land, i_open = OFFSETS_DEG.tolist().index(off), OFFSETS_DEG.tolist().index(-off)
        assert cost[i_land, 0] > cost[i_open, 0] + 1.0, off
        assert shore[i_land, 0] <= shore[i_open, 0]  # the nearest shore on her path: no farther
    off, fac = best(cost)
    assert off <= 0.0 or fac < 1.0  # not the full-speed turn toward the land


def test_the_plan_through_the_engine_names_the_contact_and_situation_and_what_it_beat():
    eng = OODEngine("open")
    s = ships(["A", "B"], [0, 0], [-5000, 5000], [0, 180], [15, 15])
    o = {x.ship: x for x in eng.decide(0.0, s, contacts(s))}
    for ship, other in (("A", "B"), ("B", "A")):
        why = o[ship].why
        assert why.startswith(f"meeting: {other} (head-on) → plan: ")
        assert "to starboard" in why.split("→ plan: ")[1].split(",")[0]
        assert "beat holding course and speed" in why and "the best the other way" in why
    assert eng.planner.calls >= 2


def test_why_plan_puts_the_nearest_encounter_first():
    c = Choice(course=45.0, speed=7.5, offset=45.0, factor=0.5, cost=0.3, near_yd=1520.0, near_who="C",
               shore_yd=1.0e12, keep_cost=9.0, keep_near_yd=12.0, other_side="")
    w = why_plan(c, {"B": "give-way", "C": "head-on"}, {"B": "crossing", "C": "meeting"})
    assert w.startswith("meeting: C (head-on); crossing: B (give-way) → plan: 45° to starboard, half speed")
    assert "steer 045 at 7.5 kt" in w and "passes C 1,520 yd" in w and "shore" not in w


def test_weights_default_to_a_horizon_that_covers_the_risk_window():
    assert Weights().horizon_s >= DEFAULT_PARAMS["tcpa_act"]


def test_a_stop_puts_a_passing_off_it_does_not_remove_it(planner):
    # Own ship stopped (0.5 kt) with a stopped ship 850 yd off her starboard bow, nothing moving:
    # waiting changes nothing, so every stop candidate costs more than the best way under way
    # (the deadlock of lake-giveway-stopping-aor, where three ships lay stopped for the rest of the run).
    still = [(300.0, 800.0, 200.0, 0.0, "monitor")]
    cost, _, _, _ = costs(planner, own(speed=0.5), still, speed=12.0)
    stop = cost[:, NF - 1]
    under_way = cost[:, :NF - 1]
    assert stop.min() > under_way.min()
    # A ship crossing close ahead at 15 kt: by the horizon she is long past, so a stop there costs
    # its speed term and little more, while the same stop with her lying still costs far more.
    crossing = [(-3000.0, 1200.0, 90.0, 15.0, "monitor")]
    cost_x, _, _, _ = costs(planner, own(speed=0.5), crossing, speed=12.0)
    assert cost_x[:, NF - 1].min() < stop.min()
    assert cost_x[OFFSETS_DEG.tolist().index(0.0), NF - 1] < 1.5 * planner.weights.speed


def test_a_stop_that_has_lasted_its_budget_costs_what_going_now_does(planner):
    # B crosses close ahead and will be long past by the horizon: a fresh stop waits for that and is
    # cheap; the same stop planned again after the budget is spent must get under way now, so it
    # costs no less than the best way under way (planning again does not start the wait again)
    crossing = [(-3000.0, 1200.0, 90.0, 15.0, "give-way")]
    fresh = np.append(own(speed=0.5), [0.0, 0.0, planner.weights.stop_budget_s])
    spent = np.append(own(speed=0.5), [0.0, 0.0, 0.0])
    c_fresh, _, _, _ = costs(planner, fresh, crossing, speed=12.0)
    c_spent, _, _, _ = costs(planner, spent, crossing, speed=12.0)
    assert c_fresh[:, NF - 1].min() < c_spent[:, NF - 1].min()
    assert np.allclose(c_fresh[:, :NF - 1], c_spent[:, :NF - 1])  # only the stop's wait differs
    assert c_spent[:, NF - 1].min() >= c_spent[:, 0].min() - 1e-9


def test_the_planner_counts_a_stop_from_its_first_order():
    p = Planner(dict(DEFAULT_PARAMS))
    p.see(None, None, 100.0)
    assert p._stopped_for("A", 0.0) == 0.0
    p.see(None, None, 400.0)
    assert p._stopped_for("A", 0.0) == 300.0
    assert p._stopped_for("A", 12.0) == 0.0  # under way again: the next stop starts afresh
    p.see(None, None, 500.0)
    assert p._stopped_for("A", 0.0) == 0.0


def test_the_course_she_is_ordered_is_a_candidate_when_the_set_does_not_hold_it():
    # a shore turn took her to 131 deg off the base course: the planner may also keep it
    from oodsim.ood.colav import _with_current
    assert _with_current(OFFSETS_DEG, 131.0)[-1] == 131.0 and len(_with_current(OFFSETS_DEG, 131.0)) == len(OFFSETS_DEG) + 1
    assert len(_with_current(OFFSETS_DEG, 50.0)) == len(OFFSETS_DEG)  # 45 is within 7.5 deg: the set holds it


def test_a_contact_dropped_as_out_of_reach_never_comes_within_twice_d_safe_of_any_path(planner):
    # 300 random contacts around a ship at 15 kt: each one _in_reach drops is, on every candidate's
    # predicted path (the stop's wait and getting under way after it too), farther than 2 d_safe at
    # every step; and some are dropped, some kept
    from oodsim.ood.colav_predict import _in_reach, _predict
    rng = np.random.default_rng(5)
    w = planner._w
    ownv = np.append(own(), [0.0, 1.0, planner.weights.stop_budget_s])
    horizon, dt, d_safe = w[0], w[1], w[2]
    steps = int(horizon / dt)
    dropped = 0
    for _ in range(300):
        r, b, h, v = rng.uniform(2000, 40000), rng.uniform(0, 2 * np.pi), rng.uniform(0, 360), rng.uniform(0, 30)
        cx, cy, cvx, cvy, clen, crole = contact_arrays((r * np.sin(b), r * np.cos(b), h, v, "monitor"))
        if len(_in_reach(ownv, 15.0, cx, cy, cvx, cvy, crole, 2 * steps, dt, 2.0 * d_safe + 1.0)):
            continue
        dropped += 1
        scratch = [np.empty(1), np.empty(1), np.empty(1, dtype=np.bool_), np.empty(1, dtype=np.bool_), np.empty(1)]
        for off in OFFSETS_DEG:
            for fac in SPEED_FACTORS:
                _predict(*ownv[:5], float(off), 15.0 * fac, 0.0, 2 * steps, dt, *ownv[5:10], w[3], d_safe, w[6],
                         w[7], cx, cy, cvx, cvy, clen, *NO_GRID, *scratch)
                assert scratch[1][0] > 2.0 * d_safe, (r, b, h, v, off, fac)
    assert 30 < dropped < 270


def test_pruning_predicts_fewer_candidates_and_chooses_what_predicting_all_of_them_does(planner):
    # 200 random scenes (1-4 contacts of random roles, her present order and last choice random, the
    # lake's chart): the pruned evaluation picks the same candidate, costs it and the nominal course and
    # speed the same, has the same best on each side (the why quotes it), and gives every candidate it
    # did not predict a cost no more than its real one and above its side's best
    rng = np.random.default_rng(11)
    grid = distance_grid(load_chart("roys_lake"))
    water = np.argwhere(grid[0] > 400.0)
    roles = list(ROLE_CODES)
    predicted = total = 0
    for _ in range(200):
        a, b = water[rng.integers(len(water))]
        x, y = grid[1] + (a + 0.5) * grid[3], grid[2] + (b + 0.5) * grid[3]
        ownv = np.append(own(x, y, rng.uniform(0, 360), rng.uniform(0, 20)),
                         [rng.choice(OFFSETS_DEG), rng.choice(SPEED_FACTORS), rng.uniform(0, 600)])
        cs = [(x + rng.uniform(-8000, 8000), y + rng.uniform(-8000, 8000), rng.uniform(0, 360), rng.uniform(0, 25),
               roles[rng.integers(len(roles))]) for _ in range(rng.integers(1, 5))]
        args = (ownv, float(ownv[2]), 15.0, *contact_arrays(*cs), OFFSETS_DEG, SPEED_FACTORS,
                float(rng.choice(OFFSETS_DEG)), float(rng.choice([-1.0, 1.0, 0.5, 0.0])), *grid, planner._w)
        full, part = evaluate(*args, False), evaluate(*args, True)
        cf, cp = full[0], part[0]
        assert np.argmin(cp) == np.argmin(cf)
        cand = np.repeat(OFFSETS_DEG, NF)
        for side in (cand < 0.0, cand == 0.0, cand > 0.0):
            j = int(np.argmin(np.where(side, cf, np.inf)))
            assert int(np.argmin(np.where(side, cp, np.inf))) == j
            assert [a[j] for a in part] == [a[j] for a in full]
            out = side & np.isnan(part[1])
            assert np.all(cp[out] <= cf[out]) and np.all(cp[out] > cf[j])
        keep = OFFSETS_DEG.tolist().index(0.0) * NF
        assert [a[keep] for a in part] == [a[keep] for a in full]
        predicted += int(np.isfinite(part[1]).sum())
        total += cp.shape[0]
    assert predicted < 0.7 * total


def test_a_give_way_contact_far_off_still_pays_for_crossing_her_course_ahead(planner):
    # Rule 15's crossing-ahead term has no range: a give-way contact is never dropped as out of reach
    # (she is 20,900 yd off, crossing own ship's bow line 6,000 yd ahead: holding on crosses ahead of her)
    far_gw = [(20000.0, 6000.0, 270.0, 3.0, "give-way")]
    no_ahead = planner._w.copy()
    no_ahead[5] = 0.0
    gw, _, _, _ = costs(planner, own(), far_gw)
    base, _, _, _ = costs(planner, own(), far_gw, w=no_ahead)
    keep = OFFSETS_DEG.tolist().index(0.0)
    assert gw[keep, 0] == pytest.approx(base[keep, 0] + planner.weights.ahead)


def test_a_course_that_only_carries_the_encounter_along_pays_for_resuming_into_her(planner):
    # Imazu 04 when own ship must act (Rule 17 a ii): B on her port bow, 2,740 yd, heading 045 at
    # her speed and holding on.  Steering 045 keeps B abeam for the whole horizon (no proximity) but
    # turning back onto 000 then meets her: that candidate pays what meeting her costs, and the plan
    # turns further, to pass astern of her
    from oodsim.ood.colav_predict import _resume_cost
    b = [(-2529.0, 1049.0, 45.0, 15.0, "stand-on")]
    cost, near, _, _ = costs(planner, own(), b)
    i = OFFSETS_DEG.tolist().index
    assert near[i(45.0), 0] > planner.weights.safe_yd  # beside her, clear, all horizon long
    off, fac = best(cost)
    assert off > 45.0 and fac == 1.0
    assert cost[i(45.0), 0] > cost[i(off), 0] + 1.0
    v = 15.0 * KNOT_IN_YDS * np.sin(np.radians(45.0))
    one = [np.array([a]) for a in (-2216.0, 918.0, v, v, 180.0)]  # where 045 leaves her: beside B (at t = 0)
    w = planner._w
    assert _resume_cost(0.0, 0.0, 0.0, 0.0, 15.0, *one, 180.0, w[0], w[2], w[3]) > 1.0
    ahead = [np.array([a]) for a in (0.0, 6000.0, 0.0, 15.0 * KNOT_IN_YDS, 180.0)]  # B ahead, as fast
    assert _resume_cost(0.0, 0.0, 0.0, 0.0, 15.0, *ahead, 180.0, w[0], w[2], w[3]) == 0.0


def test_a_stand_on_vessel_that_must_hold_turns_for_another_encounter_not_to_port_for_her(planner):
    # she must hold for A (crossing from her port side) and turns for another encounter: a port turn
    # costs the Rule 17 c penalty on top of the hold term, a starboard one only the hold term
    from oodsim.ood.colav import HOLD_NO_PORT, _role_for
    assert _role_for(ROLE_CODES["hold"], 290.0, "crossing") == HOLD_NO_PORT
    assert _role_for(ROLE_CODES["hold"], 290.0, "overtaking") == ROLE_CODES["hold"]
    assert _role_for(ROLE_CODES["hold"], 45.0, "crossing") == ROLE_CODES["hold"]
    a = contact_arrays((-30000.0, 30000.0, 90.0, 15.0, "hold"))  # far: only the role speaks
    out = {}
    for code in (ROLE_CODES["hold"], HOLD_NO_PORT):
        c = evaluate(own(), 0.0, 15.0, *a[:5], np.array([code], dtype=np.int64), OFFSETS_DEG, SPEED_FACTORS, 0.0,
                     -1.0, *NO_GRID, planner._w, False)[0]
        out[code] = c.reshape(OFFSETS_DEG.shape[0], NF)
    diff = out[HOLD_NO_PORT] - out[ROLE_CODES["hold"]]
    port = OFFSETS_DEG < -2.0
    assert np.allclose(diff[port], planner.weights.colreg) and np.allclose(diff[~port], 0.0)
