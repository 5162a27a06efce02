"""Scaling of the 36-week reference case to another gestational age (20-40 weeks).

Chapter 2 of the thesis gives the trends; the scaling multiplies each reference value by the ratio of
the trend at the target age to the trend at 36 weeks, so the reference case is reproduced exactly at
36 weeks:

- DV length (Sec. 2.1.4, Kiserud et al.): 5 mm at 18 weeks, 15 mm at 34 weeks, linear.
- DV diameters (Sec. 2.1.4): inlet 0.5 mm at mid gestation (20 weeks) and 1.5 mm at 34 weeks,
  outlet 2.0 mm and 3.0 mm, linear.
- Placental (UV) flow (Sec. 2.1.2): cardiac output 400 ml/min per kg, of which 30 % reaches the
  placenta at mid gestation falling to 20 % after 32 weeks (linear in between), times the fetal
  weight W(GA). The weight is not in the thesis: we use Hadlock's (1991) regression
  ln W[g] = 0.578 + 0.332 GA - 0.00354 GA^2.
- DV shunt fraction of the placental flow (Sec. 2.1.3): 30 % at mid gestation, 20 % near term,
  linear 20-40 weeks; the flow reaching the DV/LPV junction (Q_UV - Q_HeL, Eq. 8.21) is scaled by
  its ratio, i.e. the left liver lobe takes the rest.
- IUV and LPV lengths and diameters: isometric growth, (W/W36)^(1/3) (no data in the thesis).
- Lumped compliances scale with the weight and lumped resistances with its inverse, so that the
  time constants RC of the Windkessels stay as at 36 weeks (allometric assumption, no thesis data),
  with one exception, the *held calibration increment* (:func:`scaled_rc_her`, a choice): of the HeR
  resistance only the part up to Table 8.3's value (0.16 mmHg s/ml, the liver bed the thesis adapted
  from Huikeshoven and Pennati, Sec. 8.2.2) scales with 1/W; what the reference-case calibration
  (:mod:`venosus.fetal.calibration`) added above it is kept as at 36 weeks. The thesis calibrated its
  lumped set on the reference case only (Sec. 8.2.2, "Lumped models"), so nothing says how the
  correction varies with age. Scaled with 1/W, the 1D model's increment would be an 8.5 times larger
  liver resistance at 20 weeks (Rc_HeR 29.7 mmHg s/ml): the lumped circuit then puts the UV pressure
  at 15.8 mmHg (cordocentesis: 4.5 mmHg at mid gestation, Sec. 2.1.2) and asks Kiserud's 0.5 mm
  isthmus (Sec. 2.1.4) for a mean velocity of 80 cm/s (Vmax about 117 cm/s, against the 60-85 cm/s
  of Sec. 2.1.4), beyond what the 1D flow carries into the IVC: the isthmus outlet's transmural
  pressure falls to 1.4 mmHg, where the wave speed is 0.85 m/s, and the flow chokes (|v| >= c,
  ``ga20`` and ``ga24`` failed so). Held, it gives 4.70 mmHg s/ml at 20 weeks (UV pressure 9.9 mmHg,
  Vmax 65 cm/s), at the price of a DV shunt below Sec. 2.1.3's at 20-24 weeks (Q_DV/Q_UV 0.13 and
  0.24 against 0.36 and 0.34), which that isthmus cannot carry at the velocities the thesis quotes.
  docs/fetal.md ("Rc_HeR with gestational age") compares the two rules.
- Heart period, IVC pulsation, reservoir pressures and wall properties: unchanged (no data).
"""

from __future__ import annotations

import math

from venosus.errors import InputError
from venosus.fetal.case import FetalCase
from venosus.thesis import INPUTS

GA_RANGE = (20.0, 40.0)
REFERENCE_GA = 36.0
#: Table 8.3's HeR resistance (mmHg s/ml): the part of a case's Rc_HeR that scales with 1/W
RC_HER_TABLE = INPUTS.Rc_HeR_mmHg_s_ml
#: the name of the Rc_HeR rule of :func:`scaled_rc_her` (docs/fetal.md, "Gestational age")
RC_HER_RULE = "held calibration increment"


