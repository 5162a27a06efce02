"""The lumped ends of the thesis' 3D model (Sec. 8.2.2, Table 8.3, Eq. 8.21), converted to SI.

Table 8.3 gives ``Rc`` in mmHg s/ml and ``C`` in ml/mmHg; the series element of each 3WK and of the
UV compartment is the characteristic impedance of the 3D interface, ``Zc = rho c(P)/A`` (Eq. 8.16),
which the table does not list: the caller passes it (see :func:`venosus.lumped.characteristic_impedance`).

=======  =====================  ============  ======================================
block    Rc (mmHg s/ml)         C (ml/mmHg)   forcing
=======  =====================  ============  ======================================
UV       -- (none)              0.3           Q0 = 96.7 ml/min (Eq. 8.21)
IVC      0.04                   0.4           P0 = 1.4 mmHg + PA PW(t) (Eq. 8.22)
HeR      0.16                   3.0           P0 = 4.3 mmHg
=======  =====================  ============  ======================================
"""

from __future__ import annotations

from venosus.lumped.compartment import UVCompartment
from venosus.lumped.windkessel import Windkessel3

from venosus.units import ML, ML_PER_MIN, ML_PER_MMHG, MMHG, MMHG_S_PER_ML  # noqa: F401 (re-exported)

#: Table 8.3 and Sec. 8.2.2, in the thesis' clinical units
TABLE_8_3 = {
    "UV": {"Rc_mmHg_s_ml": None, "C_ml_mmHg": 0.3},
    "IVC": {"Rc_mmHg_s_ml": 0.04, "C_ml_mmHg": 0.4},
    "HeR": {"Rc_mmHg_s_ml": 0.16, "C_ml_mmHg": 3.0},
}
Q0_UV_STAR_ML_MIN = 96.7  # Eq. 8.21: Q_UV - Q_HeL = 205.2 - 108.5
P0_IVC_MMHG = 1.4
P0_HER_MMHG = 4.3


def ivc_windkessel(zc: float, p0: float = P0_IVC_MMHG * MMHG) -> Windkessel3:
    """IVC 3WK at the DV outlet: ``R1 = zc`` (Pa s/m^3), Table 8.3 ``Rc, C``, reservoir ``p0`` (Pa)."""
    t = TABLE_8_3["IVC"]
    return Windkessel3(R1=zc, R2=t["Rc_mmHg_s_ml"] * MMHG_S_PER_ML, C=t["C_ml_mmHg"] * ML_PER_MMHG, p_out=p0)


def her_windkessel(zc: float, p0: float = P0_HER_MMHG * MMHG) -> Windkessel3:
    """Right-liver-lobe (HeR) 3WK at the LPV outlet: ``R1 = zc``, Table 8.3 ``Rc, C``, reservoir ``p0`` (Pa)."""
    t = TABLE_8_3["HeR"]
    return Windkessel3(R1=zc, R2=t["Rc_mmHg_s_ml"] * MMHG_S_PER_ML, C=t["C_ml_mmHg"] * ML_PER_MMHG, p_out=p0)


def uv_compartment(zc: float, q0: float = Q0_UV_STAR_ML_MIN * ML_PER_MIN) -> UVCompartment:
    """UV compartment at the IUV inlet: ``C`` of Table 8.3, impedance ``zc``, inflow ``q0`` (m^3/s)."""
    return UVCompartment(C=TABLE_8_3["UV"]["C_ml_mmHg"] * ML_PER_MMHG, Zc=zc, Q0=q0)
