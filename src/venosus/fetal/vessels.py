"""The vessels of the fetal 1D network (:class:`VesselSpec`): lengths, target loaded diameters, wall-law
keys and velocity-profile coefficients, from a :class:`~venosus.fetal.case.FetalCase`.

- IUV and LPV: Table 8.1 lengths, Table 8.4 diameters, the Table 8.2 LPV/IUV material with the
  Sec. 8.2.2 D/H ratios and axial pre-stretch 1 + dL/L (Sec. 8.2.2).
- DV: an isthmus cylinder of D_DVin over the Doppler sample volume (Sec. 8.2.2; Table 8.4's D_DVin
  is that volume's mean diameter), then a cone of ``DV_SEGMENTS - 1`` segments to D_DVout whose D/H
  runs from the isthmus value to the outlet value at the segment midpoints (after Mavrides et al.:
  a narrow isthmus, then a gradual widening).
- ``uv_model: cord``: a 1D umbilical-cord vein (chapter 7 UV&WJ wall) and the ``HeL`` branch that
  lumps the minor veins to the left lobe.
"""

from __future__ import annotations

from dataclasses import dataclass

from venosus.fetal.case import FetalCase
from venosus.thesis import INPUTS
from venosus.units import MM


#: DV-inlet sample volume, three sections over 2 mm (Sec. 8.2.2), m
SAMPLE_VOLUME = INPUTS.sample_volume_mm * MM
#: DV segments: the isthmus and a cone of five; a choice
DV_SEGMENTS = 6
#: the isthmus is at most this fraction of the DV length (so the cone keeps a length); a choice
ISTHMUS_MAX_FRACTION = 0.4
#: decimals of D/H and lambda_z in a law key, so that equal values share one cached law; a choice
LAW_KEY_DIGITS = 6
#: h of the Poiseuille profile: gamma = 2 in Eq. 9.4, h = gamma / (gamma + 2) = 1/2; used for the cord
#: and HeL, whose profiles the thesis does not give (a choice)
POISEUILLE_H = 0.5
#: the cord's law: the chapter 7 UV&WJ wall (fixed material: the zeros are placeholders), no axial
#: pre-stretch, lambda_z = 1.0 as the thesis' mean-parameter UV&WJ law (Sec. 7.3.3, Fig. 7.7)
CORD_LAW_KEY = ("cord", 0, 0, 0, 0, 1.0)
#: the HeL branch (minor veins to the left lobe lumped into one): length (a choice), as wide as the
#: IUV, with the IUV wall without pre-stretch (a choice)
HEL_LENGTH_MM = 10
HEL_STRETCH = 1.0


@dataclass(frozen=True)
class VesselSpec:
    name: str
    length: float          # m
    d_in: float            # target loaded diameter at the inlet (m)
    d_out: float
    law_key: tuple         # (material, c1, k1, k2, D/H, lambda_z) of the tube law
    h: float               # velocity-profile coefficient


def vessel_specs(case: FetalCase) -> list[VesselSpec]:
    """IUV, LPV, DV1..DV{DV_SEGMENTS} and, for ``uv_model: cord``, the cord and HeL."""
    specs = _liver_veins(case) + _dv_segments(case)
    if case.uv_model == "cord":
        specs += _cord_veins(case)
    return specs


def _stretch(dL_mm: float, L_mm: float) -> float:
    """Axial pre-stretch of the initialisation, 1 + dL/L (Sec. 8.2.2)."""
    return 1.0 + dL_mm / L_mm


def _iuv_law(case: FetalCase) -> tuple:
    return ("iso-exp", case.c1_IUV_Pa, case.k1_IUV_Pa, case.k2_IUV)


def _dv_law(case: FetalCase) -> tuple:
    return ("iso-exp", case.c1_DV_Pa, case.k1_DV_Pa, case.k2_DV)


def _liver_veins(case: FetalCase) -> list[VesselSpec]:
    mm = MM
    lam_iuv = _stretch(case.dL_IUV_mm, case.L_IUV_mm)
    lam_lpv = _stretch(case.dL_LPV_mm, case.L_LPV_mm)
    return [VesselSpec("IUV", case.L_IUV_mm * mm, case.D_IUV_mm * mm, case.D_IUV_mm * mm,
                       _iuv_law(case) + (case.DH_IUV, round(lam_iuv, LAW_KEY_DIGITS)), case.h_IUV),
            VesselSpec("LPV", case.L_LPV_mm * mm, case.D_LPV_mm * mm, case.D_LPV_mm * mm,
                       _iuv_law(case) + (case.DH_LPV, round(lam_lpv, LAW_KEY_DIGITS)), case.h_LPV)]


def _dv_segments(case: FetalCase) -> list[VesselSpec]:
    """The isthmus cylinder over the sample volume, then the cone from D_DVin to D_DVout."""
    mm = MM
    lam_dv = round(_stretch(case.dL_DV_mm, case.L_DV_mm), LAW_KEY_DIGITS)
    L_dv = case.L_DV_mm * mm
    L_isth = min(SAMPLE_VOLUME, ISTHMUS_MAX_FRACTION * L_dv)
    specs = [VesselSpec("DV1", L_isth, case.D_DVin_mm * mm, case.D_DVin_mm * mm,
                        _dv_law(case) + (case.DH_DVin, lam_dv), case.h_DVin)]
    n_cone = DV_SEGMENTS - 1
    for k in range(n_cone):
        f0, f1 = k / n_cone, (k + 1) / n_cone
        d0 = case.D_DVin_mm + (case.D_DVout_mm - case.D_DVin_mm) * f0
        d1 = case.D_DVin_mm + (case.D_DVout_mm - case.D_DVin_mm) * f1
        dh = case.DH_DVin + (case.DH_DVout - case.DH_DVin) * 0.5 * (f0 + f1)  # at the segment midpoint
        specs.append(VesselSpec(f"DV{k + 2}", (L_dv - L_isth) / n_cone, d0 * mm, d1 * mm,
                                _dv_law(case) + (round(dh, LAW_KEY_DIGITS), lam_dv), case.h_DVin))
    return specs


def _cord_veins(case: FetalCase) -> list[VesselSpec]:
    """The umbilical-cord vein (fed with Q_UV) and the HeL sink branch, both as wide as the IUV."""
    mm = MM
    return [VesselSpec("cord", case.cord_length_mm * mm, case.D_IUV_mm * mm, case.D_IUV_mm * mm,
                       CORD_LAW_KEY, POISEUILLE_H),
            VesselSpec("HeL", HEL_LENGTH_MM * mm, case.D_IUV_mm * mm, case.D_IUV_mm * mm,
                       _iuv_law(case) + (case.DH_IUV, HEL_STRETCH), POISEUILLE_H)]
