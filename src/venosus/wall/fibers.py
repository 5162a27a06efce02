"""Discrete collagen-fiber distributions in the (theta, z) plane of the vessel wall (Eqs. 7.17, 7.25).

A family j has the reference direction a0j = cos(gamma_j) E_theta + sin(gamma_j) E_z (Eq. 7.17), the
angle gamma_j measured from the circumferential axis. The weights phi_j follow the normal-type
distribution of Eq. 7.25, phi_j = A exp[(cos(2(gamma_j - alpha)) + 1) / beta], normalised to sum 1.

Two decisions (NOTES.md item 2):

* beta enters the exponent in **radians** (10 deg = 0.1745); with beta = 10 the weights would be
  almost uniform and alpha would have no effect (see :func:`dispersion_weights` with ``beta=10``).
* the distribution is **mirrored**: the weights of the families at +alpha and -alpha are added, so
  the distribution is symmetric about both the circumferential and the axial axes (Fig. 7.3), which
  cos(2(gamma - alpha)) alone is not for alpha != 0. The mirrored distribution also makes the
  theta-z shear stress of an inflated tube vanish exactly, so the tube problem stays axisymmetric
  without torsion.

All functions are complex-safe (complex-step derivatives with respect to alpha work).
"""

from __future__ import annotations

import numpy as np

from venosus.errors import InputError


def family_angles(N: int = 180) -> np.ndarray:
    """Fiber angles gamma_j = -90 + 180 j / N deg, j = 1..N, in radians.

    N = 180 gives the thesis' gamma_j = {-89, -88, ..., 89, 90} deg (Sec. 7.2.7).
    """
    if int(N) != N or N < 1:
        raise InputError(f"number of fiber families N: expected a positive integer, got {N!r}")
    j = np.arange(1, int(N) + 1)
    return np.deg2rad(-90.0 + 180.0 * j / int(N))


def dispersion_weights(alpha, beta, N: int = 180, mirrored: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Angles (rad) and normalised weights of the N fiber families of Eq. 7.25.

    ``alpha``: main fiber angle (rad), ``beta``: dispersion (rad, in the exponent). With
    ``mirrored`` the families at +alpha and -alpha are superposed (NOTES.md item 2). The exponent is
    shifted by its maximum before exponentiation (the scale factor A absorbs it), so small beta does
    not overflow.
    """
    if not np.real(beta) > 0:
        raise InputError(f"fiber dispersion beta: expected > 0 (radians), got {beta!r}")
    gamma = family_angles(N)
    e_plus = (np.cos(2.0 * (gamma - alpha)) + 1.0) / beta
    if mirrored:
        e_minus = (np.cos(2.0 * (gamma + alpha)) + 1.0) / beta
        shift = max(np.max(np.real(e_plus)), np.max(np.real(e_minus)))
        w = np.exp(e_plus - shift) + np.exp(e_minus - shift)
    else:
        shift = np.max(np.real(e_plus))
        w = np.exp(e_plus - shift)
    return gamma, w / np.sum(w)


def directions(gamma) -> np.ndarray:
    """Unit reference vectors a0j (N, 3) in the cylindrical basis (E_R, E_Theta, E_Z), Eq. 7.17."""
    gamma = np.asarray(gamma)
    return np.stack([np.zeros_like(gamma), np.cos(gamma), np.sin(gamma)], axis=-1)
