"""The compiled time loop of a 1D network: every step is three verbs, *predict-correct* the interior
(MacCormack, Eqs. 9.36-9.37), *apply* the boundary conditions (Sec. 9.2.6) and *connect* the junctions
(Eqs. 9.65-9.66). The whole network lives in flat arrays (vessel ``v`` owns nodes
``off[v]..off[v+1]-1``) so that one call advances many steps without returning to Python.

:func:`advance` stops at the first step that reaches ``t_stop``, or at the first problem; the state
arrays then still hold the last good step. It reports through the two arrays of :class:`venosus.oned.status.StepStatus`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from venosus.oned.boundaries import commit_state, incoming_increment
from venosus.oned.junctions import solve_junction
from venosus.oned.kernels import (accept_vessel, area_from_pressure, cfl_rate, characteristics,
                                  maccormack_interior, outgoing_increment, pressure)
from venosus.oned.signals import CONSTANT, FOURIER, GAUSSIAN
from venosus.oned.status import (CFL, F_DT_MAX, F_DT_MIN, F_JUNCTION_RESIDUAL, F_TIME, F_VALUE, I_JUNCTION,
                                 I_JUNCTION_ITERS, I_NODE, I_STATUS, I_STEPS, I_VESSEL, INVERSION, JUNCTION,
                                 NAN_OR_AREA, SUPERSONIC)

@njit(cache=True, error_model="numpy")
def signal_value(kind, data, off, t):
    """Evaluate an encoded signal (see :mod:`venosus.oned.signals`) at time t."""
    if kind == CONSTANT:
        return data[off]
    if kind == GAUSSIAN:
        z = (t - data[off + 1]) / data[off + 2]
        return data[off] * math.exp(-0.5 * z * z)
    if kind == FOURIER:
        period, mean, n = data[off], data[off + 1], int(data[off + 2])
        w = 2.0 * math.pi / period
        out = mean
        for k in range(n):
            out += data[off + 3 + k] * math.cos((k + 1) * w * t)
            out += data[off + 3 + n + k] * math.sin((k + 1) * w * t)
        return out
    period, n = data[off], int(data[off + 1])
    ts = off + 2
    vs = off + 2 + n
    t0 = data[ts]
    tau = t0 + ((t - t0) % period)
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if data[ts + mid] <= tau:
            lo = mid
        else:
            hi = mid
    w = (tau - data[ts + lo]) / (data[ts + hi] - data[ts + lo])
    return data[vs + lo] + w * (data[vs + hi] - data[vs + lo])


@njit(cache=True, error_model="numpy")
def conservative_ends(lo, hi, dt, dz, A, q, qh, A1, q1):
    """Replace the MacCormack flux between each end node and its neighbour by the one that closes
    the end half-cell's volume balance with the end's own flow (trapezoidal in time).

    The end state comes from the characteristic conditions; the interior from the conservative
    update. Their volume fluxes differ by O(dt dz): the correction moves that difference into the
    neighbour node, so that the vessel's volume (trapezoidal rule) changes exactly by the end flows,
    which junctions balance and boundaries report.
    """
    f_half = 0.5 * (q[lo + 1] + qh[lo])
    f_star = 0.5 * (q[lo] + q1[lo]) - 0.5 * dz * (A1[lo] - A[lo]) / dt
    A1[lo + 1] += dt / dz * (f_star - f_half)
    f_half = 0.5 * (q[hi - 1] + qh[hi - 2])
    f_star = 0.5 * (q[hi - 1] + q1[hi - 1]) + 0.5 * dz * (A1[hi - 1] - A[hi - 1]) / dt
    A1[hi - 2] -= dt / dz * (f_star - f_half)


@njit(cache=True, error_model="numpy")
def _stop(info, fval, code, vessel, node, t_at, value, t):
    """Record why the loop stops (status, vessel, node, time, value) and return the last good time."""
    info[I_STATUS] = code
    info[I_VESSEL] = vessel
    info[I_NODE] = node
    fval[F_TIME] = t_at
    fval[F_VALUE] = value
    return t


@njit(cache=True, error_model="numpy")
def _end(off, v, side):
    if side == 0:
        return off[v], off[v] + 1
    return off[v + 1] - 1, off[v + 1] - 2


@njit(cache=True, error_model="numpy")
def advance(off, dz, laws, par, tab, A, q, p, dpdA, Ah, qh, ph, dpdAh, A1, q1,
            bc_kind, bc_vessel, bc_side, bc_par, bc_state, bc_sig_kind, bc_sig_off, sig_data, bc_vol,
            j_off, j_vessel, j_side, j_dx, rho, deltas, frics, cfl, dt_fixed, passes, t, t_stop, max_steps,
            info, fval, probe_i, probe_w, out_t, out_rows, out_k):
    """Advance the network from t until t >= t_stop, reporting in ``info``/``fval`` (see the module
    docstring); returns the new time.

    Steps are never shortened to meet output times: the probes (nodes ``probe_i``, ``probe_i + 1``
    with weights ``probe_w``) are interpolated linearly in time between the two steps around each
    output time ``out_t[k]`` into ``out_rows[k]``; ``out_k[0]`` is the next row to fill.
    """
    nv = len(dz)
    nb = len(bc_kind)
    nj = len(j_off) - 1
    mmax = 1
    for k in range(nj):
        mmax = max(mmax, j_off[k + 1] - j_off[k])
    work = np.empty((7, 2 * mmax + 1))
    Jw = np.empty((2 * mmax, 2 * mmax))
    xj = np.empty(2 * mmax)
    lk = np.empty((mmax, 2))
    dwj = np.empty(mmax)
    cA = np.empty(mmax)
    nodes = np.empty(mmax, dtype=np.int64)
    signs = np.empty(mmax)
    jl = np.empty(mmax, dtype=np.int64)
    steps = 0
    npr = len(probe_i)
    before = np.empty(3 * npr)
    after = np.empty(3 * npr)
    _sample(probe_i, probe_w, p, q, A, before)
    rate = 0.0
    for v in range(nv):
        rate = max(rate, cfl_rate(A, q, dpdA, off[v], off[v + 1], dz[v], rho, deltas[v]))
    while t < t_stop and steps < max_steps:
        # -- time step from the CFL condition (or check a fixed one) --------------------------------
        if dt_fixed > 0.0:
            dt = dt_fixed
            if dt * rate > 1.0:
                info[I_STATUS] = CFL
                fval[F_TIME] = t
                fval[F_VALUE] = dt * rate
                return t
        else:
            dt = cfl / rate
        t_new = t + dt
        fval[F_DT_MIN] = min(fval[F_DT_MIN], dt)
        fval[F_DT_MAX] = max(fval[F_DT_MAX], dt)
        # -- predict-correct the interior -------------------------------------------------------------
        for v in range(nv):
            maccormack_interior(laws[v], par, tab, off[v], off[v + 1], dt, dz[v], rho, deltas[v],
                                frics[v], A, q, p, Ah, qh, ph, dpdAh, A1, q1)
        # -- apply the boundary conditions ------------------------------------------------------------
        # Linearised characteristics (Eqs. 9.38-9.39) first about the state at t^n, then, for
        # ``passes`` = 2, about the mean of t^n and that first estimate (the mean-value point of
        # Eq. 9.25), which makes the end update second order in time.
        for b in range(nb):
            v = bc_vessel[b]
            side = bc_side[b]
            i, nbr = _end(off, v, side)
            g = signal_value(bc_sig_kind[b], sig_data, bc_sig_off[b], t_new)
            Al, ql, dl = A[i], q[i], dpdA[i]
            for it in range(passes):
                dw_out, Z1, Z2, lam1, lam2 = outgoing_increment(side, i, nbr, dt, dz[v], A, q, p, Al, ql,
                                                                dl, rho, deltas[v], frics[v])
                if lam2 >= 0.0 or lam1 <= 0.0:
                    return _stop(info, fval, SUPERSONIC, v, i - off[v], t, 0.0, t)
                dw_in = incoming_increment(bc_kind[b], side, bc_par[b], bc_state[b], g, dt, p[i], q[i],
                                           Z1, Z2, dw_out)
                w1 = dw_in if side == 0 else dw_out
                w2 = dw_out if side == 0 else dw_in
                p_new = p[i] + Z1 * w1 - Z2 * w2  # du = R dw, Eq. 9.39
                q1[i] = q[i] + w1 + w2
                A1[i] = area_from_pressure(laws[v], par, i, tab, p_new, A[i])
                if A1[i] <= 0.0:
                    return _stop(info, fval, INVERSION, v, i - off[v], t_new, p_new, t)
                Al = 0.5 * (A[i] + A1[i])
                ql = 0.5 * (q[i] + q1[i])
                dl = pressure(laws[v], par, i, tab, Al)[1]
            sgn = 1.0 if side == 0 else -1.0
            qin_old = sgn * q[i]
            qin_new = sgn * q1[i]
            commit_state(bc_kind[b], bc_par[b], bc_state[b], g, dt, -qin_old, -qin_new,
                         2.0 * Z1 * Z2 / (Z1 + Z2))
            bc_vol[b, 0] += 0.5 * dt * (qin_old + qin_new)
            bc_vol[b, 1] += 0.5 * dt * (max(qin_old, 0.0) + max(qin_new, 0.0))
            bc_vol[b, 2] += 0.5 * dt * (max(-qin_old, 0.0) + max(-qin_new, 0.0))
        # -- connect the junctions --------------------------------------------------------------------
        for k in range(nj):
            m = j_off[k + 1] - j_off[k]
            for it in range(passes):
                for j in range(m):
                    v = j_vessel[j_off[k] + j]
                    side = j_side[j_off[k] + j]
                    i, nbr = _end(off, v, side)
                    if it == 0:  # guess: the last step's change, extrapolated
                        Al, ql, dl = A[i], q[i], dpdA[i]
                        e = j_off[k] + j
                        xj[j] = A[i] + j_dx[e, 0] * dt / j_dx[e, 2] if j_dx[e, 2] > 0.0 else A[i]
                        xj[m + j] = q[i] + j_dx[e, 1] * dt / j_dx[e, 2] if j_dx[e, 2] > 0.0 else q[i]
                    else:
                        Al = 0.5 * (A[i] + xj[j])
                        ql = 0.5 * (q[i] + xj[m + j])
                        dl = pressure(laws[v], par, i, tab, Al)[1]
                    dw_out, Z1, Z2, lam1, lam2 = outgoing_increment(side, i, nbr, dt, dz[v], A, q, p, Al,
                                                                    ql, dl, rho, deltas[v], frics[v])
                    if lam2 >= 0.0 or lam1 <= 0.0:
                        return _stop(info, fval, SUPERSONIC, v, i - off[v], t, 0.0, t)
                    nodes[j] = i
                    jl[j] = laws[v]
                    signs[j] = 1.0 if side == 1 else -1.0
                    dwj[j] = dw_out
                    if side == 0:
                        lk[j, 0] = -1.0 / (Z1 + Z2)
                        lk[j, 1] = Z1 / (Z1 + Z2)
                    else:
                        lk[j, 0] = 1.0 / (Z1 + Z2)
                        lk[j, 1] = Z2 / (Z1 + Z2)
                    cA[j] = A[i] * math.sqrt(A[i] * dpdA[i] / rho)  # c A, the flow scale
                conv, its, res = solve_junction(m, nodes[:m], signs[:m], jl[:m], par, tab, rho, A, q, p,
                                                lk, dwj, cA, xj, work, Jw)
                info[I_JUNCTION_ITERS] = max(info[I_JUNCTION_ITERS], its)
                fval[F_JUNCTION_RESIDUAL] = max(fval[F_JUNCTION_RESIDUAL], res)
                if not conv:
                    info[I_STATUS] = JUNCTION
                    info[I_JUNCTION] = k
                    fval[F_TIME] = t_new
                    fval[F_VALUE] = res
                    return t
            for j in range(m):
                A1[nodes[j]] = xj[j]
                q1[nodes[j]] = xj[m + j]
                e = j_off[k] + j
                j_dx[e, 0] = xj[j] - A[nodes[j]]
                j_dx[e, 1] = xj[m + j] - q[nodes[j]]
                j_dx[e, 2] = dt
        # -- make the end faces conservative --------------------------------------------------------------
        for v in range(nv):
            conservative_ends(off[v], off[v + 1], dt, dz[v], A, q, qh, A1, q1)
        # -- accept the step (the stability watch) ------------------------------------------------------
        for v in range(nv):
            if not (A1[off[v]] > 0.0 and A1[off[v + 1] - 1] > 0.0):
                bad = off[v] if not A1[off[v]] > 0.0 else off[v + 1] - 1
                return _stop(info, fval, NAN_OR_AREA, v, bad - off[v], t_new, A1[bad], t)
        rate = 0.0
        for v in range(nv):
            r, bad = accept_vessel(laws[v], par, tab, A, q, p, dpdA, A1, q1, off[v], off[v + 1], dz[v],
                                   rho, deltas[v])
            if bad >= 0:  # the state is now partly updated: report, the run stops here
                return _stop(info, fval, NAN_OR_AREA, v, bad - off[v], t_new, A1[bad], t)
            rate = max(rate, r)
        _sample(probe_i, probe_w, p, q, A, after)
        k = out_k[0]
        while k < len(out_t) and out_t[k] <= t_new:
            w = (out_t[k] - t) / dt
            for c in range(3 * npr):
                out_rows[k, c] = (1.0 - w) * before[c] + w * after[c]
            k += 1
        out_k[0] = k
        for c in range(3 * npr):
            before[c] = after[c]
        t = t_new
        steps += 1
        info[I_STEPS] += 1
    return t


@njit(cache=True, error_model="numpy")
def _sample(probe_i, probe_w, p, q, A, out):
    for j in range(len(probe_i)):
        i = probe_i[j]
        w = probe_w[j]
        out[3 * j] = (1.0 - w) * p[i] + w * p[i + 1]
        out[3 * j + 1] = (1.0 - w) * q[i] + w * q[i + 1]
        out[3 * j + 2] = (1.0 - w) * A[i] + w * A[i + 1]


@njit(cache=True, error_model="numpy")
def characteristic_impedances(A, q, dpdA, rho, delta, nodes):
    """Z1, Z2 (Eq. 9.17) at the given nodes (for analysis and tests)."""
    out = np.empty((len(nodes), 2))
    for k in range(len(nodes)):
        i = nodes[k]
        _, _, Z1, Z2 = characteristics(A[i], q[i], dpdA[i], rho, delta)
        out[k, 0] = Z1
        out[k, 1] = Z2
    return out
