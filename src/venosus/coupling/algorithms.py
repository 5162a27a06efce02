"""Coupling algorithms: how the next interface input ``x^{k+1}`` follows from the iterations so far.

All three solve the fixed-point problem ``x = S(F(x))`` (Eq. 3.20), i.e. ``R(x) = 0`` with the
residual ``r^k = xt^k - x^k``, ``xt^k = S(F(x^k))`` (Eqs. 3.21, 3.23), on the flat interface vector:

* :class:`GaussSeidel`: ``x^{k+1} = x^k + omega r^k`` with a constant relaxation ``omega`` (``omega = 1``:
  plain Gauss-Seidel, the iterated staggered scheme of Eq. 3.20).
* :class:`Aitken`: the same with a dynamic ``omega_k`` from Aitken's Delta^2 (Irons and Tuck 1969;
  Kuettler and Wall 2008): ``omega_k = -omega_{k-1} r^{k-1}.(r^k - r^{k-1}) / |r^k - r^{k-1}|^2``.
* :class:`IQNILS`: the quasi-Newton update of Eq. 3.24, ``x^{k+1} = x^k + (R'^k)^-1 (-r^k)``, with the
  approximate inverse Jacobian of :class:`~venosus.coupling.models.LeastSquaresModel`:
  ``x^{k+1} = x^k + W c + r^k`` where ``c = argmin ||V c + r^k||`` (Degroote et al. 2009).

The coupled solver calls, per time step: :meth:`initialise_step`; after every evaluation of
``S(F(x^k))`` :meth:`add` (also after the last, converged one, so that IQN-ILS keeps its columns);
:meth:`update` for the next input while not converged; :meth:`finalise_step` at the end.
"""

from __future__ import annotations

import math
from typing import Protocol, runtime_checkable

import numpy as np

from venosus.coupling._checks import positive
from venosus.coupling.models import LeastSquaresModel
from venosus.errors import InputError


@runtime_checkable
class CouplingAlgorithm(Protocol):
    """What the coupled solver needs of a coupling algorithm (flat numpy vectors in and out)."""

    name: str

    def initialise_step(self) -> None:
        """Begin a time step."""

    def add(self, x: np.ndarray, xt: np.ndarray) -> None:
        """Record an iteration: the input ``x^k`` and the output ``xt^k = S(F(x^k))``."""

    def update(self, x: np.ndarray, xt: np.ndarray) -> np.ndarray:
        """The next input ``x^{k+1}`` after the iteration ``(x^k, xt^k)`` that :meth:`add` recorded."""

    def finalise_step(self) -> None:
        """End the time step."""

    def save_checkpoint(self) -> object:
        """What the algorithm carries from step to step (picklable)."""

    def restore_checkpoint(self, state: object) -> None:
        """Continue from ``state``."""


class GaussSeidel:
    """Gauss-Seidel coupling iterations with constant relaxation, ``x^{k+1} = x^k + omega r^k``.

    Args:
        omega: relaxation factor, > 0 (1: no relaxation). Converges on a linear problem
            ``x = A x + b`` iff every eigenvalue ``lambda`` of ``A`` has ``|1 + omega (lambda - 1)| < 1``.

    Raises:
        InputError: ``omega`` not a finite number > 0.
    """

    name = "gauss-seidel"

    def __init__(self, omega: float = 1.0):
        self.omega = positive("omega", omega)

    def initialise_step(self) -> None:
        """Nothing to reset."""

    def add(self, x: np.ndarray, xt: np.ndarray) -> None:
        """Nothing to record."""

    def update(self, x: np.ndarray, xt: np.ndarray) -> np.ndarray:
        """``x + omega (xt - x)``."""
        return x + self.omega * (xt - x)

    def finalise_step(self) -> None:
        """Nothing to keep."""

    def save_checkpoint(self) -> dict:
        """No state."""
        return {}

    def restore_checkpoint(self, state: dict) -> None:
        """No state."""

    def __repr__(self) -> str:
        return f"GaussSeidel(omega={self.omega})"


