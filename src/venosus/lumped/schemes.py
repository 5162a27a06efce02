"""Time-integration schemes shared by the lumped blocks, and the checks on a step's inputs.

Two one-step schemes are offered, named by string:

``"backward_euler"`` (aliases ``"be"``, ``"implicit_euler"``)
    First order; the scheme of the thesis (Appendix of chapter 8, Eqs. 8.23-8.24), chosen there to
    match the fluid solver's time discretisation.
``"trapezoidal"`` (aliases ``"cn"``, ``"crank_nicolson"``)
    Second order (Crank-Nicolson); not in the thesis, offered for second-order 1D/3D solvers.

Both are implicit, and for every block the pressure returned is affine in the new flow,
``p_new = a + b q_new``, so ``dp_dq = b`` is exact and no iteration is needed.
"""

from __future__ import annotations

import math

from venosus.errors import InputError

BACKWARD_EULER = "backward_euler"
TRAPEZOIDAL = "trapezoidal"

_ALIASES = {
    "backward_euler": BACKWARD_EULER, "be": BACKWARD_EULER, "implicit_euler": BACKWARD_EULER,
    "trapezoidal": TRAPEZOIDAL, "cn": TRAPEZOIDAL, "crank_nicolson": TRAPEZOIDAL,
}

#: names accepted for ``method``
METHODS = tuple(_ALIASES)


def scheme(method: str) -> str:
    """Return the canonical scheme name for ``method`` or raise :class:`InputError`."""
    try:
        return _ALIASES[str(method).lower()]
    except KeyError:
        raise InputError(f"unknown time-integration method {method!r} "
                         f"(expected one of {', '.join(METHODS)})") from None


def check_dt(dt: float) -> float:
    """Return ``dt`` as a float, raising :class:`InputError` unless it is finite and > 0."""
    dt = float(dt)
    if not math.isfinite(dt) or dt <= 0.0:
        raise InputError(f"time step dt = {dt!r} s: expected a finite value > 0")
    return dt


def check_value(name: str, value: float, *, lo: float | None = None, lo_open: bool = False,
                unit: str = "") -> float:
    """Return ``value`` as a float, raising :class:`InputError` if not finite or below ``lo``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} = {value!r}: expected a number{f' in {unit}' if unit else ''}") from None
    if not math.isfinite(v):
        raise InputError(f"{name} = {v!r}: expected a finite number{f' in {unit}' if unit else ''}")
    if lo is not None and (v <= lo if lo_open else v < lo):
        rel = ">" if lo_open else ">="
        raise InputError(f"{name} = {v!r}{f' {unit}' if unit else ''}: expected {rel} {lo}")
    return v
