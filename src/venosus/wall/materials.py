"""Hyperelastic strain energies of the vein wall as small frozen objects of C (FElupe style).

Every material is ``W = U(J) + psi_iso(I1*) + sum_j phi_j psi_f(I4j*)`` and offers

* ``energy(C)``, ``stress(C, q=0)`` (2nd Piola-Kirchhoff S = 2 dW/dC, Eq. 6.12 / 7.26) and
  ``tangent(C)`` (4 d2W/dCdC = 2 dS/dC) on stacks of 3x3 tensors ``(..., 3, 3)``;
* the same on principal (diagonal) C, ``c = (C_rr, C_tt, C_zz)`` with shape ``(..., 3)``, used by
  the tube solvers: ``energy_principal``, ``dW_principal`` (dW/dc_i), ``d2W_principal`` and
  ``cauchy_principal`` (sigma_ii = 2 c_i dW/dc_i / J).

Two regimes, chosen by ``kappa``:

* ``kappa=None`` (incompressible, Eqs. 6.8-6.15): plain invariants I1 = tr C, I4j = a0j.C a0j; the
  hydrostatic part is the Lagrange multiplier q (``stress(C, q)`` returns 2 dpsi/dC - q J C^-1);
* ``kappa`` given (nearly incompressible, Eqs. 7.15-7.28): isochoric invariants J^(-2/3) I1,
  J^(-2/3) I4j and the penalty U(J) = kappa/2 (J-1)^2 (Eq. 7.22).

At J = 1 both give the same stress up to a hydrostatic term, so stress differences agree.
``tangent`` and ``d2W_principal`` use complex-step differentiation of the analytic stress (exact to
rounding); every function here is complex-safe for that reason.

Models: :class:`NeoHooke` (c1 (I1-3)), :class:`IsoExp` (Eq. 6.8 / 8.12), :class:`FiberFamilies`
(Eq. 7.24 with given angles and weights), :class:`FiberDispersion` (Eqs. 7.16-7.25, N families), and
:func:`hgo` (two families at +/- alpha).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from venosus.wall.fibers import directions, dispersion_weights

_H = 1e-30  # complex step


def _dot(f, v):
    """f @ v over the last axis; split for complex f (mixed complex/real matmul is slow)."""
    if np.iscomplexobj(f) and not np.iscomplexobj(v):
        return f.real @ v + 1j * (f.imag @ v)
    return f @ v


@dataclass(frozen=True)
class Material:
    """Base class: isotropic part psi_iso(I1), optional fibers, optional penalty kappa."""

    kappa: float | None = field(default=None, kw_only=True)

    # -- parts supplied by the subclasses -------------------------------------------------------
    def _iso(self, x):
        """psi_iso and dpsi_iso/dI1 at x = I1 - 3."""
        raise NotImplementedError

    def _fibers(self):
        """(angles (N,), weights (N,), k1, k2) or None for an isotropic material."""
        return None

    # -- helpers ---------------------------------------------------------------------------------
    @property
    def incompressible(self) -> bool:
        return self.kappa is None

    def incompressible_limit(self) -> Material:
        """The same energy with kappa -> infinity (Lagrange multiplier instead of penalty)."""
        return dataclasses.replace(self, kappa=None)

    def params(self) -> dict:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.init}

    def _fib_terms(self, I4):
        """Fiber energy k1/(2 k2) (exp(k2 (I4-1)^2) - 1) (Eq. 7.24) and its derivative."""
        fib = self._fibers()
        k1, k2 = fib[2], fib[3]
        x = I4 - 1.0
        if k2 == 0:
            return 0.5 * k1 * x * x, k1 * x
        return k1 / (2.0 * k2) * np.expm1(k2 * x * x), self._fib_d(I4)

    def _fib_d(self, I4):
        fib = self._fibers()
        x = I4 - 1.0
        return fib[2] * x * np.exp(fib[3] * x * x)

    # -- principal (diagonal C) interface --------------------------------------------------------
    def _principal_parts(self, c):
        c = np.asarray(c)
        I1 = c[..., 0] + c[..., 1] + c[..., 2]
        fib = self._fibers()
        I4 = None
        if fib is not None:
            cos2, sin2 = np.cos(fib[0]) ** 2, np.sin(fib[0]) ** 2
            I4 = c[..., 1, None] * cos2 + c[..., 2, None] * sin2
        return c, I1, fib, I4

    def energy_principal(self, c):
        c, I1, fib, I4 = self._principal_parts(c)
        J = None if self.kappa is None else np.sqrt(c[..., 0] * c[..., 1] * c[..., 2])
        return self._energy(J, I1, fib, I4)

    def dW_principal(self, c):
        """dW/dc_i, i = r, theta, z, shape (..., 3)."""
        c, I1, fib, I4 = self._principal_parts(c)
        one = np.ones(c.shape[:-1] + (3,))
        if self.kappa is None:
            s, J = 1.0, 1.0
        else:
            J = np.sqrt(c[..., 0] * c[..., 1] * c[..., 2])
            s = J ** (-2.0 / 3.0)
        psi1 = self._iso(s * I1 - 3.0)[1]
        if self.kappa is None:
            d = psi1[..., None] * one
        else:
            d = psi1[..., None] * s[..., None] * (one - I1[..., None] / (3.0 * c))
            d = d + (self.kappa * (J - 1.0) * J)[..., None] / (2.0 * c)
        if fib is not None:
            f1 = self._fib_d(np.asarray(s)[..., None] * I4)  # (..., N), weights applied in the products below
            cos2, sin2 = np.cos(fib[0]) ** 2, np.sin(fib[0]) ** 2
            g = np.stack([np.zeros(c.shape[:-1]), _dot(f1, fib[1] * cos2), _dot(f1, fib[1] * sin2)], -1)
            if self.kappa is not None:
                g = s[..., None] * g - (s * _dot(f1 * I4, fib[1]))[..., None] / (3.0 * c)
            d = d + g
        return d

    def d2W_principal(self, c):
        """d2W/dc_i dc_j, shape (..., 3, 3), by complex step of :meth:`dW_principal`."""
        c = np.asarray(c, dtype=float)
        out = np.empty(c.shape + (3,))
        for k in range(3):
            ck = c.astype(complex)
            ck[..., k] += 1j * _H
            out[..., :, k] = np.imag(self.dW_principal(ck)) / _H
        return out

    def cauchy_principal(self, c):
        """Principal Cauchy stresses 2 c_i dW/dc_i / J (Eq. 7.26); for kappa=None without -q."""
        c = np.asarray(c)
        sig = 2.0 * c * self.dW_principal(c)
        if self.kappa is not None:
            sig = sig / np.sqrt(c[..., 0] * c[..., 1] * c[..., 2])[..., None]
        return sig

    # -- full tensor interface -------------------------------------------------------------------
    def _tensor_parts(self, C):
        C = np.asarray(C)
        I1 = np.trace(C, axis1=-2, axis2=-1)
        fib = self._fibers()
        a = aa = I4 = None
        if fib is not None:
            a = directions(fib[0])
            aa = np.einsum("ni,nj->nij", a, a)
            I4 = np.einsum("...ij,nij->...n", C, aa)
        return C, I1, fib, aa, I4

    def energy(self, C):
        C, I1, fib, aa, I4 = self._tensor_parts(C)
        return self._energy(None if self.kappa is None else np.sqrt(np.linalg.det(C)), I1, fib, I4)

    def _energy(self, J, I1, fib, I4):
        """W from J (None: incompressible), I1 and the fiber invariants: penalty + isochoric parts."""
        if J is None:
            s, W = 1.0, 0.0
        else:
            s = J ** (-2.0 / 3.0)
            W = 0.5 * self.kappa * (J - 1.0) ** 2
        W = W + self._iso(s * I1 - 3.0)[0]
        if fib is not None:
            W = W + np.sum(fib[1] * self._fib_terms(np.asarray(s)[..., None] * I4)[0], axis=-1)
        return W

    def stress(self, C, q=0.0):
        """Second Piola-Kirchhoff stress S = 2 dW/dC (Eqs. 6.13, 7.26); minus q J C^-1 if given."""
        C, I1, fib, aa, I4 = self._tensor_parts(C)
        eye = np.eye(3)
        Cinv = np.linalg.inv(C)
        J = np.sqrt(np.linalg.det(C))
        s = 1.0 if self.kappa is None else J ** (-2.0 / 3.0)
        psi1 = self._iso(s * I1 - 3.0)[1][..., None, None]
        if self.kappa is None:
            S = 2.0 * psi1 * eye
        else:
            sc = s[..., None, None]
            S = 2.0 * sc * psi1 * (eye - I1[..., None, None] / 3.0 * Cinv)
            S = S + (self.kappa * (J - 1.0) * J)[..., None, None] * Cinv
        if fib is not None:
            f1 = fib[1] * self._fib_d(np.asarray(s)[..., None] * I4)
            if self.kappa is None:
                S = S + 2.0 * np.einsum("...n,nij->...ij", f1, aa)
            else:
                A = np.einsum("...n,nij->...ij", f1, aa) - np.sum(f1 * I4, -1)[..., None, None] / 3.0 * Cinv
                S = S + 2.0 * s[..., None, None] * A
        return S - np.asarray(q)[..., None, None] * J[..., None, None] * Cinv

    def tangent(self, C):
        """Material tangent 2 dS/dC = 4 d2W/dCdC (..., 3, 3, 3, 3), symmetric C perturbations."""
        C = np.asarray(C, dtype=float)
        out = np.empty(C.shape + (3, 3))
        for k in range(3):
            for m in range(k, 3):
                E = np.zeros((3, 3), dtype=complex)
                E[k, m] = E[m, k] = 1j * _H if k == m else 0.5j * _H
                dS = np.imag(self.stress(C + E)) / _H
                out[..., k, m] = out[..., m, k] = 2.0 * dS
        return out


@dataclass(frozen=True)
class NeoHooke(Material):
    """psi = c1 (I1 - 3), shear modulus mu = 2 c1 (Eq. 7.23)."""

    c1: float = 1.0

    def _iso(self, x):
        return self.c1 * x, self.c1 + 0.0 * x


@dataclass(frozen=True)
class IsoExp(Material):
    """psi = a1 (I1-3) + a2 (exp(a3 (I1-3)^2) - 1) (Eqs. 6.8, 6.14).

    Eq. 8.12 writes the same energy as c1 (I1-3) + k1/(2 k2) (exp(k2 (I1-3)^2) - 1):
    a1 = c1, a2 = k1 / (2 k2), a3 = k2; use :meth:`from_ck`.
    """

    a1: float = 1.0
    a2: float = 0.0
    a3: float = 0.0

    @classmethod
    def from_ck(cls, c1: float, k1: float, k2: float, kappa: float | None = None) -> IsoExp:
        return cls(a1=c1, a2=k1 / (2.0 * k2), a3=k2, kappa=kappa)

    def _iso(self, x):
        e = np.exp(self.a3 * x * x)
        return self.a1 * x + self.a2 * np.expm1(self.a3 * x * x), self.a1 + 2.0 * self.a2 * self.a3 * x * e


@dataclass(frozen=True)
class FiberFamilies(Material):
    """Neo-Hookean matrix plus fiber families with given angles (rad) and weights (Eqs. 7.23-7.24)."""

    c1: float = 1.0
    k1: float = 0.0
    k2: float = 0.0
    angles: tuple = ()
    weights: tuple = ()

    def _iso(self, x):
        return self.c1 * x, self.c1 + 0.0 * x

    def _fibers(self):
        return np.asarray(self.angles), np.asarray(self.weights), self.k1, self.k2


@dataclass(frozen=True)
class FiberDispersion(Material):
    """UV&WJ model, Eqs. 7.16-7.25: c1, k1, k2, main angle alpha and dispersion beta (both rad),
    N discrete families on gamma_j = -90 + 180 j/N deg, mirrored weights (NOTES.md item 2)."""

    c1: float = 1.0
    k1: float = 0.0
    k2: float = 0.0
    alpha: float = 0.0
    beta: float = math.radians(10.0)
    N: int = 180
    mirrored: bool = True
    _dist: tuple = field(init=False, repr=False, compare=False, default=())

    def __post_init__(self):
        object.__setattr__(self, "_dist", dispersion_weights(self.alpha, self.beta, self.N, self.mirrored))

    def _iso(self, x):
        return self.c1 * x, self.c1 + 0.0 * x

    def _fibers(self):
        return self._dist[0], self._dist[1], self.k1, self.k2


def hgo(c1: float, k1: float, k2: float, alpha: float, kappa: float | None = None) -> FiberFamilies:
    """Holzapfel-Gasser-Ogden: two families at +/- alpha (rad), each with weight 1 (standard HGO).

    Equals :class:`FiberDispersion` with two families of weight 1/2 each and 2 k1.
    """
    return FiberFamilies(c1=c1, k1=k1, k2=k2, angles=(alpha, -alpha), weights=(1.0, 1.0), kappa=kappa)
