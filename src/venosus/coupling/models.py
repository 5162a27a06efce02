"""Jacobian models of the quasi-Newton coupling, kept apart from the iteration that uses them.

:class:`LeastSquaresModel` is the model of IQN-ILS (Interface Quasi-Newton with an approximation for
the Inverse of the Jacobian from a Least-Squares model, Degroote et al. 2009, the thesis' ref. [39]),
which gives the product ``(R'^k)^-1 (-R^k)`` of Eq. 3.24 without forming a matrix.

Each coupling iteration ``k`` gives the residual ``r^k = xt^k - x^k`` (Eq. 3.23) and the solvers'
output ``xt^k = S(F(x^k))``. Their differences to the previous iteration are stored as columns::

    V = [dr^{k-1}, ..., dr^0]      dr^i  = r^{i+1}  - r^i
    W = [dxt^{k-1}, ..., dxt^0]    dxt^i = xt^{i+1} - xt^i

newest first. For a wanted change ``dr`` of the residual the model takes the least-squares
combination ``c = argmin ||V c - dr||`` and predicts the change of the output ``dxt = W c``. With
``dr = -r^k`` (a zero residual) the quasi-Newton step of Eq. 3.24 is ``dx = W c + r^k``
(:class:`venosus.coupling.algorithms.IQNILS`).

``c`` comes from an economy QR decomposition ``V = Q R`` (``c = R^-1 Q^T dr``). Columns that are
(nearly) linear combinations of newer ones make ``R`` singular; :func:`filtered_qr` drops them
(criterion below) and the model forgets them for good. The columns of the last ``q`` time steps are
kept and reused (``q = 0``: the model starts empty at every step).
"""

from __future__ import annotations

import copy

import numpy as np
from scipy.linalg import solve_triangular

from venosus.coupling._checks import count, positive
from venosus.errors import InputError

#: default filter threshold: a column is dropped when the part of it outside the newer columns is smaller
#: than this fraction of its length. Measured on the 1D tube (120 steps, docs/coupling.md): mean iterations
#: per step for epsilon = 1e-10 / 1e-8 / 1e-6 / 1e-4 / 1e-2: q = 5: 6.84 / 6.88 / 6.58 / 7.22 / 9.24;
#: q = 10: 5.98 / 5.27 / 5.21 / 5.90 / 7.31; q = 20: 5.97 / 5.13 / 4.77 / 5.17 / 5.95; with 1e-12 the runs
#: with q = 10 and 20 fail (nearly dependent old columns make the step wild)
EPSILON = 1e-6


def filtered_qr(v: np.ndarray, epsilon: float = EPSILON) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """Economy QR of the columns of ``v``, dropping (nearly) dependent columns.

    The columns are taken in order (newest first). ``|R_jj|`` of the QR (Householder, LAPACK) is the
    length of the part of column ``j`` outside the span of the columns before it; the first column
    with ``|R_jj| < epsilon * ||v_j||`` is dropped and the QR redone, until no column is below the
    threshold. The criterion is relative to the column's own length, so it does not depend on the
    units or the size of the interface data. Zero columns are dropped, and only the first ``n``
    (the number of rows) columns are kept.

    Args:
        v: ``(n, k)`` matrix.
        epsilon: the relative threshold, in (0, 1).

    Returns:
        ``(Q, R, kept)``: ``Q`` ``(n, p)`` with orthonormal columns, ``R`` ``(p, p)`` upper triangular
        with a positive diagonal, and the indices ``kept`` (length ``p``) of the columns of ``v`` with
        ``v[:, kept] = Q R``.
    """
    v = np.asarray(v, dtype=float)
    if v.ndim != 2:
        raise InputError(f"filtered_qr: v of shape {v.shape}: expected a 2D matrix")
    eps = positive("epsilon", epsilon)
    if eps >= 1.0:
        raise InputError(f"epsilon = {epsilon!r}: expected a number in (0, 1)")
    n, k = v.shape
    lengths = np.linalg.norm(v, axis=0) if k else np.zeros(0)
    kept = [j for j in range(k) if lengths[j] > 0.0 and np.isfinite(lengths[j])]
    while True:
        kept = kept[:n]  # at most n independent columns: the oldest go first
        if not kept:
            return np.zeros((n, 0)), np.zeros((0, 0)), []
        qmat, rmat = np.linalg.qr(v[:, kept], mode="reduced")
        diag = np.abs(np.diagonal(rmat))
        bad = np.flatnonzero(diag < eps * lengths[kept])
        if bad.size == 0:
            break
        del kept[int(bad[0])]  # the first dependent column; the QR is redone without it
    signs = np.where(np.diagonal(rmat) < 0.0, -1.0, 1.0)  # a positive diagonal, as Gram-Schmidt gives
    return qmat * signs, rmat * signs[:, None], kept


