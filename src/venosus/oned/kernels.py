"""Compiled kernels of the 1D model: wall laws, characteristics and the interior MacCormack step.

State per node: area A, flow rate q and pressure p = p(A) (Eq. 9.7). The interior is advanced with
MacCormack's forward-backward scheme (Eqs. 9.36-9.37) written for (A, q): the mass equation (Eq. 9.1)
in conservation form, so that the interior conserves volume to round-off (the published (p, q) form,
Eq. 9.12a, loses mass), and the momentum equation as Eq. 9.12b with the full dp/dz, so that tapered
vessels need no extra source terms. Eigenvalues and impedances follow Eqs. 9.15-9.19.
"""

from __future__ import annotations

import math

from numba import njit

from venosus.oned.wall_laws import EXPONENTIAL, LAPLACE

#: fast-math flags that keep NaN/Inf semantics (the stability watch relies on them)
FAST = {"contract", "arcp", "nsz", "afn", "reassoc"}

# ---------------------------------------------------------------------------------------- wall laws


@njit(cache=True, inline="always", error_model="numpy")
def _hermite(tab, off, n, x0, h, x):
    s = (x - x0) / h
    if s < 0.0:
        return tab[off, 0] + tab[off, 1] * (x - x0), tab[off, 1]
    if s > n - 1:
        last = off + n - 1
        return tab[last, 0] + tab[last, 1] * (x - x0 - (n - 1) * h), tab[last, 1]
    j = min(int(s), n - 2)
    t = s - j
    p0 = tab[off + j, 0]
    p1 = tab[off + j + 1, 0]
    d0 = tab[off + j, 1] * h
    d1 = tab[off + j + 1, 1] * h
    t2 = t * t
    t3 = t2 * t
    val = (2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + t) * d0 + (-2 * t3 + 3 * t2) * p1 + (t3 - t2) * d1
    der = ((6 * t2 - 6 * t) * p0 + (3 * t2 - 4 * t + 1) * d0 + (-6 * t2 + 6 * t) * p1
           + (3 * t2 - 2 * t) * d1) / h
    return val, der


@njit(cache=True, inline="always", error_model="numpy")
def pressure(law, par, i, tab, A):
    """Lumen pressure p(A) and dp/dA at node ``i`` (``par[i]`` is the node's encoded row)."""
    if law == LAPLACE:  # p = p_ext + beta (sqrt(A) - sqrt(A0)), Eq. 9.9
        sa = math.sqrt(A)
        return par[i, 2] + par[i, 1] * (sa - par[i, 3]), par[i, 1] / (2.0 * sa)
    if law == EXPONENTIAL:  # p = p_ext + ps exp(b (A/As - 1)), Eq. 7.3
        e = par[i, 1] * math.exp(par[i, 2] * (A / par[i, 0] - 1.0))
        return par[i, 3] + e, e * par[i, 2] / par[i, 0]
    val, der = _hermite(tab, int(par[i, 2]), int(par[i, 3]), par[i, 4], par[i, 5], A / par[i, 0])
    return par[i, 1] + val, der / par[i, 0]


@njit(cache=True, error_model="numpy")
def area_from_pressure(law, par, i, tab, p, A_guess):
    """Invert p(A) at node ``i`` by Newton's method; returns -1.0 when it does not converge."""
    if law == LAPLACE:
        s = par[i, 3] + (p - par[i, 2]) / par[i, 1]
        return s * s if s > 0.0 else -1.0
    A = A_guess
    for _ in range(50):
        f, dfdA = pressure(law, par, i, tab, A)
        step = (f - p) / dfdA
        A_new = A - step
        if A_new <= 0.0:
            A_new = 0.5 * A
        if abs(A_new - A) <= 1e-13 * A or abs(f - p) <= 1e-12 * (abs(p) + 1.0):
            return A_new
        A = A_new
    return -1.0


# ----------------------------------------------------------------------------------- characteristics


@njit(cache=True, inline="always", error_model="numpy")
def characteristics(A, q, dpdA, rho, delta):
    """Eigenvalues lambda1,2 (Eq. 9.15a) and impedances Z1, Z2 (Eq. 9.17) at one node."""
    C = 1.0 / dpdA
    c = math.sqrt(A / (rho * C))
    v = q / A
    cp = c * math.sqrt(1.0 + delta * (delta - 1.0) * (v / c) ** 2)
    lam1 = delta * v + cp
    lam2 = delta * v - cp
    return lam1, lam2, 1.0 / (C * lam1), -1.0 / (C * lam2)


