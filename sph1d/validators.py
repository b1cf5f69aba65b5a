"""attrs validators and converters shared by the components' parameter fields.

Each validator lets ``None`` through, so that it serves optional fields too;
a required field pairs it with a converter (``float``) that rejects ``None``.
The messages name the parameter and the value, which the registry turns into
a :class:`~sph1d.errors.ParameterError`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import attrs


def positive(instance: Any, attribute: attrs.Attribute, value: float | None) -> None:
    """The value is a positive finite number (or None)."""
    if value is not None and not (value > 0 and math.isfinite(value)):
        raise ValueError(f"{attribute.name} must be a positive finite number, got {value!r}")


def one_of(*allowed: str) -> Callable[[Any, attrs.Attribute, str], None]:
    """A validator: the value is one of the ``allowed`` names."""

    def check(instance: Any, attribute: attrs.Attribute, value: str) -> None:
        if value not in allowed:
            raise ValueError(
                f"{attribute.name} must be one of {', '.join(map(repr, allowed))}, got {value!r}"
            )

    return check


def finite(instance: Any, attribute: attrs.Attribute, value: float | None) -> None:
    """The value is a finite number (or None)."""
    if value is not None and not math.isfinite(value):
        raise ValueError(f"{attribute.name} must be a finite number, got {value!r}")


def optional_float(value: Any) -> float | None:
    """``float(value)``, keeping ``None`` (a parameter left to its default rule)."""
    return None if value is None else float(value)


#: the largest magnitude whose square a float holds with room for sums of a few of them
SQUARE_MAX = 1e150


def squarable(instance: Any, attribute: Any, value: float | None) -> None:
    """The value is finite and its square a float (``|value| <= 1e150``), or None.

    For a parameter the physics squares, such as a magnetic field (``B^2 / 2`` is a pressure).
    """
    if value is not None and not (math.isfinite(value) and abs(value) <= SQUARE_MAX):
        raise ValueError(
            f"{attribute.name} must be a finite number of magnitude at most {SQUARE_MAX:g} (the physics"
            f" squares it), got {value!r}"
        )
