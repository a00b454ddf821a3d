"""Counting NaN and Inf in a decoded LCM message, whatever its type.

lcm-gen's Python classes (LCM 1.3) carry no field types, so the walk goes by value: a float is
one number, a list is walked element by element (a list of floats summed first: a finite sum
means no NaN or Inf in it, which keeps the ~7000 messages a second of the fast clock cheap), a
nested message through its ``__slots__``. Integers, booleans, strings and bytes cannot hold NaN.
"""

from __future__ import annotations

import math


def count_nonfinite(value) -> int:
    """The number of NaN or +-Inf floats in `value` (a decoded message, a list, a number)."""
    if isinstance(value, float):
        return 0 if math.isfinite(value) else 1
    if isinstance(value, (list, tuple)):
        if not value:
            return 0
        if isinstance(value[0], float):
            try:
                if math.isfinite(math.fsum(value)):
                    return 0
            except (OverflowError, ValueError):  # fsum raises on inf - inf, and on overflow
                pass
            return sum(1 for v in value if not math.isfinite(v))
        return sum(count_nonfinite(v) for v in value)
    if isinstance(value, (int, bool, str, bytes)):
        return 0
    slots = getattr(value, "__slots__", None)
    if slots is None:
        raise TypeError(f"count_nonfinite: cannot walk a {type(value).__name__}")
    return sum(count_nonfinite(getattr(value, s)) for s in slots)
