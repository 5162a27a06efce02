"""Unloaded tube geometry for a fit: Ri from the data (Sec. 6.2.1) and the wall thickness.

Ri, when not given, is the radius at the data point of (near) zero pressure: the point of lowest
pressure, which must be at most ``zero_tol`` (1 mmHg; the thesis' unloaded states were at about
0.7 mmHg). With ``subtract_offset`` that small pressure is subtracted from all points first, as in
Sec. 6.2.1. The thickness comes from exactly one of H, Ro, the ratio Ri/H (7.0 IUV, 6.7 DV) or the
unloaded wall area A0 = pi (Ro^2 - Ri^2) (Table 7.1); options override file metadata.
"""

from __future__ import annotations

import numpy as np

from venosus.errors import InputError
from venosus.fitting.data import InflationData
from venosus.units import MMHG
from venosus.wall.tube import TubeGeometry


def subtract_unloaded_offset(data: InflationData) -> InflationData:
    """The same data with the lowest pressure subtracted from every point (Sec. 6.2.1)."""
    new = data.subset(np.arange(data.n))
    object.__setattr__(new, "p", data.p - float(np.min(data.p)))
    return new


def unloaded_radius(data: InflationData, Ri: float | None = None, zero_tol: float = 1.0 * MMHG) -> float:
    """Given Ri, metadata Ri, or the radius at the lowest (<= zero_tol) pressure."""
    if Ri is not None:
        if not Ri > 0:
            raise InputError(f"--Ri {Ri!r}: expected a positive radius in m")
        return float(Ri)
    if "Ri" in data.meta:
        return float(data.meta["Ri"])
    i = int(np.argmin(data.p))
    if data.p[i] > zero_tol:
        raise InputError(f"{data.source}: no point at (near) zero pressure to take the unloaded radius "
                         f"from (lowest pressure {data.p[i]:g} Pa at line {data.lines[i]}, expected <= "
                         f"{zero_tol:g} Pa); give Ri with --Ri or '# Ri_mm = ...'")
    return float(data.ri[i])


def thickness_geometry(data: InflationData, Ri: float, *, H: float | None = None, Ro: float | None = None,
                       ri_over_h: float | None = None, A0: float | None = None) -> TubeGeometry:
    """Geometry from exactly one thickness specification (options first, then file metadata)."""
    given = {k: v for k, v in (("H", H), ("Ro", Ro), ("ri_over_h", ri_over_h), ("A0", A0)) if v is not None}
    if not given:
        given = {k: data.meta[k] for k in ("H", "Ro", "ri_over_h", "A0") if k in data.meta}
    if len(given) != 1:
        found = ", ".join(given) or "none"
        raise InputError(f"{data.source}: give exactly one wall thickness specification of --H, --Ro, "
                         f"--ri-over-h, --A0 (or file metadata H_mm, Ro_mm, ri_over_h, A0_mm2); found {found}")
    (k, v), = given.items()
    if k == "H":
        return TubeGeometry.from_thickness(Ri, v)
    if k == "Ro":
        return TubeGeometry(Ri, v)
    if k == "ri_over_h":
        return TubeGeometry.from_ratio(Ri, v)
    return TubeGeometry.from_wall_area(Ri, v)
