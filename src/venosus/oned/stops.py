"""The error a user reads when the compiled loop stops: its stop code (:mod:`venosus.oned.status`)
turned into a :class:`~venosus.errors.StabilityError` or :class:`~venosus.errors.ConvergenceError`
that names the vessel and node (or the junction), the time and the offending value."""

from __future__ import annotations

import numpy as np

from venosus.errors import ConvergenceError, StabilityError
from venosus.oned import status
from venosus.oned.junctions import JUNCTION_MAXIT, JUNCTION_TOL


def stop_error(sim) -> Exception:
    """The exception for the stop recorded in ``sim.status`` (whose code is then cleared)."""
    s = sim.status
    code, v, node, k, t, val = s.code, s.vessel, s.node, s.junction, s.time, s.value
    name = sim.net.vessels[v].name if code in (status.NAN_OR_AREA, status.SUPERSONIC, status.INVERSION) else ""
    s.clear()
    if code == status.JUNCTION:
        ends = ", ".join(map(str, sim.net.junctions[k]))
        return ConvergenceError(f"junction {k} [{ends}]: Newton did not converge at t = {t:.6g} s "
                                f"(scaled residual {val:.3g} > {JUNCTION_TOL:g} after at most "
                                f"{JUNCTION_MAXIT} safeguarded iterations)", residual=val)
    if code == status.CFL:
        v, node = fastest_node(sim)
        return StabilityError(f"vessel '{sim.net.vessels[v].name}', node {node}: CFL number {val:.3g} > 1 "
                              f"at t = {t:.6g} s with the fixed time step dt = {sim.options.dt:g} s: "
                              f"reduce solver.dt or drop it to use solver.cfl")
    if code == status.SUPERSONIC:
        return StabilityError(f"vessel '{name}', node {node}: flow became supercritical "
                              f"(|v| >= wave speed) at t = {t:.6g} s")
    if code == status.INVERSION:
        return StabilityError(f"vessel '{name}', node {node}: pressure {val:.6g} Pa at t = {t:.6g} s "
                              f"has no positive area under the wall law")
    return StabilityError(f"vessel '{name}', node {node}: non-positive area or NaN "
                          f"(A = {val:.6g}) at t = {t:.6g} s: the run became unstable")


def fastest_node(sim) -> tuple[int, int]:
    """(vessel, node) with the largest |lambda| / dz (Eq. 9.15a), where the CFL limit binds."""
    a = sim.a
    best, where = -1.0, (0, 0)
    for v in range(len(a.dz)):
        s = slice(a.off[v], a.off[v + 1])
        A, q, d = sim.A[s], sim.q[s], sim.dpdA[s]
        delta = a.deltas[v]
        u = q / A
        rate = (np.abs(delta * u) + np.sqrt(A * d / sim.net.blood.density
                                            + delta * (delta - 1.0) * u * u)) / a.dz[v]
        k = int(np.argmax(rate))
        if rate[k] > best:
            best, where = float(rate[k]), (v, k)
    return where
