"""The projection step's implicit lumped ends (:mod:`venosus.threed.projection`).

The pressure increment ``phi`` is linear in the face increments: ``phi = phi_0 + sum_k Delta P_k
psi_k``, ``phi_0`` the solution with ``phi = 0`` on every face and ``psi_k`` the harmonic function that is 1
on face ``k`` and 0 on the others (computed once), and so is the corrected velocity: ``u = u_0 + dt/(alpha
rho) sum_k Delta P_k du_k`` with ``du_k`` the correction of ``psi_k`` at unit factor (once). The outward
face flows, taken as the weak flows ``Q_i = (u* - dt/(alpha rho) grad phi, grad psi_i)`` (see
:meth:`Projection.flow`), are then ``Q_i = Q_i^0 - dt/(alpha rho) sum_k G_ik Delta P_k`` with ``G_ik =
(grad psi_i, grad psi_k)``, and the face laws ``P_i^n + Delta P_i = a_i + b_i Q_i`` of :func:`venosus.lumped.linearise` are a small
linear system for ``Delta P`` solved exactly in the step (no explicit lag of the ends; what makes
fractional steps with compliant 0D ends unstable where the coupling is explicit). When ``a, b`` depend on
the face pressure (the characteristic impedance of Eq. 8.25) the small system is iterated to ``rtol``;
every step checks that and each Krylov solve's converged reason.

:class:`HarmonicEnds` is a part of :class:`~venosus.threed.projection.Projection`; it uses its
``_pressure``, ``_correct``, ``_assemble``, its spaces ``Q, V``, the tentative velocity ``u_s``, the
increment ``phi`` and the correction factor ``_corr``, and sets ``_psi, _du, _G, _wflux`` and ``_Q``."""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import fem

from venosus.errors import ConvergenceError


class HarmonicEnds:
    """The face coupling of the projection step (see the module docstring)."""

    def _harmonic_basis(self) -> None:
        """``psi_k`` (1 on face k, 0 on the others), their corrections ``du_k`` at unit factor, the
        matrix ``G_ik = (grad psi_i, grad psi_k)`` and the forms of the weak face flows."""
        names = list(self.faces)
        self._psi, self._du = [], []
        for j, k in enumerate(names):
            psi, du = fem.Function(self.Q), fem.Function(self.V)
            self._pressure(psi, {m: float(m == k) for m in names}, rhs=False)
            self._correct(du, psi, 1.0, from_tentative=False)
            self._psi.append(psi)
            self._du.append(du)
        self._G = np.array([[self._assemble(fem.form(ufl.inner(ufl.grad(a), ufl.grad(b)) * ufl.dx))
                             for b in self._psi] for a in self._psi])
        # the weak face flows of u* - factor grad phi (see flow())
        w = self.u_s - self._corr * ufl.grad(self.phi)
        self._wflux = [fem.form(ufl.dot(w, ufl.grad(psi)) * ufl.dx(metadata={"quadrature_degree": 2}))
                       for psi in self._psi]

    def _close_ends(self, ends, names, phi0: fem.Function, factor: float, Pn: np.ndarray) -> tuple[np.ndarray, int]:
        """``Delta P`` with ``P* + Delta P = a + b (Q_0 - factor G Delta P)`` (``P*`` = ``Pn``, the
        tentative step's face pressures), ``a, b`` evaluated again
        at the resulting flows and pressures until the face pressures change by at most ``rtol``
        (relative to the largest): two evaluations when the face laws do not depend on them."""
        self.phi.x.array[:] = phi0.x.array
        self._corr.value = factor
        Q0 = np.array([self._assemble(f) for f in self._wflux])
        Q, P, change = Q0.copy(), Pn.copy(), np.inf
        for it in range(1, self.params.max_iter + 1):
            coef = ends(dict(zip(names, Q)), dict(zip(names, P)))
            a = np.array([coef[k][0] for k in names], dtype=float)
            b = np.array([coef[k][1] for k in names], dtype=float)
            dP = np.linalg.solve(np.eye(len(names)) + factor * b[:, None] * self._G, a + b * Q0 - Pn)
            P_new = Pn + dP
            if not np.all(np.isfinite(P_new)):
                break
            change = float(np.max(np.abs(P_new - P)) / max(np.max(np.abs(P_new)), 1.0))
            Q, P = Q0 - factor * self._G @ dP, P_new
            if it > 1 and change <= self.params.rtol:
                self._Q = dict(zip(names, Q.tolist()))
                return dP, it
        raise ConvergenceError(f"t = {self.t:.4f} s: the projection step's face laws did not converge in "
                               f"{it} iterations (pressure change {change:.2e}, tol {self.params.rtol:.0e})",
                               iterations=it, residual=change)
