"""Automatic load incrementation of the static wall (:class:`venosus.threed.solid.StaticWall`).

A load is a path ``t`` from 0 (the current, converged state) to 1 (the target); :func:`walk` takes
it in increments: the first of ``frac`` (of the path), doubled after an increment that converged in at
most ``fast_iterations`` Newton iterations, halved after one that failed (the state restored), with
:class:`~venosus.errors.ConvergenceError` after ``max_cuts`` halvings in a row. Both of the wall's
loads go this way: a pressure and end-displacement load (:meth:`StaticWall._go`) and the
proportional path of a pressure field (:meth:`StaticWall._proportional`); the first can stop the walk
to hand the rest over to displacement control (``handover``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

from venosus.errors import ConvergenceError


@dataclass(frozen=True)
class Walk:
    """Where a walk ended: ``done`` (the path's fraction reached; 1 unless handed over) and ``frac``
    (the increment it would take next, a fraction of the path)."""

    done: float
    frac: float


def walk(wall, apply: Callable[[float], None], frac: float, *, told: Callable[[float, int, float], str],
         failed: Callable[[float, int, float], str], error: Callable[[float, float, int, float], str],
         handover: Callable[[int], bool] = lambda cuts: False) -> Walk:
    """Walk ``wall`` along the path ``apply(t)`` (sets the load at ``t``) from 0 to 1.

    Each converged increment is booked (``wall.record``) and logged as ``told(t, iterations,
    seconds)``, each failed one as ``failed(t, iterations, residual)``. Before each increment, and
    after a failure, ``handover(cuts)`` (``cuts`` the failures in a row) may stop the walk: it returns
    with ``done < 1`` at the last converged state. After ``max_cuts`` failures in a row (and no
    handover) the load is set back to the last converged state and :class:`ConvergenceError` is raised
    with ``error(done, step, iterations, residual)`` as its message and ``partial`` the states booked
    so far."""
    cfg = wall.config
    done, cuts = 0.0, 0
    while done < 1.0 - 1e-12:
        if handover(cuts):
            apply(done)  # the state's load (a failed try set another)
            return Walk(done, frac)
        step = min(frac, 1.0 - done)
        saved = wall.w.x.array.copy()
        apply(done + step)
        t0 = time.perf_counter()
        ok, its, res = wall._newton()
        if ok:
            done, cuts = done + step, 0
            wall.record(its, res)
            _log(wall, told(done, its, time.perf_counter() - t0))
            frac = 2 * step if its <= cfg.fast_iterations else step
            continue
        wall.w.x.array[:] = saved
        wall.w.x.scatter_forward()
        cuts += 1
        _log(wall, failed(done + step, its, res))
        if cuts > cfg.max_cuts and not handover(cuts):
            apply(done)
            err = ConvergenceError(error(done, step, its, res), iterations=its, residual=res)
            err.partial = list(wall.reports)  # the converged load steps before the failure
            raise err
        frac = step / 2
    return Walk(1.0, frac)


def _log(wall, message: str | None) -> None:
    if wall.log is not None and message:
        wall.log(message)
