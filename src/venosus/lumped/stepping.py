"""One implicit time step of any lumped block, separated from the block's parameters.

A block (``Resistance``, ``Windkessel3``, ``UVCompartment``) is a frozen dataclass of parameters; a
state (``ResistanceState`` ...) holds the values at time level n. For a flow ``q_new`` at level n+1
:func:`step` returns the pressure at n+1 and the new state (Eq. 8.17: ``P = O(q)``, flow in, pressure
out). Because every scheme here is affine in the flow, :func:`dp_dq` is the exact derivative the
implicit 1D/3D coupling needs, and :func:`linearise` gives both coefficients of ``p = a + b q``.

Per-step forcing is passed as a value, never baked into the block: ``p_out_new`` (reservoir pressure
at level n+1, e.g. the IVC pulsation ``P0W(t) = P0 + PA PW(t)`` of Eq. 8.22) for the resistance and
the Windkessel, ``q0_new`` (placental inflow) for the UV compartment. ``None`` means the block's own
parameter value.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from venosus.errors import InputError
from venosus.lumped.schemes import BACKWARD_EULER, check_dt, scheme


class StepResult(NamedTuple):
    """Pressure at level n+1 (Pa) and the state at level n+1; unpacks as ``p, state``."""

    p: float
    state: Any


def _forcing(params, p_out_new, q0_new):
    name = getattr(params, "forcing_name", None)
    if name is None:
        raise InputError(f"{type(params).__name__} is not a lumped block")
    if name == "p_out":
        if q0_new is not None:
            raise InputError(f"{type(params).__name__} takes p_out_new, not q0_new")
        return p_out_new
    if p_out_new is not None:
        raise InputError(f"{type(params).__name__} takes q0_new, not p_out_new")
    return q0_new


def linearise(params, state, dt: float, p_out_new: float | None = None, *, q0_new: float | None = None,
              method: str = BACKWARD_EULER) -> tuple[float, float]:
    """``(a, b)`` such that the step gives ``p_new = a + b q_new`` exactly (``b = dp_dq``)."""
    dt = check_dt(dt)
    a, b = params.affine(state, dt, _forcing(params, p_out_new, q0_new), scheme(method))
    return float(a), float(b)


def dp_dq(params, state, dt: float, *, method: str = BACKWARD_EULER) -> float:
    """Derivative of the pressure returned by :func:`step` w.r.t. ``q_new`` (Pa s/m^3).

    Independent of the flow and of the forcing; ``params`` are those of level n+1 (e.g. with the new
    ``R1 = Zc*``)."""
    return linearise(params, state, dt, method=method)[1]


def step(params, state, q_new: float, dt: float, p_out_new: float | None = None, *,
         q0_new: float | None = None, method: str = BACKWARD_EULER) -> StepResult:
    """Advance ``state`` by ``dt`` with flow ``q_new`` at the new level; return ``(p_new, state_new)``.

    ``method`` is ``"backward_euler"`` (thesis, Eqs. 8.23-8.24) or ``"trapezoidal"``; see
    :mod:`venosus.lumped.schemes`. The input state is not modified (states are frozen).
    """
    q_new = float(q_new)
    if not np.isfinite(q_new):
        raise InputError(f"flow q_new = {q_new!r} m^3/s: expected a finite value")
    forcing = _forcing(params, p_out_new, q0_new)
    a, b = linearise(params, state, dt, p_out_new, q0_new=q0_new, method=method)
    p_new = a + b * q_new
    return StepResult(p_new, params.advance(state, q_new, p_new, forcing))


class Simulation(NamedTuple):
    """Pressures at levels 1..N (Pa) and the state at level N."""

    p: np.ndarray
    state: Any


def simulate(params, state, q, dt: float, *, p_out=None, q0=None,
             method: str = BACKWARD_EULER) -> Simulation:
    """Step a block through the flows ``q[0..N-1]`` (levels 1..N) with fixed parameters.

    ``p_out`` / ``q0``: optional per-level forcing arrays of the same length as ``q``.
    """
    q = np.asarray(q, dtype=float).ravel()
    forcing = {"p_out": p_out, "q0": q0}
    for key, arr in forcing.items():
        if arr is not None:
            arr = np.asarray(arr, dtype=float).ravel()
            if arr.shape != q.shape:
                raise InputError(f"simulate: {key} has {arr.size} values, q has {q.size}")
            forcing[key] = arr
    p = np.empty_like(q)
    for n, qn in enumerate(q):
        po = None if forcing["p_out"] is None else forcing["p_out"][n]
        qq = None if forcing["q0"] is None else forcing["q0"][n]
        p[n], state = step(params, state, qn, dt, po, q0_new=qq, method=method)
    return Simulation(p, state)
