"""The Officer of the Deck: a CLIPS expert system deciding each ship's orders (see docs/rules.md)."""

from .engine import OODEngine, Order, RuleProblem, check_rule_files
from .facts import BIG, SHORE_RAY_REL_BEARINGS
from .params import DEFAULT_PARAMS, DEFAULT_RESOLUTION

__all__ = ["BIG", "SHORE_RAY_REL_BEARINGS", "OODEngine", "Order", "RuleProblem",
           "check_rule_files", "DEFAULT_PARAMS", "DEFAULT_RESOLUTION"]
