"""The risk-of-collision test is written four times; these properties hold the four equal.

collision.clp (colreg-contact-risk-flag / -clear), templates.clp (risk-at), ood/quiet.py (_near_risk with
no widening) and evaluate/colreg.py (find_encounters) must all call a contact at risk exactly when
range < act-range, CPA < cpa-risk and 0 < TCPA < tcpa-act.  Two differences are known and pinned:
risk-at has no range test (it judges predicted CPA/TCPA), and quiet's test counts TCPA = 0 as risk.
"""

from unittest import mock

import numpy as np
import pytest
from clips import Symbol
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from oodsim.evaluate import colreg
from oodsim.evaluate.tracks import PairGeometry, Tracks, pair_geometry
from oodsim.ood import OODEngine
from oodsim.ood.params import DEFAULT_PARAMS
from oodsim.ood.quiet import _near_risk

ACT, CPA, TCPA = DEFAULT_PARAMS["act_range"], DEFAULT_PARAMS["cpa_risk"], DEFAULT_PARAMS["tcpa_act"]


def _around(x):
    """x and its two floating-point neighbours: the limits where a < and a <= differ."""
    return [np.nextafter(x, -np.inf), x, np.nextafter(x, np.inf)]


def _numbers(lo, hi, limits):
    return st.one_of(st.floats(lo, hi, allow_nan=False, allow_subnormal=False),
                     st.sampled_from([v for x in limits for v in _around(x)]))


RANGES = _numbers(0.0, 2.0 * ACT, [ACT])
CPAS = _numbers(0.0, 3.0 * CPA, [CPA, 0.0])
TCPAS = _numbers(-2.0 * TCPA, 3.0 * TCPA, [0.0, TCPA])
SETTINGS = settings(max_examples=300, deadline=None)


def reference(rg, cpa, tcpa):
    """The rule as docs/rules.md states it."""
    return rg < ACT and cpa < CPA and 0.0 < tcpa < TCPA


class Clips:
    """The project's CLIPS rules (an `open`-world engine's environment) with one contact fact A -> B."""

    def __init__(self):
        self.env = OODEngine("open").env
        self.fact = self.env.find_template("contact").assert_fact(**{
            "own": Symbol("A"), "other": Symbol("B"), "range": 1.0e5, "true-bearing": 0.0, "rel-bearing": 0.0,
            "target-angle": 180.0, "cpa": 1.0e5, "tcpa": -1.0, "other-heading": 180.0, "other-speed": 10.0})

    def flag(self, rg, cpa, tcpa):
        """Rewrite the contact, run the rules: is there a risk fact for the pair?"""
        self.fact.modify_slots(range=float(rg), cpa=float(cpa), tcpa=float(tcpa))
        self.fact = next(f for f in self.env.facts() if f.template.name == "contact")
        self.env.run()
        return any(f.template.name == "risk" for f in self.env.facts())

    def risk_at(self, cpa, tcpa):
        return self.env.eval(f"(risk-at {float(cpa)!r} {float(tcpa)!r})") == Symbol("TRUE")


@pytest.fixture(scope="module")
def rules():
    return Clips()


def quiet(rg, cpa, tcpa):
    return bool(_near_risk(rg, cpa, tcpa, ACT, CPA, TCPA, 0.0, 0.0, 0.0))


def evaluator(g: PairGeometry):
    """evaluate/colreg.py's verdict on one sample of a pair: does an encounter start there?"""
    tr = Tracks(t=g.t, classes={"A": "CG", "B": "CG"}, x={"A": 0, "B": 0}, y={}, heading={}, speed={})
    with mock.patch.object(colreg, "pair_geometry", lambda *_: g):
        return bool(colreg.find_encounters(tr, {"A"}))


def one_sample(rg, cpa, tcpa):
    one = np.array([0.0])
    return PairGeometry("A", "B", one, one + rg, one + cpa, one + tcpa, one, one)


@SETTINGS
@given(RANGES, CPAS, TCPAS)
def test_the_four_agree_on_the_numbers_and_their_limits(rules, rg, cpa, tcpa):
    want = reference(rg, cpa, tcpa)
    assert rules.flag(rg, cpa, tcpa) == want
    assert evaluator(one_sample(rg, cpa, tcpa)) == want
    assert (rg < ACT and rules.risk_at(cpa, tcpa)) == want
    if tcpa != 0.0:
        assert quiet(rg, cpa, tcpa) == want


@SETTINGS
@given(RANGES, CPAS)
def test_known_differences_risk_at_ignores_range_and_quiet_counts_tcpa_zero(rules, rg, cpa):
    assert rules.risk_at(cpa, 0.5 * TCPA) == (cpa < CPA)  # whatever the range
    assert quiet(rg, cpa, 0.0) == (rg < ACT and cpa < CPA)  # quiet: 0 <= TCPA
    assert not rules.flag(rg, cpa, 0.0) and not evaluator(one_sample(rg, cpa, 0.0))


COORD = st.floats(-15000.0, 15000.0, allow_nan=False)
HEADING = st.floats(0.0, 359.9, allow_nan=False)
SPEED = st.floats(0.0, 30.0, allow_nan=False)


@SETTINGS
@given(COORD, COORD, HEADING, SPEED, COORD, COORD, HEADING, SPEED)
def test_the_four_agree_on_ship_geometries(rules, xa, ya, ha, sa, xb, yb, hb, sb):
    tr = Tracks(t=np.array([0.0]), classes={"A": "CG", "B": "CV"}, x={"A": np.array([xa]), "B": np.array([xb])},
                y={"A": np.array([ya]), "B": np.array([yb])}, heading={"A": np.array([ha]), "B": np.array([hb])},
                speed={"A": np.array([sa]), "B": np.array([sb])})
    g = pair_geometry(tr, "A", "B")
    rg, cpa, tcpa = float(g.range_yd[0]), float(g.cpa_yd[0]), float(g.tcpa_s[0])
    assume(np.isfinite(tcpa))  # no relative motion: no TCPA to write into a contact fact
    want = bool(colreg.find_encounters(tr, {"A"}))
    assert want == reference(rg, cpa, tcpa)
    assert rules.flag(rg, cpa, tcpa) == want
    assert (rg < ACT and rules.risk_at(cpa, tcpa)) == want
    assert quiet(rg, cpa, tcpa) == want or tcpa == 0.0
