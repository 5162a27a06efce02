"""A linear interface problem ``x = A x + b(t)`` as two black-box solvers, with its direct solution.

The "fluid" gives ``y = A x`` (block ``"traction"``), the "solid" ``x = y + b(t)`` (block
``"displacement"``), so that ``S(F(x)) = A x + b(t)`` and the coupled solution is
``x = (I - A)^-1 b(t)`` (:func:`direct`, numpy.linalg.solve: the independent reference).
``A = Q diag(lam) Q^T`` with a random orthogonal ``Q`` and chosen eigenvalues ``lam``: Gauss-Seidel
(``omega = 1``) converges iff every ``|lam| < 1``; relaxation ``omega`` iff every
``|1 + omega (lam - 1)| < 1``.
"""

from __future__ import annotations

import numpy as np

from venosus.coupling import Interface


def matrix(lam, seed: int = 0) -> np.ndarray:
    """``Q diag(lam) Q^T`` with a random orthogonal ``Q`` (QR of a Gaussian matrix)."""
    lam = np.asarray(lam, dtype=float)
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(lam.size, lam.size)))
    return q @ np.diag(lam) @ q.T


def forcing(n: int, seed: int = 1):
    """``b(t) = b0 + b1 t + b2 t^2`` with random coefficients (a smooth time dependence)."""
    b0, b1, b2 = np.random.default_rng(seed).normal(size=(3, n))
    return lambda t: b0 + b1 * t + b2 * t * t


def direct(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The coupled solution ``(I - A)^-1 b`` by numpy.linalg.solve."""
    return np.linalg.solve(np.eye(A.shape[0]) - A, b)


class LinearFluid:
    """``y = A x``: takes ``{"displacement": (n,)}``, gives ``{"traction": (n,)}``."""

    def __init__(self, A: np.ndarray):
        self.A = np.asarray(A, dtype=float)
        self.solves = 0

    def initialise(self):
        self.solves = 0

    def output(self):
        return Interface({"traction": np.zeros(self.A.shape[0])})

    def initialise_step(self, t):
        self.t = t

    def solve(self, x):
        self.solves += 1
        return Interface({"traction": self.A @ x["displacement"]})

    def finalise_step(self):
        pass

    def save_checkpoint(self):
        return {"solves": self.solves}

    def restore_checkpoint(self, state):
        self.solves = state["solves"]

    def finalise(self):
        pass


class LinearSolid:
    """``x = y + b(t)``: takes ``{"traction": (n,)}``, gives ``{"displacement": (n,)}``."""

    def __init__(self, b, n: int):
        if not callable(b):
            const = np.asarray(b, dtype=float)
            b = lambda t: const
        self.b = b
        self.n = n
        self.t = 0.0

    def initialise(self):
        self.t = 0.0

    def output(self):
        return Interface({"displacement": np.zeros(self.n)})

    def initialise_step(self, t):
        self.t = t

    def solve(self, y):
        return Interface({"displacement": y["traction"] + self.b(self.t)})

    def finalise_step(self):
        pass

    def save_checkpoint(self):
        return {"t": self.t}

    def restore_checkpoint(self, state):
        self.t = state["t"]

    def finalise(self):
        pass
