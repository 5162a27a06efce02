"""The wall laws of the fetal 1D network: tabulated p(A/A0) of a thick-walled tube, and the unloaded
reference area that makes a law give a target loaded diameter.

- :func:`tube_law`: the tube mechanics of :mod:`venosus.wall` (chapters 6/7) for a law key
  ``(material, c1, k1, k2, D/H, lambda_z)``, tabulated for the 1D solver
  (:class:`venosus.oned.wall_laws.Tabulated`). An ``"iso-exp"`` key is the isotropic exponential
  material of Eq. 8.12 (Table 8.2 parameters); a ``"cord"`` key is the UV&WJ fiber-dispersion wall
  of chapter 7 (:func:`cord_material`, :func:`cord_geometry`).
- :func:`reference_area`: the unloaded (zero transmural pressure) area whose loaded area at the mean
  transmural pressure has the target diameter (the Table 8.4 diameters are loaded, time-averaged).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from venosus.oned.wall_laws import Tabulated
from venosus.thesis.chapter7 import BETA_DEG, FIBER_FAMILIES, table_7_1_row
from venosus.units import MM, MMHG


#: tabulated wall laws cover 0..30 mmHg transmural (linear beyond); a choice, well above the model's
#: mean pressures (P0_HeR 4.3 mmHg, P0_IVC 1.4 mmHg, Sec. 8.2.2) and their pulsation
P_TABLE_MAX = 30.0 * MMHG
#: table points of a law (uniform in area, :func:`venosus.wall.pressure_area.tabulated_law`); a choice
TABLE_POINTS = 81
#: inner radius of the tube behind an "iso-exp" law; a choice without effect: a tube law in A/A0
#: depends on D/H only, not on size
LAW_INNER_RADIUS = 1.0 * MM

#: the UV&WJ wall of the cord: the mean row of Table 7.1 (beta and N from its caption)
_T71 = table_7_1_row("mean")
CORD_WALL = {"c1": _T71.c1_kPa * 1e3, "k1": _T71.k1_kPa * 1e3, "k2": _T71.k2, "alpha_deg": _T71.alpha_deg,
             "beta_deg": BETA_DEG, "N": FIBER_FAMILIES}
#: cord inner radius (m) and unloaded wall area (m^2): the Table 7.1 means
CORD_RI = _T71.Ri_mm * MM
CORD_A0 = _T71.A0_mm2 * MM**2

#: A/A0 range and points of the table inverted by :func:`reference_area`; a choice (wide enough for
#: every vessel's mean transmural pressure; an error names the range otherwise)
AREA_RATIO_RANGE = (0.3, 12.0)
AREA_RATIO_POINTS = 4000


@lru_cache(maxsize=64)
def tube_law(law_key: tuple):
    """Tabulated p(A/A0) law of a thick-walled tube (chapter 6/7 mechanics), cached by parameters."""
    from venosus.wall.materials import IsoExp
    from venosus.wall.pressure_area import tabulated_law
    from venosus.wall.tube import TubeGeometry

    kind, c1, k1, k2, dh, lam = law_key
    if kind == "iso-exp":
        material = IsoExp.from_ck(c1, k1, k2)
        geom = TubeGeometry.from_ratio(LAW_INNER_RADIUS, dh / 2.0)  # Ri/H = (D/H)/2
    else:
        material = cord_material()
        geom = cord_geometry()
    return Tabulated.from_table(tabulated_law(material, geom, lam, (0.0, P_TABLE_MAX), n=TABLE_POINTS,
                                              source=f"venosus.wall {kind} D/H={dh:g} lambda_z={lam:.3f}"))


def cord_material():
    """UV&WJ fiber-dispersion wall of the cord (:data:`CORD_WALL`; beta = 10 deg, N = 180)."""
    from venosus.wall.models import make_material

    return make_material("fiber", CORD_WALL, source="Table 7.1 mean")


def cord_geometry():
    """Unloaded cord tube from :data:`CORD_RI` and the wall area :data:`CORD_A0`."""
    from venosus.wall.tube import TubeGeometry

    return TubeGeometry.from_wall_area(CORD_RI, CORD_A0)


def reference_area(law, d_loaded: float, p_mean: float) -> float:
    """Unloaded (zero transmural pressure) area whose loaded area at p_mean has diameter d_loaded."""
    from venosus.errors import InputError

    A_target = np.pi * d_loaded ** 2 / 4.0
    lo, hi = AREA_RATIO_RANGE
    x = np.linspace(lo, hi, AREA_RATIO_POINTS)
    p = law.pressure(x, 1.0)
    if not p[0] <= p_mean <= p[-1]:
        raise InputError(f"wall law {law.source}: mean transmural pressure {p_mean / MMHG:.3g} mmHg is "
                         f"outside the range {p[0] / MMHG:.3g}..{p[-1] / MMHG:.3g} mmHg of the table "
                         f"(A/A0 = {lo:g}..{hi:g}) used to calibrate the unloaded diameter")
    ratio = float(np.interp(p_mean, p, x))
    return A_target / ratio
