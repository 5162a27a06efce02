"""Predictors: the first interface input of a time step, extrapolated from the previous steps.

With the converged inputs ``x^n, x^{n-1}, x^{n-2}`` of the last steps (constant time step), the
start of step ``n+1`` is the polynomial extrapolation of order ``p``:

=====================  =====  =========================================  =====================
predictor              ``p``  ``x^{n+1}_0``                              exact for
=====================  =====  =========================================  =====================
:class:`Constant`      0      ``x^n``                                    constants
:class:`Linear`        1      ``2 x^n - x^{n-1}``                        straight lines in t
:class:`Quadratic`     2      ``3 x^n - 3 x^{n-1} + x^{n-2}``            parabolas in t
=====================  =====  =========================================  =====================

(the Lagrange extrapolation through the last ``p + 1`` levels at equal spacing). While fewer levels
are known (the first steps) the highest order that they allow is used. A good prediction lowers the
first residual of the step and so the number of coupling iterations; it does not change the converged
solution.
"""

from __future__ import annotations

import numpy as np

from venosus.coupling.interface import Interface
from venosus.errors import InputError

#: extrapolation weights for order 0, 1, 2, newest level first
_WEIGHTS = {0: (1.0,), 1: (2.0, -1.0), 2: (3.0, -3.0, 1.0)}


class Predictor:
    """Polynomial extrapolation of order :attr:`order` from the converged inputs of previous steps."""

    order: int = 0
    name: str = "predictor"

    def __init__(self) -> None:
        self._template: Interface | None = None
        self._levels: list[np.ndarray] = []  # newest first, at most order + 1

    def initialise(self, x0: Interface) -> None:
        """Start from the initial interface ``x0`` (level 0)."""
        if not isinstance(x0, Interface):
            raise InputError(f"x0 = {type(x0).__name__}: expected an Interface")
        self._template = x0.zeros_like()
        self._levels = [x0.flatten()]

    def _require(self) -> Interface:
        if self._template is None:
            raise InputError(f"{type(self).__name__}: call initialise(x0) first")
        return self._template

    def predict(self) -> Interface:
        """The extrapolated input for the next step (order ``min(order, levels known - 1)``)."""
        template = self._require()
        p = min(self.order, len(self._levels) - 1)
        vec = sum(w * lv for w, lv in zip(_WEIGHTS[p], self._levels))
        return template.unflatten(vec)

    def update(self, x: Interface) -> None:
        """Add the converged input ``x`` of the step just finished."""
        self._require().check_layout(x, "x")
        self._levels = [x.flatten()] + self._levels[: self.order]

    def save_checkpoint(self) -> dict:
        """The known levels (copies) and the layout."""
        return {"template": self._require().copy(), "levels": [lv.copy() for lv in self._levels]}

    def restore_checkpoint(self, state: dict) -> None:
        """Continue from :meth:`save_checkpoint`'s ``state``."""
        self._template = state["template"].copy()
        self._levels = [np.array(lv, dtype=float) for lv in state["levels"]][: self.order + 1]

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


class Constant(Predictor):
    """``x^{n+1}_0 = x^n`` (order 0)."""

    order = 0
    name = "constant"


class Linear(Predictor):
    """``x^{n+1}_0 = 2 x^n - x^{n-1}`` (order 1)."""

    order = 1
    name = "linear"


class Quadratic(Predictor):
    """``x^{n+1}_0 = 3 x^n - 3 x^{n-1} + x^{n-2}`` (order 2)."""

    order = 2
    name = "quadratic"
