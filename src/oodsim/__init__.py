"""oodsim: autonomous naval surface agents with a CLIPS Officer of the Deck."""

__version__ = "0.1.0"