class Aitken:
    """Gauss-Seidel with Aitken's dynamic relaxation.

    ``x^{k+1} = x^k + omega_k r^k`` with ``omega_k = -omega_{k-1} r^{k-1}.(r^k - r^{k-1}) / |r^k - r^{k-1}|^2``
    from the second iteration of a step on (a secant estimate of the optimal relaxation along the last
    residual difference), and ``|omega_k| <= omega_max`` (the cap keeps one bad secant from throwing
    the iterate far away). The first iteration of every step uses the last ``omega`` of the previous
    step, bounded in magnitude by ``omega_initial``; the very first step uses ``omega_initial``.

    Args:
        omega_initial: relaxation of each step's first iteration (its bound), > 0.
        omega_max: cap on ``|omega_k|``, > 0 and >= ``omega_initial``.

    Raises:
        InputError: a factor not a finite number > 0, or ``omega_max < omega_initial``.
    """

    name = "aitken"

    def __init__(self, omega_initial: float = 0.01, omega_max: float = 1.0):
        self.omega_initial = positive("omega_initial", omega_initial)
        self.omega_max = positive("omega_max", omega_max)
        if self.omega_max < self.omega_initial:
            raise InputError(f"omega_max = {omega_max!r}: expected >= omega_initial = {omega_initial!r}")
        self.omega = self.omega_initial
        self._r_prev: np.ndarray | None = None

    def initialise_step(self) -> None:
        """First iteration: ``omega = sign(omega) min(|omega|, omega_initial)``."""
        self.omega = math.copysign(min(abs(self.omega), self.omega_initial), self.omega)
        self._r_prev = None

    def add(self, x: np.ndarray, xt: np.ndarray) -> None:
        """Update ``omega`` from this residual and the previous one (Aitken's Delta^2), capped."""
        r = np.asarray(xt - x, dtype=float)
        if self._r_prev is not None:
            dr = r - self._r_prev
            den = float(dr @ dr)
            if den > 0.0 and np.isfinite(den):
                w = -self.omega * float(self._r_prev @ dr) / den
                self.omega = math.copysign(min(abs(w), self.omega_max), w)
        self._r_prev = r

    def update(self, x: np.ndarray, xt: np.ndarray) -> np.ndarray:
        """``x + omega_k (xt - x)``."""
        return x + self.omega * (xt - x)

    def finalise_step(self) -> None:
        """Keep the last ``omega`` for the next step's first iteration."""
        self._r_prev = None

    def save_checkpoint(self) -> dict:
        """The last ``omega``."""
        return {"omega": self.omega}

    def restore_checkpoint(self, state: dict) -> None:
        """Continue with the saved ``omega``."""
        self.omega = float(state["omega"])
        self._r_prev = None

    def __repr__(self) -> str:
        return f"Aitken(omega_initial={self.omega_initial}, omega_max={self.omega_max})"


class IQNILS:
    """Interface quasi-Newton with the least-squares inverse Jacobian (IQN-ILS, Eq. 3.24).

    ``x^{k+1} = x^k + W c + r^k`` with ``c = argmin ||V c + r^k||`` (the model's prediction for a
    residual change ``-r^k``); while the model has no column (the first iteration of a step, and
    always of the first step) a relaxation step ``x^{k+1} = x^k + omega r^k``.

    Args:
        model: the least-squares model (its ``q`` sets the reuse of previous steps); default
            ``LeastSquaresModel(q=0)``.
        omega: relaxation of the iterations without a model, > 0.

    Raises:
        InputError: ``omega`` not a finite number > 0, or ``model`` not a ``LeastSquaresModel``-like object.
    """

    name = "iqn-ils"

    def __init__(self, model: LeastSquaresModel | None = None, omega: float = 0.01):
        self.model = LeastSquaresModel() if model is None else model
        for m in ("initialise_step", "add", "is_ready", "predict", "finalise_step", "save_checkpoint",
                  "restore_checkpoint"):
            if not callable(getattr(self.model, m, None)):
                raise InputError(f"model = {type(model).__name__}: expected a Jacobian model with {m}()")
        self.omega = positive("omega", omega)

    def initialise_step(self) -> None:
        """Start the model's step (its current columns are cleared; the reused ones stay)."""
        self.model.initialise_step()

    def add(self, x: np.ndarray, xt: np.ndarray) -> None:
        """Give the model ``r^k = xt^k - x^k`` and ``xt^k``."""
        self.model.add(xt - x, xt)

    def update(self, x: np.ndarray, xt: np.ndarray) -> np.ndarray:
        """The quasi-Newton step of Eq. 3.24, or a relaxation step while the model is empty."""
        r = xt - x
        if not self.model.is_ready():
            return x + self.omega * r
        return x + self.model.predict(-r) + r

    def finalise_step(self) -> None:
        """End the model's step (keep its columns for reuse when ``q > 0``)."""
        self.model.finalise_step()

    def save_checkpoint(self) -> object:
        """The model's reused columns."""
        return self.model.save_checkpoint()

    def restore_checkpoint(self, state: object) -> None:
        """Restore the model's reused columns."""
        self.model.restore_checkpoint(state)

    def __repr__(self) -> str:
        return f"IQNILS(q={getattr(self.model, 'q', '?')}, omega={self.omega})"
