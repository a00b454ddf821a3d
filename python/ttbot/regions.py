"""The robot's regions of its virtual hitting plane, by y [m] of the hitting point: the borders
of ``strike.regions`` (C++ ``decision::RegionConfig``, defaults forehand y < -0.25, backhand
y > 0.25, middle between). Indices follow ``opponent_stroke_t.REGION_*``."""

from __future__ import annotations

from functools import lru_cache
from typing import Tuple

import numpy as np

REGIONS = ("forehand", "middle", "backhand")


@lru_cache(maxsize=1)
def default_borders() -> Tuple[float, float]:
    """(forehand_below_y, backhand_above_y) of the built-in config."""
    from ttbot import _core

    r = _core.default_config()["strike"]["regions"]
    return float(r["forehand_below_y"]), float(r["backhand_above_y"])


def region_of(y, borders: Tuple[float, float] = None) -> np.ndarray:
    """0 forehand, 1 middle, 2 backhand for hitting points at y (RegionConfig::RegionOf)."""
    lo, hi = borders or default_borders()
    y = np.asarray(y)
    return np.where(y < lo, 0, np.where(y > hi, 2, 1))
