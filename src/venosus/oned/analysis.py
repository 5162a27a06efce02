"""Wave analysis of 1D results: characteristic impedances, wave separation, reflection coefficients.

- :func:`impedances`: Z1, Z2 of Eq. 9.17 (both equal rho c / A at zero Mach number, Eq. 9.19).
- :func:`separate_waves`: forward and backward parts of pressure and flow (Eqs. 9.27-9.30), by
  accumulating the increments dw = L du (Eq. 9.25) with L linearised at each sample.
- :func:`junction_reflection`: linear reflection and transmission coefficients of a junction for a
  wave arriving along any one of its vessels (Eq. 9.67 generalised to any number of ends, Eq. 9.35).
- Windkessel input impedance (Eq. 9.64) is :meth:`venosus.lumped.Windkessel3.input_impedance`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def impedances(A, q, dp_dA, rho: float, delta: float = 1.0):
    """Z1 = 1/(C lambda1), Z2 = -1/(C lambda2) (Eq. 9.17) with C = dA/dp (Eq. 9.8)."""
    A, q, dp_dA = (np.asarray(x, dtype=float) for x in (A, q, dp_dA))
    C = 1.0 / dp_dA
    c = np.sqrt(A / (rho * C))
    v = q / A
    cp = c * np.sqrt(1.0 + delta * (delta - 1.0) * (v / c) ** 2)
    return 1.0 / (C * (delta * v + cp)), -1.0 / (C * (delta * v - cp))


def characteristic_impedance(A, dp_dA, rho: float):
    """Zc = rho c / A (Eq. 9.19)."""
    A = np.asarray(A, dtype=float)
    return rho * np.sqrt(A * np.asarray(dp_dA) / rho) / A


@dataclass(frozen=True)
class SeparatedWaves:
    """Forward (1) and backward (2) parts of the pressure and flow changes from the first sample."""

    p_forward: np.ndarray
    p_backward: np.ndarray
    q_forward: np.ndarray
    q_backward: np.ndarray


def separate_waves(p, q, A, dp_dA, rho: float, delta: float = 1.0) -> SeparatedWaves:
    """Split a pressure/flow history at one point into forward and backward waves (Eqs. 9.27-9.30).

    dp = Z1 dw1 - Z2 dw2 = dp1 + dp2 and dq = dw1 + dw2 = dq1 + dq2, with Z1, Z2 at the mean of
    consecutive samples (the mean-value point of Eq. 9.25).
    """
    p, q, A, dp_dA = (np.asarray(x, dtype=float) for x in (p, q, A, dp_dA))
    Z1, Z2 = impedances(0.5 * (A[1:] + A[:-1]), 0.5 * (q[1:] + q[:-1]), 0.5 * (dp_dA[1:] + dp_dA[:-1]),
                        rho, delta)
    dp, dq = np.diff(p), np.diff(q)
    dw1 = (dp + Z2 * dq) / (Z1 + Z2)
    dw2 = (Z1 * dq - dp) / (Z1 + Z2)

    def cum(x):
        return np.concatenate([[0.0], np.cumsum(x)])

    return SeparatedWaves(cum(Z1 * dw1), cum(-Z2 * dw2), cum(dw1), cum(dw2))


def junction_reflection(zc, arriving: int = 0) -> tuple[float, float]:
    """(Gamma, T) for a wave arriving along end ``arriving`` of a junction of ends with impedances zc.

    Gamma = (Y_k - sum_{j != k} Y_j) / sum_j Y_j with Y = 1/Zc (Eq. 9.67) and T = 1 + Gamma (Eq. 9.35).
    """
    y = 1.0 / np.asarray(zc, dtype=float)
    gamma = float((2.0 * y[arriving] - y.sum()) / y.sum())
    return gamma, 1.0 + gamma
