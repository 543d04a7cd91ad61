"""Scenario loading: built-ins resolve, random starts are seeded and in open water, bad files explain."""

import numpy as np
import pytest

from oodsim.errors import UserError
from oodsim.world.scenario import builtin_scenarios, load_scenario

GOOD = """
[scenario]
name = "t"
world = "open"
duration = 100
[[entity]]
id = "A"
class = "CG"
x = 0.0
y = 0.0
heading = 0.0
speed = 10.0
"""


def write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def test_builtins_include_lake_and_all_imazu():
    names = builtin_scenarios()
    assert "lake" in names and "lake-parallel" in names
    assert [f"imazu-{i:02d}" for i in range(1, 23)] == [n for n in names if n.startswith("imazu-")]


def test_imazu_targets_are_all_on_collision_courses_with_own_ship():
    from oodsim.sensing.contacts import contacts

    for i in range(1, 23):
        sc = load_scenario(f"imazu-{i:02d}")
        own = sc.entities[0]
        assert own.behavior == "ood" and own.goal is not None and own.goal[1] > 0
        assert len(sc.entities) == 2 + (i > 4) + (i > 11)
        for e in sc.entities[1:]:
            assert e.behavior == "fixed"
            c = contacts([own.x, e.x], [own.y, e.y], [own.heading, e.heading], [own.speed, e.speed], max_range_yd=1e6)
            assert c.cpa_yd[0] < 5.0 and c.tcpa_s[0] > 0  # CPA 0 if nobody manoeuvres


def test_random_lake_starts_are_seeded_in_water_and_apart():
    a = load_scenario("lake", seed=7)
    b = load_scenario("lake", seed=7)
    c = load_scenario("lake", seed=8)
    pos = lambda s: [(e.x, e.y, e.heading) for e in s.entities]  # noqa: E731
    assert pos(a) == pos(b) and pos(a) != pos(c)
    xy = np.array([(e.x, e.y) for e in a.entities])
    assert a.chart.is_water(xy[:, 0], xy[:, 1]).all()
    d = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
    assert d[np.triu_indices(3, 1)].min() >= 2500


@pytest.mark.parametrize("edit,needle", [
    (lambda s: s.replace('class = "CG"', 'class = "XX"'), "entity #1 'A': field 'class'"),
    (lambda s: s.replace("speed = 10.0\n", ""), "field 'speed': expected a number (missing)"),
    (lambda s: s.replace("speed = 10.0", "speed = 99.0"), "field 'speed'"),
    (lambda s: s.replace('world = "open"', 'world = "moon"'), "[scenario]: field 'world'"),
    (lambda s: s.replace("heading = 0.0", "heading = 0.0\ncolour = 1"), "unknown field 'colour'"),
    (lambda s: s + "[[entity]]\nid = \"A\"\nclass = \"CV\"\nx = 1.0\ny = 1.0\nheading = 0.0\nspeed = 5.0\n", "used twice"),
    (lambda s: s.replace("[scenario]", "[scenario\n"), "not valid TOML"),
])
def test_bad_scenarios_name_file_entity_and_field(tmp_path, edit, needle):
    path = write(tmp_path, edit(GOOD))
    with pytest.raises(UserError) as err:
        load_scenario(path)
    assert path in str(err.value) and needle in str(err.value)


def test_ship_on_land_is_refused(tmp_path):
    text = GOOD.replace('world = "open"', 'world = "lake"\nchart = "roys_lake"').replace("x = 0.0", "x = -3500.0") \
        .replace("y = 0.0", "y = -2000.0")  # on the SW island
    with pytest.raises(UserError, match="on land"):
        load_scenario(write(tmp_path, text))


def test_unknown_scenario_name():
    with pytest.raises(UserError, match="unknown scenario 'nope'"):
        load_scenario("nope")