class LeastSquaresModel:
    """The IQN-ILS least-squares model of the inverse Jacobian (Eq. 3.24; Degroote et al. 2009).

    Args:
        q: number of previous time steps whose columns are reused (0: reset at every step).
        epsilon: relative filter threshold of :func:`filtered_qr`.

    Raises:
        InputError: ``q`` not an integer >= 0, ``epsilon`` not in (0, 1).
    """

    def __init__(self, q: int = 0, epsilon: float = EPSILON):
        self.q = count("q", q)
        self.epsilon = positive("epsilon", epsilon)
        if self.epsilon >= 1.0:
            raise InputError(f"epsilon = {epsilon!r}: expected a number in (0, 1)")
        self._steps: list[tuple[np.ndarray, np.ndarray]] = []  # (V, W) per step, newest step first
        self._current: tuple[np.ndarray, np.ndarray] | None = None
        self._ref: tuple[np.ndarray, np.ndarray] | None = None  # (r, xt) of the last iteration
        self._qr: tuple[np.ndarray, np.ndarray] | None = None

    # -- the columns ---------------------------------------------------------------------------
    def _blocks(self) -> list[tuple[np.ndarray, np.ndarray]]:
        return ([self._current] if self._current is not None else []) + self._steps

    def matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """``(V, W)``: the columns in use, the current step's first, then the reused steps', newest first."""
        blocks = self._blocks()
        if not blocks:
            return np.zeros((0, 0)), np.zeros((0, 0))
        return np.hstack([b[0] for b in blocks]), np.hstack([b[1] for b in blocks])

    @property
    def columns(self) -> int:
        """Number of columns in use."""
        return sum(b[0].shape[1] for b in self._blocks())

    def is_ready(self) -> bool:
        """Whether the model has a column to predict from."""
        return self.columns > 0

    def _filter(self) -> None:
        """Drop dependent columns for good (:func:`filtered_qr`) and cache ``Q, R`` for :meth:`predict`."""
        v = self.matrices()[0]
        qmat, rmat, kept = filtered_qr(v, self.epsilon)
        keep = set(kept)
        start, new = 0, []
        for bv, bw in self._blocks():
            idx = [i for i in range(bv.shape[1]) if start + i in keep]
            new.append((bv[:, idx], bw[:, idx]))
            start += bv.shape[1]
        if self._current is not None:
            self._current = new.pop(0)
        self._steps = new
        self._qr = (qmat, rmat)

    # -- the iteration -------------------------------------------------------------------------
    def initialise_step(self) -> None:
        """Start a time step: no current columns, no reference iteration."""
        self._current = None
        self._ref = None
        self._qr = None

    def add(self, r: np.ndarray, xt: np.ndarray) -> None:
        """Record iteration ``k``: the residual ``r^k`` and the output ``xt^k`` (flat vectors)."""
        r = np.array(r, dtype=float).ravel()
        xt = np.array(xt, dtype=float).ravel()
        if r.shape != xt.shape:
            raise InputError(f"LeastSquaresModel.add: r of length {r.size}, xt of length {xt.size}: expected equal")
        if self._ref is not None:
            r0, xt0 = self._ref
            if r0.shape != r.shape:
                raise InputError(f"LeastSquaresModel.add: r of length {r.size}: expected {r0.size}")
            dv, dw = (r - r0)[:, None], (xt - xt0)[:, None]
            if self._current is None:
                self._current = (dv, dw)
            else:
                self._current = (np.hstack([dv, self._current[0]]), np.hstack([dw, self._current[1]]))
            self._filter()
        self._ref = (r, xt)

    def predict(self, dr: np.ndarray) -> np.ndarray:
        """The change of the output ``W c`` for a wanted change ``dr`` of the residual, with
        ``c = argmin ||V c - dr||`` from the economy QR (``c = R^-1 Q^T dr``).

        Raises:
            InputError: the model has no column yet (:meth:`is_ready` is False), or ``dr`` has the
                wrong length.
        """
        if not self.is_ready():
            raise InputError("LeastSquaresModel.predict: the model has no columns yet: expected at least one add()"
                             " after the first iteration")
        if self._qr is None:
            self._filter()
        qmat, rmat = self._qr
        dr = np.asarray(dr, dtype=float).ravel()
        if dr.size != qmat.shape[0]:
            raise InputError(f"LeastSquaresModel.predict: dr of length {dr.size}: expected {qmat.shape[0]}")
        c = solve_triangular(rmat, qmat.T @ dr)
        return self.matrices()[1] @ c

    def finalise_step(self) -> None:
        """End the step: keep its columns for the next ``q`` steps (none when ``q = 0``)."""
        if self.q > 0 and self._current is not None and self._current[0].shape[1]:
            self._steps = [self._current] + self._steps
        self._steps = self._steps[: self.q]
        self._current = None
        self._ref = None
        self._qr = None

    # -- restart -------------------------------------------------------------------------------
    def save_checkpoint(self) -> dict:
        """The reused columns (a deep copy; between steps there is no current column)."""
        return {"steps": copy.deepcopy(self._steps)}

    def restore_checkpoint(self, state: dict) -> None:
        """Continue from :meth:`save_checkpoint`'s ``state``."""
        self._steps = copy.deepcopy(state["steps"])
        self.initialise_step()
