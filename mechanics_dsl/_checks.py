"""Argument checks the API's modules share: a clear ValueError naming the argument."""
from __future__ import annotations

import math


def positive_number(value, what: str) -> float:
    """`value` as a float > 0 and finite, or a ValueError saying what `what` must be."""
    if isinstance(value, bool):
        raise ValueError(f"{what} must be a number, got {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a number, got {value!r}") from None
    if not (number > 0 and math.isfinite(number)):
        raise ValueError(f"{what} must be positive and finite, got {value!r}")
    return number
