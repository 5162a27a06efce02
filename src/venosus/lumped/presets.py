"""The lumped ends of the thesis' 3D model (Sec. 8.2.2, Table 8.3, Eq. 8.21), converted to SI.

The values come from :data:`venosus.thesis.INPUTS` (Table 8.3: ``Rc`` in mmHg s/ml, ``C`` in
ml/mmHg; Sec. 8.2.2: the reservoir pressures; Eq. 8.21: ``Q0 = Q_UV - Q_HeL``). The series element of
each 3WK and of the UV compartment is the characteristic impedance of the 3D interface,
``Zc = rho c(P)/A`` (Eq. 8.16), which the table does not list: the caller passes it (see
:func:`venosus.lumped.characteristic_impedance`).

=======  ==================  ============  =================================
block    Rc                  C             forcing
=======  ==================  ============  =================================
UV       -- (none)           C_UV          Q0 (Eq. 8.21)
IVC      Rc_IVC              C_IVC         P0_IVC + PA PW(t) (Eq. 8.22)
HeR      Rc_HeR              C_HeR         P0_HeR
=======  ==================  ============  =================================
"""

from __future__ import annotations

from venosus.lumped.compartment import UVCompartment
from venosus.lumped.windkessel import Windkessel3
from venosus.thesis import INPUTS
from venosus.units import ML_PER_MIN, ML_PER_MMHG, MMHG, MMHG_S_PER_ML


def ivc_windkessel(zc: float, p0: float = INPUTS.P0_IVC_mmHg * MMHG) -> Windkessel3:
    """IVC 3WK at the DV outlet: ``R1 = zc`` (Pa s/m^3), Table 8.3 ``Rc, C``, reservoir ``p0`` (Pa)."""
    return Windkessel3(R1=zc, R2=INPUTS.Rc_IVC_mmHg_s_ml * MMHG_S_PER_ML, C=INPUTS.C_IVC_ml_mmHg * ML_PER_MMHG,
                       p_out=p0)


def her_windkessel(zc: float, p0: float = INPUTS.P0_HeR_mmHg * MMHG) -> Windkessel3:
    """Right-liver-lobe (HeR) 3WK at the LPV outlet: ``R1 = zc``, Table 8.3 ``Rc, C``, reservoir ``p0`` (Pa)."""
    return Windkessel3(R1=zc, R2=INPUTS.Rc_HeR_mmHg_s_ml * MMHG_S_PER_ML, C=INPUTS.C_HeR_ml_mmHg * ML_PER_MMHG,
                       p_out=p0)


def uv_compartment(zc: float, q0: float = INPUTS.Q0_ml_min * ML_PER_MIN) -> UVCompartment:
    """UV compartment at the IUV inlet: ``C`` of Table 8.3, impedance ``zc``, inflow ``q0`` (m^3/s)."""
    return UVCompartment(C=INPUTS.C_UV_ml_mmHg * ML_PER_MMHG, Zc=zc, Q0=q0)
