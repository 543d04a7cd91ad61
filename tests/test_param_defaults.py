"""One definition of the OOD parameters' defaults: templates.clp's defglobals equal params.DEFAULT_PARAMS."""

import clips
import pytest

from oodsim.ood.engine import RULES_DIR, TEMPLATE_FILE
from oodsim.ood.params import DEFAULT_PARAMS, clips_global
from oodsim.units import KNOT_IN_YDS

# Globals of templates.clp that are not tunable parameters: salience levels, the clock, a unit.
NOT_PARAMETERS = {"assess", "shore-emergency", "collision", "shore", "shore-open", "hold", "zone", "resume",
                  "transit", "select", "air", "now", "kt-yds"}


@pytest.fixture(scope="module")
def template_globals():
    """Every defglobal of templates.clp as CLIPS itself reads it: name (no ?* *) -> value."""
    env = clips.Environment()
    env.load(str(RULES_DIR / TEMPLATE_FILE))
    return {g.name: g.value for g in env.globals()}


def test_every_parameter_has_its_default_in_templates_clp(template_globals):
    missing = [k for k in DEFAULT_PARAMS if clips_global(k) not in template_globals]
    assert missing == [], f"params.py parameters without a defglobal in templates.clp: {missing}"


def test_templates_clp_defaults_equal_default_params(template_globals):
    differ = {k: (v, template_globals[clips_global(k)]) for k, v in DEFAULT_PARAMS.items()
              if clips_global(k) in template_globals and template_globals[clips_global(k)] != v}
    assert differ == {}, f"params.py default vs templates.clp defglobal: {differ}"
    assert all(isinstance(template_globals[clips_global(k)], float) for k in DEFAULT_PARAMS)


def test_every_templates_clp_global_is_a_parameter_or_named_as_not_one(template_globals):
    params = {clips_global(k) for k in DEFAULT_PARAMS}
    unknown = sorted(set(template_globals) - params - NOT_PARAMETERS)
    assert unknown == [], f"templates.clp globals neither in DEFAULT_PARAMS nor NOT_PARAMETERS: {unknown}"
    assert NOT_PARAMETERS <= set(template_globals)


def test_the_knot_in_templates_clp_is_the_units_knot_to_its_five_decimals(template_globals):
    assert template_globals["kt-yds"] == pytest.approx(KNOT_IN_YDS, abs=1e-5)
