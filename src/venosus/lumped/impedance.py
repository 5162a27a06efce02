"""Characteristic impedance of a vessel, the element that joins a lumped block to a 1D or 3D vessel.

``Zc = rho c / A`` (Eq. 8.16 and, evaluated at each FSI iteration, Eq. 8.25; Eq. 9.19 for zero Mach
number, where also ``Zc = 1 / (C' c)`` with the area compliance per unit length ``C' = dA/dp``,
Eq. 9.8). In the 3D model ``c = c(P*)`` is the pressure-dependent (Bramwell-Hill) wave speed and ``A``
the current interface area ``A**`` (Eq. 8.18); this function takes their current values, so the
caller evaluates ``c(P*)`` and passes it in.
"""

from __future__ import annotations

import numpy as np

from venosus.errors import InputError


def characteristic_impedance(rho, c, A):
    """Characteristic impedance ``Zc = rho c / A`` in Pa s/m^3 (Eqs. 8.16, 8.25, 9.19).

    Parameters
    ----------
    rho : fluid density, kg/m^3 (> 0)
    c : pulse-wave speed, m/s (> 0)
    A : lumen cross-sectional area, m^2 (> 0)

    Scalars give a float; arrays broadcast. Raises :class:`InputError` for non-positive or
    non-finite input.
    """
    out = []
    for name, value, unit in (("rho", rho, "kg/m^3"), ("c", c, "m/s"), ("A", A, "m^2")):
        arr = np.asarray(value, dtype=float)
        if not np.all(np.isfinite(arr)) or np.any(arr <= 0.0):
            raise InputError(f"characteristic impedance: {name} = {value!r} {unit}: expected finite values > 0")
        out.append(arr)
    z = out[0] * out[1] / out[2]
    return float(z) if z.ndim == 0 else z


def characteristic_impedance_from_compliance(C_area, c):
    """``Zc = 1 / (C' c)`` (Eq. 9.19) from the area compliance per unit length ``C' = dA/dp`` (m^2/Pa)
    and the wave speed ``c`` (m/s). Equal to ``rho c / A`` when ``c^2 = A / (rho C')`` (Eq. 9.15a, M = 0)."""
    Ca = np.asarray(C_area, dtype=float)
    cc = np.asarray(c, dtype=float)
    if not (np.all(np.isfinite(Ca)) and np.all(Ca > 0) and np.all(np.isfinite(cc)) and np.all(cc > 0)):
        raise InputError(f"characteristic impedance: C' = {C_area!r} m^2/Pa, c = {c!r} m/s: expected finite values > 0")
    z = 1.0 / (Ca * cc)
    return float(z) if z.ndim == 0 else z
