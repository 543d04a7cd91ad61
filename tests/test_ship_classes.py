"""Ship classes: every number sourced, and every class inside the IMO MSC.137(76) criteria."""

import tomllib
from importlib import resources

import pytest

from oodsim.errors import UserError
from oodsim.shipclass import SHIP_CLASSES, _parse, load_class
from oodsim.trials import imo, manoeuvres


@pytest.mark.parametrize("name", SHIP_CLASSES)
def test_every_number_has_a_source(name):
    data = tomllib.loads(resources.files("oodsim.classes").joinpath(f"{name}.toml").read_text())
    for section in ("particulars", "manoeuvring", "propulsion"):
        for key, entry in data[section].items():
            assert isinstance(entry["value"], (int, float)), key
            assert len(entry["source"]) > 8, f"{name}.{key} has no real source"


def test_lengths_are_the_published_ones():
    assert load_class("CG").length_m == pytest.approx(173, abs=0.5)
    assert load_class("CV").length_m == pytest.approx(333, abs=0.5)
    assert load_class("AOR").length_m == pytest.approx(201, abs=0.5)


def test_bad_class_file_names_the_entry():
    with pytest.raises(UserError, match="X.toml: \\[particulars\\] length_m"):
        _parse("X.toml", "[particulars]\nlength_m = 5\n")
    with pytest.raises(UserError, match="unknown ship class"):
        load_class("DDG")


@pytest.fixture(scope="module", params=SHIP_CLASSES)
def cls(request):
    return load_class(request.param)


def test_imo_turning_ability(cls):
    r, _ = manoeuvres.turn(cls, imo.test_speed_kts(cls), cls.rudder_hard_over_deg, 5.0)
    assert r["advance_yd"] <= imo.ADVANCE_L * cls.length_yd
    assert r["tactical_diameter_yd"] <= imo.TACTICAL_DIAMETER_L * cls.length_yd
    assert r["transfer_yd"] < r["tactical_diameter_yd"] / 2 + 0.2 * cls.length_yd


def test_imo_zigzag_10_and_initial_turning(cls):
    v = imo.test_speed_kts(cls)
    r, _ = manoeuvres.zigzag(cls, v, 10.0, 5.0)
    lv = imo.l_over_v(cls, v)
    assert 0 < r["first_overshoot_deg"] <= imo.zigzag10_first_limit(lv)
    assert 0 < r["second_overshoot_deg"] <= imo.zigzag10_second_limit(lv)
    assert r["initial_turning_distance_L"] <= imo.INITIAL_TURNING_L


def test_imo_zigzag_20(cls):
    r, _ = manoeuvres.zigzag(cls, imo.test_speed_kts(cls), 20.0, 5.0)
    assert 0 < r["first_overshoot_deg"] <= imo.ZIGZAG20_FIRST_DEG


def test_imo_stopping(cls):
    r, _ = manoeuvres.stop(cls, imo.test_speed_kts(cls), 5.0)
    assert 0 < r["track_reach_yd"] <= imo.STOPPING_L * cls.length_yd
    assert r["time_to_stop_s"] > 30.0