def weight_g(ga: float) -> float:
    """Fetal weight (g), Hadlock 1991."""
    return math.exp(0.578 + 0.332 * ga - 0.00354 * ga * ga)


def dv_length_mm(ga: float) -> float:
    return 5.0 + (15.0 - 5.0) * (ga - 18.0) / (34.0 - 18.0)


def dv_inlet_mm(ga: float) -> float:
    return 0.5 + (1.5 - 0.5) * (ga - 20.0) / (34.0 - 20.0)


def dv_outlet_mm(ga: float) -> float:
    return 2.0 + (3.0 - 2.0) * (ga - 20.0) / (34.0 - 20.0)


def placental_fraction(ga: float) -> float:
    return 0.30 + (0.20 - 0.30) * min(max(ga - 20.0, 0.0), 12.0) / 12.0


def shunt_fraction(ga: float) -> float:
    return 0.30 + (0.20 - 0.30) * (ga - 20.0) / 20.0


def scaled_rc_her(rc: float, w: float) -> float:
    """The HeR resistance (mmHg s/ml) at the weight ratio ``w = W(GA) / W(36 weeks)`` of a 36-week value
    ``rc``, by the held calibration increment (:data:`RC_HER_RULE`): the part up to Table 8.3's value
    (:data:`RC_HER_TABLE`) scales with 1/W, the excess over it (the reference-case calibration) is kept,
    ``min(rc, T) / w + max(rc - T, 0)``. On Table 8.3's ends (``--uncalibrated``) and below them this
    is ``rc / w``, as for every other lumped resistance."""
    part = min(rc, RC_HER_TABLE)
    return part / w + (rc - part)


def scale_case(ref: FetalCase, ga: float) -> FetalCase:
    """The reference case scaled to gestational age ``ga`` (weeks)."""
    if not GA_RANGE[0] <= ga <= GA_RANGE[1]:
        raise InputError(f"gestational_age_weeks: {ga:g} is outside the scaled range "
                         f"{GA_RANGE[0]:g}-{GA_RANGE[1]:g} weeks")
    r = REFERENCE_GA
    w = weight_g(ga) / weight_g(r)
    iso = w ** (1.0 / 3.0)
    q_uv = ref.Q_UV_ml_min * (weight_g(ga) * placental_fraction(ga)) / (weight_g(r) * placental_fraction(r))
    q0 = ref.Q0_ml_min / ref.Q_UV_ml_min * q_uv * shunt_fraction(ga) / shunt_fraction(r)
    return ref.replace(
        name=f"{ga:g} weeks (scaled from {ref.name})",
        gestational_age_weeks=float(ga),
        L_DV_mm=ref.L_DV_mm * dv_length_mm(ga) / dv_length_mm(r),
        D_DVin_mm=ref.D_DVin_mm * dv_inlet_mm(ga) / dv_inlet_mm(r),
        D_DVout_mm=ref.D_DVout_mm * dv_outlet_mm(ga) / dv_outlet_mm(r),
        L_IUV_mm=ref.L_IUV_mm * iso, D_IUV_mm=ref.D_IUV_mm * iso,
        L_LPV_mm=ref.L_LPV_mm * iso, D_LPV_mm=ref.D_LPV_mm * iso,
        Q_UV_ml_min=q_uv, Q_HeL_ml_min=q_uv - q0,
        C_UV_ml_mmHg=ref.C_UV_ml_mmHg * w, C_IVC_ml_mmHg=ref.C_IVC_ml_mmHg * w,
        C_HeR_ml_mmHg=ref.C_HeR_ml_mmHg * w,
        Rc_IVC_mmHg_s_ml=ref.Rc_IVC_mmHg_s_ml / w, Rc_HeR_mmHg_s_ml=scaled_rc_her(ref.Rc_HeR_mmHg_s_ml, w),
    )
