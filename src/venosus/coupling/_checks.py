"""Argument checks shared by the coupling components: one-line :class:`~venosus.errors.InputError`
messages that name the argument, the value given and what was expected."""

from __future__ import annotations

import math
import numbers
from typing import Any

from venosus.errors import InputError


def positive(name: str, value: Any, *, allow_zero: bool = False, unit: str = "") -> float:
    """``value`` as a float, or an :class:`InputError` unless it is finite and > 0 (>= 0 with ``allow_zero``)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} = {value!r}: expected a number{f' in {unit}' if unit else ''}") from None
    if not math.isfinite(v) or v < 0.0 or (v == 0.0 and not allow_zero):
        rel = ">= 0" if allow_zero else "> 0"
        raise InputError(f"{name} = {value!r}{f' {unit}' if unit else ''}: expected a finite number {rel}")
    return v


def count(name: str, value: Any, *, lo: int = 0) -> int:
    """``value`` as an int, or an :class:`InputError` unless it is an integer >= ``lo``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or int(value) < lo:
        raise InputError(f"{name} = {value!r}: expected an integer >= {lo}")
    return int(value)


def choice(name: str, value: Any, options: tuple[str, ...]) -> str:
    """``value`` if it is one of ``options``, else an :class:`InputError` listing them."""
    if value not in options:
        raise InputError(f"{name} = {value!r}: expected one of {', '.join(repr(o) for o in options)}")
    return value