@njit(cache=True, error_model="numpy")
def outgoing_increment(side, i, nb, dt, dz, A, q, p, Al, ql, dpdAl, rho, delta, fric):
    """Change of the Riemann variable leaving a vessel end over one step (Eqs. 9.43-9.45).

    The characteristic arriving at the end node ``i`` is traced back to its foot at the previous time
    level (linear interpolation towards the neighbour ``nb``) and projected with the left eigenvector
    of Eq. 9.18, both linearised at the state (Al, ql, dpdAl) (Eq. 9.38 uses the end node at t^n);
    the friction source l_k^T b is integrated over the step. Returns (dw, Z1, Z2, lam1, lam2).
    """
    lam1, lam2, Z1, Z2 = characteristics(Al, ql, dpdAl, rho, delta)
    lam = lam2 if side == 0 else lam1
    s = abs(lam) * dt / dz
    dp = s * (p[nb] - p[i])
    dq = s * (q[nb] - q[i])
    b = -fric * ql / Al
    if side == 0:  # omega_2 leaves through the inlet: l2 = [-1, Z1] / (Z1 + Z2)
        dw = (-dp + Z1 * (dq + dt * b)) / (Z1 + Z2)
    else:  # omega_1 leaves through the outlet: l1 = [1, Z2] / (Z1 + Z2)
        dw = (dp + Z2 * (dq + dt * b)) / (Z1 + Z2)
    return dw, Z1, Z2, lam1, lam2


# ------------------------------------------------------------------------------------------ interior


@njit(cache=True, error_model="numpy")
def update_pressure(law, par, tab, A, p, dpdA, lo, hi):
    for i in range(lo, hi):
        p[i], dpdA[i] = pressure(law, par, i, tab, A[i])


@njit(cache=True, fastmath=FAST, error_model="numpy")
def maccormack_interior(law, par, tab, lo, hi, dt, dz, rho, delta, fric,
                        A, q, p, Ah, qh, ph, dpdAh, A1, q1):
    """One MacCormack step (Eqs. 9.36-9.37) on the interior nodes lo+1..hi-2 of one vessel.

    Predictor (forward differences) on nodes lo..hi-2 into (Ah, qh, ph); corrector (backward
    differences) on lo+1..hi-2 into (A1, q1). The mass update telescopes: volume changes only through
    the fluxes at the two end faces.
    """
    r = dt / dz
    r_rho = r / rho
    for i in range(lo, hi - 1):
        Ah[i] = A[i] - r * (q[i + 1] - q[i])
        conv = delta * (q[i + 1] * q[i + 1] / A[i + 1] - q[i] * q[i] / A[i])
        qh[i] = q[i] - r * conv - r_rho * A[i] * (p[i + 1] - p[i]) - dt * fric * q[i] / A[i]
    # a non-positive Ah gives NaN or a wild state that the stability watch stops on
    update_pressure(law, par, tab, Ah, ph, dpdAh, lo, hi - 1)
    for i in range(lo + 1, hi - 1):
        A1[i] = 0.5 * (A[i] + Ah[i] - r * (qh[i] - qh[i - 1]))
        conv = delta * (qh[i] * qh[i] / Ah[i] - qh[i - 1] * qh[i - 1] / Ah[i - 1])
        q1[i] = 0.5 * (q[i] + qh[i] - r * conv - r_rho * Ah[i] * (ph[i] - ph[i - 1])
                       - dt * fric * qh[i] / Ah[i])


@njit(cache=True, fastmath=FAST, error_model="numpy")
def first_bad_node(A1, q1, lo, hi):
    """Index of the first node with a non-positive area or a non-finite flow, or -1."""
    bad = False
    for i in range(lo, hi):
        bad = bad | (not (A1[i] > 0.0)) | (not math.isfinite(q1[i]))
    if bad:
        for i in range(lo, hi):
            if not (A1[i] > 0.0) or not math.isfinite(q1[i]):
                return i
    return -1


@njit(cache=True, fastmath=FAST, error_model="numpy")
def copy_range(dst, src, lo, hi):
    for i in range(lo, hi):
        dst[i] = src[i]


@njit(cache=True, error_model="numpy")
def accept_vessel(law, par, tab, A, q, p, dpdA, A1, q1, lo, hi, dz, rho, delta):
    """Take the new state of one vessel, update p(A) and return (CFL rate, first bad node or -1).

    The CFL rate is max|lambda| / dz (Eq. 9.15a) for the next step; a bad node has a non-positive
    area or a NaN (checked first, so that a bad step leaves the state untouched).
    """
    bad = first_bad_node(A1, q1, lo, hi)
    if bad >= 0:
        return 0.0, bad
    copy_range(A, A1, lo, hi)
    copy_range(q, q1, lo, hi)
    update_pressure(law, par, tab, A, p, dpdA, lo, hi)
    return cfl_rate(A, q, dpdA, lo, hi, dz, rho, delta), -1


@njit(cache=True, fastmath=FAST, error_model="numpy")
def cfl_rate(A, q, dpdA, lo, hi, dz, rho, delta):
    """max over the nodes lo..hi-1 of |lambda| / dz (Eq. 9.15a)."""
    rate = 0.0
    k = delta * (delta - 1.0)
    for i in range(lo, hi):
        v = q[i] / A[i]
        r = abs(delta * v) + math.sqrt(A[i] * dpdA[i] / rho + k * v * v)
        rate = max(rate, r)
    return rate / dz
