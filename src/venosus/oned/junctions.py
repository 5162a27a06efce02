"""Junctions of any number of vessel ends (Eqs. 9.65-9.66), solved by a safeguarded Newton method.

Unknowns are the new (A, q) of every end. Equations: conservation of mass (Eq. 9.65a, signed so that
diverging, converging and mixed junctions are one case), continuity of total pressure
p + rho v^2 / 2 between the first end and each other end (Eqs. 9.65b-c), and for every end the
Riemann variable leaving its vessel held at its extrapolated value (Eqs. 9.66a-c, linearised about
the previous step as in Eq. 9.38). The residual is scaled (flows by c A, pressures by rho c^2) and
the Newton step is damped by backtracking until the residual norm decreases. Convergence is judged
on the scaled residual; failure returns a status the caller turns into an error naming the junction.
"""

from __future__ import annotations

import math

from numba import njit

from venosus.oned.kernels import pressure

JUNCTION_TOL = 1e-11
JUNCTION_MAXIT = 40


@njit(cache=True, error_model="numpy")
def _solve_dense(J, F, n, x):
    """Solve J x = F (n x n) by Gaussian elimination with partial pivoting (J, F overwritten)."""
    for k in range(n):
        piv = k
        big = abs(J[k, k])
        for r in range(k + 1, n):
            if abs(J[r, k]) > big:
                big = abs(J[r, k])
                piv = r
        if big == 0.0:
            return False
        if piv != k:
            for c in range(n):
                J[k, c], J[piv, c] = J[piv, c], J[k, c]
            F[k], F[piv] = F[piv], F[k]
        for r in range(k + 1, n):
            f = J[r, k] / J[k, k]
            if f != 0.0:
                for c in range(k, n):
                    J[r, c] -= f * J[k, c]
                F[r] -= f * F[k]
    for k in range(n - 1, -1, -1):
        s = F[k]
        for c in range(k + 1, n):
            s -= J[k, c] * x[c]
        x[k] = s / J[k, k]
    return True


@njit(cache=True, error_model="numpy")
def _residual(m, nodes, signs, laws, par, tab, rho, pn, qn, lk, dw, qs, ps, x, F, J, want_jac):
    """Scaled residual (and Jacobian) of the junction equations at x = [A_0..A_m-1, q_0..q_m-1]."""
    H0 = 0.0
    dH0dA = 0.0
    dH0dq = 0.0
    if want_jac:
        for r in range(2 * m):
            for c in range(2 * m):
                J[r, c] = 0.0
    mass = 0.0
    for j in range(m):
        A = x[j]
        q = x[m + j]
        p, dpdA = pressure(laws[j], par, nodes[j], tab, A)
        v = q / A
        H = p + 0.5 * rho * v * v
        dHdA = dpdA - rho * v * v / A
        dHdq = rho * v / A
        mass += signs[j] * q
        if want_jac:
            J[0, m + j] = signs[j] / qs[m]
        if j == 0:
            H0, dH0dA, dH0dq = H, dHdA, dHdq
        else:
            F[j] = (H - H0) / ps
            if want_jac:
                J[j, j] = dHdA / ps
                J[j, m + j] = dHdq / ps
                J[j, 0] = -dH0dA / ps
                J[j, m] = -dH0dq / ps
        # leaving Riemann variable held: l . (p - p^n, q - q^n) = dw (Eq. 9.66)
        F[m + j] = (lk[j, 0] * (p - pn[j]) + lk[j, 1] * (q - qn[j]) - dw[j]) / qs[j]
        if want_jac:
            J[m + j, j] = lk[j, 0] * dpdA / qs[j]
            J[m + j, m + j] = lk[j, 1] / qs[j]
    F[0] = mass / qs[m]
    norm = 0.0
    for r in range(2 * m):
        norm = max(norm, abs(F[r]))
    return norm


@njit(cache=True, error_model="numpy")
def solve_junction(m, nodes, signs, laws, par, tab, rho, A, q, p, lk, dw, cA, x, work, J):
    """Newton's method for one junction; ``x`` holds the initial guess and returns the solution.

    Returns (converged, iterations, residual). ``cA`` holds c*A per end (flow scales), ``lk`` the
    left eigenvector of each end's leaving characteristic, ``dw`` its extrapolated increment;
    ``work`` (7 rows) and ``J`` (2m x 2m or larger) are scratch space.
    """
    n = 2 * m
    F = work[0, :n]
    dx = work[1, :n]
    xt = work[2, :n]
    Ft = work[3, :n]
    pn = work[4, :m]
    qn = work[5, :m]
    qs = work[6, :m + 1]
    cmax = 0.0
    for j in range(m):
        pn[j] = p[nodes[j]]
        qn[j] = q[nodes[j]]
        qs[j] = cA[j]
        cmax = max(cmax, cA[j] / A[nodes[j]])
    qs[m] = 0.0
    for j in range(m):
        qs[m] = max(qs[m], cA[j])
    ps = rho * cmax * cmax
    res = _residual(m, nodes, signs, laws, par, tab, rho, pn, qn, lk, dw, qs, ps, x, F, J, True)
    it = 0
    while res > JUNCTION_TOL:
        if it >= JUNCTION_MAXIT:
            return False, it, res
        it += 1
        for r in range(n):
            Ft[r] = -F[r]
        if not _solve_dense(J, Ft, n, dx):
            return False, it, res
        alpha = 1.0
        accepted = False
        for _ in range(30):
            ok = True
            for r in range(n):
                xt[r] = x[r] + alpha * dx[r]
            for j in range(m):
                if xt[j] <= 0.0 or not math.isfinite(xt[j]):
                    ok = False
            if ok:
                new = _residual(m, nodes, signs, laws, par, tab, rho, pn, qn, lk, dw, qs, ps, xt, Ft,
                                J, False)
                if new < (1.0 - 1e-4 * alpha) * res or new <= JUNCTION_TOL:
                    accepted = True
                    break
            alpha *= 0.5
        if not accepted:
            return False, it, res
        for r in range(n):
            x[r] = xt[r]
        res = new
        if res > JUNCTION_TOL:  # another iteration: residual and Jacobian at the new point
            res = _residual(m, nodes, signs, laws, par, tab, rho, pn, qn, lk, dw, qs, ps, x, F, J, True)
    return True, it, res
