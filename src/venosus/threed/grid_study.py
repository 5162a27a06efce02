"""The grid-convergence index of a three-grid study (Roache 1994; the procedure of Celik et al., J. Fluids
Eng. 130 (2008) 078001, for refinement ratios that differ between the grid pairs).

Grids 1 (fine), 2, 3 (coarse) with representative cell sizes ``h1 < h2 < h3``, ``r21 = h2 / h1``,
``r32 = h3 / h2`` and a quantity ``f1, f2, f3``; ``e21 = f2 - f1``, ``e32 = f3 - f2``, ``s = sign(e32 / e21)``.
The apparent order ``p`` solves (by bracketing, scipy's ``brentq``; the plain fixed-point iteration
does not contract for ratios as unequal as 1.25 and 1.8)

    p = | ln|e32 / e21| + q(p) | / ln r21,      q(p) = ln((r21^p - s) / (r32^p - s)),

the extrapolated value is ``f_ext = (r21^p f1 - f2) / (r21^p - 1)`` and the fine-grid index
``GCI21 = 1.25 |(f1 - f2) / f1| / (r21^p - 1)``. The convergence ratio ``R = e21 / e32`` classifies the
triple (Stern et al., J. Fluids Eng. 123 (2001) 793): ``0 < R < 1`` monotonic convergence, ``R < 0``
oscillatory, ``R >= 1`` monotonic divergence (the fine pair differs more than the coarse pair). Only the
first is a grid-convergence result; the other two are reported as such (the order and the index then bound
nothing: with unequal ratios a diverging triple can still give a finite, even large, ``p``). Equal values
(``e21 = 0`` or ``e32 = 0``) give no order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from venosus.errors import ConvergenceError, InputError

#: the safety factor of a three-grid study (Roache)
SAFETY = 1.25
#: the apparent orders searched (a bracket, not a model choice)
P_RANGE = (0.01, 20.0)


@dataclass(frozen=True)
class GridConvergence:
    """Apparent order, extrapolated value, fine-grid index (relative), the convergence ratio
    ``R = e21 / e32`` and its class (``kind``: ``"monotonic"``, ``"oscillatory"`` or ``"divergent"``);
    with the root finder's iterations."""

    p: float
    f_extrapolated: float
    gci_fine: float
    ratio: float
    iterations: int

    @property
    def kind(self) -> str:
        """``"monotonic"`` (``0 < R < 1``), ``"oscillatory"`` (``R < 0``) or ``"divergent"`` (``R >= 1``)."""
        return "oscillatory" if self.ratio < 0 else ("monotonic" if self.ratio < 1 else "divergent")

    @property
    def monotonic(self) -> bool:
        """Whether the triple converges monotonically (the only class whose index bounds the error)."""
        return self.kind == "monotonic"


def gci(f1: float, f2: float, f3: float, r21: float, r32: float, tol: float = 1e-10,
        max_iter: int = 200) -> GridConvergence:
    """The three-grid index of ``f1`` (fine) ... ``f3`` (coarse) with ratios ``r21``, ``r32`` (> 1)."""
    if not (r21 > 1 and r32 > 1):
        raise InputError(f"grid study: refinement ratios must exceed 1, got r21 = {r21}, r32 = {r32}")
    e21, e32 = f2 - f1, f3 - f2
    if e21 == 0 or e32 == 0:
        raise InputError(f"grid study: two grids give the same value ({f1}, {f2}, {f3}): no apparent order")
    s = math.copysign(1.0, e32 / e21)
    ratio = abs(e32 / e21)

    def g(p):  # zero at the apparent order (the fixed point above, solved by bracketing)
        return p * math.log(r21) - abs(math.log(ratio) + math.log((r21 ** p - s) / (r32 ** p - s)))

    from scipy.optimize import brentq

    grid = [P_RANGE[0] + (P_RANGE[1] - P_RANGE[0]) * k / 400 for k in range(401)]
    vals = [g(x) for x in grid]
    brackets = [(a, b) for a, b, ga, gb in zip(grid, grid[1:], vals, vals[1:]) if ga == 0 or ga * gb < 0]
    if not brackets:
        raise ConvergenceError(f"grid study: no apparent order in {P_RANGE[0]:g} ... {P_RANGE[1]:g} for the values "
                               f"{f1}, {f2}, {f3} (ratios {r21:g}, {r32:g})", iterations=0, residual=float("nan"))
    lo, hi = brackets[0]  # the smallest order that fits (for unequal ratios a spurious large one exists too)
    p, info = brentq(g, lo, hi, xtol=tol, full_output=True, maxiter=max_iter)
    if not info.converged:
        raise ConvergenceError(f"grid study: the apparent order did not converge ({info.flag})",
                               iterations=info.iterations, residual=abs(g(p)))
    f_ext = (r21 ** p * f1 - f2) / (r21 ** p - 1)
    return GridConvergence(p, f_ext, SAFETY * abs((f1 - f2) / f1) / (r21 ** p - 1), e21 / e32, info.iterations)
