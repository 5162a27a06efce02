"""An independent estimate of the fetal reference case: the lumped circuit of the network, by hand.

Not the 1D solver: the network's cycle-mean state and its small-signal response are computed here from
the case inputs, closed-form vessel resistances and inertances, the Table 8.3 lumped ends and a
wave speed obtained by finite differences of the wall-mechanics tube model (Bramwell-Hill), so that
the 1D model's outputs can be checked against numbers a wrong model would miss.

Cycle mean (quasi-steady)::

    p_J - <P0W>  = Q_DV  (R_DV  + Zc_DV  + Rc_IVC)      DV path to the IVC reservoir (Eqs. 8.14, 8.22)
    p_J - P0_HeR = Q_LPV (R_LPV + Zc_LPV + Rc_HeR)      LPV path to the right lobe
    Q_DV + Q_LPV = Q0 = Q_UV - Q_HeL                    (Eq. 8.21)
    p_UV = p_J + R_IUV Q0

with ``Zc = rho c(p)/A`` at the end (Eq. 8.16), ``c = sqrt(A / (rho dA/dp))`` (Bramwell-Hill, Eq. 7.2),
``dA/dp`` by central differences of :func:`venosus.wall.tube.inflate`, and the viscous resistance of
the power-law profile (Eqs. 9.4, 9.12b): ``R = 2 pi (gamma + 2) mu int dz / A^2`` with
``gamma = 2 h / (1 - h)`` (h = gamma / (gamma + 2), the velocity-profile coefficient). Kinetic
(Bernoulli) terms are neglected: 0.06 mmHg at the DV outlet against a 4 mmHg gradient.

Pulsation (linear, per harmonic k of the IVC waveform PW)::

    UV side:  Z_U = Zc_IUV + 1/(j w C_UV) + R_IUV + j w L_IUV      (Eq. 8.15 compartment)
    DV side:  Z_D = R_DV + j w L_DV + Zc_DV + Rc_IVC / (1 + j w Rc_IVC C_IVC),
              driven by PA PW_k / (1 + j w Rc_IVC C_IVC)
    LPV side: Z_L = R_LPV + j w L_LPV + Zc_LPV + Rc_HeR / (1 + j w Rc_HeR C_HeR)

with the inertance ``L = rho int dz / A``; the vessels' own compliance (0.02 ml/mmHg for the IUV
against C_UV = 0.3 ml/mmHg) and the pressure dependence of Zc over the cycle are neglected.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.optimize import brentq

from venosus.lumped import forcing
from venosus.wall.materials import IsoExp
from venosus.wall.tube import TubeGeometry, inflate

MMHG = 133.322387415          # Pa per mmHg (by definition: 13.5951 g/cm^3 x 9.80665 m/s^2 x 1 mm)
ML = 1e-6                     # m^3 per ml


@lru_cache(maxsize=4096)
def bramwell_hill(c1: float, k1: float, k2: float, ri_over_h: float, lambda_z: float, p: float,
                  rho: float, dp: float = 1.0) -> float:
    """Wave speed (m/s) of the Eq. 8.12 tube at transmural pressure p (Pa): sqrt(A / (rho dA/dp)),
    dA/dp by a central difference of the inflated lumen area (step dp Pa)."""
    tube = TubeGeometry.from_ratio(1e-3, ri_over_h)  # c depends on Ri/H only, not on the size
    ri = inflate(IsoExp.from_ck(c1, k1, k2), tube, lambda_z, np.array([p - dp, p, p + dp])).ri
    area = np.pi * ri ** 2
    return float(np.sqrt(area[1] / (rho * (area[2] - area[0]) / (2.0 * dp))))


def _area(d):
    return np.pi * np.asarray(d) ** 2 / 4.0


def _integrals(length: float, d0: float, d1: float) -> tuple[float, float]:
    """(int dz / A^2, int dz / A) over a cone of diameters d0 -> d1, in closed form."""
    if abs(d1 - d0) < 1e-15:
        return length / _area(d0) ** 2, length / _area(d0)
    k = (d1 - d0) / length
    i2 = 16.0 / np.pi ** 2 * (d0 ** -3 - d1 ** -3) / (3.0 * k)
    i1 = 4.0 / np.pi * (1.0 / d0 - 1.0 / d1) / k
    return float(i2), float(i1)


def estimate(case) -> dict:
    """The circuit's cycle-mean flows and pressures and its DV-inlet PIV for a FetalCase."""
    rho, mu, mm = case.density_kg_m3, case.viscosity_cP * 1e-3, 1e-3

    def resistance_inertance(h, *segments):
        gamma = 2.0 * h / (1.0 - h)
        r = ell = 0.0
        for length, d0, d1 in segments:
            i2, i1 = _integrals(length * mm, d0 * mm, d1 * mm)
            r += 2.0 * np.pi * (gamma + 2.0) * mu * i2
            ell += rho * i1
        return r, ell

    # the DV: the 2 mm Doppler sample volume at D_DVin (Sec. 8.2.2), then a cone to D_DVout
    isthmus = min(2.0, 0.4 * case.L_DV_mm)
    R_dv, L_dv = resistance_inertance(case.h_DVin, (isthmus, case.D_DVin_mm, case.D_DVin_mm),
                                      (case.L_DV_mm - isthmus, case.D_DVin_mm, case.D_DVout_mm))
    R_lpv, L_lpv = resistance_inertance(case.h_LPV, (case.L_LPV_mm, case.D_LPV_mm, case.D_LPV_mm))
    R_iuv, L_iuv = resistance_inertance(case.h_IUV, (case.L_IUV_mm, case.D_IUV_mm, case.D_IUV_mm))

    # end walls: Eq. 8.12 materials (Table 8.2), Ri/H = (D/H)/2 (Sec. 8.2.2), lambda_z = 1 + dL/L; the
    # DV outlet segment is the last of five cone segments, D/H at its midpoint on 6 -> 18: 16.8
    dh_dv_out = case.DH_DVin + (case.DH_DVout - case.DH_DVin) * 0.9
    walls = {"DV": ((case.c1_DV_Pa, case.k1_DV_Pa, case.k2_DV), dh_dv_out, case.dL_DV_mm / case.L_DV_mm,
                    case.D_DVout_mm),
             "LPV": ((case.c1_IUV_Pa, case.k1_IUV_Pa, case.k2_IUV), case.DH_LPV, case.dL_LPV_mm / case.L_LPV_mm,
                     case.D_LPV_mm),
             "IUV": ((case.c1_IUV_Pa, case.k1_IUV_Pa, case.k2_IUV), case.DH_IUV, case.dL_IUV_mm / case.L_IUV_mm,
                     case.D_IUV_mm)}

    def zc(end, p):
        mat, dh, strain, d = walls[end]
        c = bramwell_hill(*mat, round(dh / 2.0, 9), round(1.0 + strain, 9), round(float(p), 6), rho)
        return rho * c / _area(d * mm), c

    rc_ivc = case.Rc_IVC_mmHg_s_ml * MMHG / ML
    rc_her = case.Rc_HeR_mmHg_s_ml * MMHG / ML
    _, pw = forcing.load(case.ivc_waveform or None)
    pw_mean = float(np.mean(pw))  # uniform phases: the mean of the periodic linear interpolant
    p_ivc = (case.P0_IVC_mmHg + case.PA_IVC_mmHg * pw_mean) * MMHG
    p_her = case.P0_HeR_mmHg * MMHG
    q0 = (case.Q_UV_ml_min - case.Q_HeL_ml_min) * ML / 60.0

    def end_pressure(p_res, q, end, rc):
        p = p_res
        for _ in range(40):  # fixed point of p = p_res + q (Rc + Zc(p)): Zc varies slowly with p
            p = p_res + q * (rc + zc(end, p)[0])
        return p

    def p_junction_dv(q):
        return end_pressure(p_ivc, q, "DV", rc_ivc) + R_dv * q

    def p_junction_lpv(q):
        return end_pressure(p_her, q, "LPV", rc_her) + R_lpv * q

    q_dv = brentq(lambda q: p_junction_dv(q) - p_junction_lpv(q0 - q), 0.02 * q0, 0.98 * q0, xtol=1e-14)
    p_j = p_junction_dv(q_dv)
    p_uv = p_j + R_iuv * q0
    p_dv_out = end_pressure(p_ivc, q_dv, "DV", rc_ivc)
    z_dv, c_dv = zc("DV", p_dv_out)
    z_lpv, c_lpv = zc("LPV", end_pressure(p_her, q0 - q_dv, "LPV", rc_her))
    z_iuv, _ = zc("IUV", p_uv)

    c_uv = case.C_UV_ml_mmHg * ML / MMHG
    c_ivc = case.C_IVC_ml_mmHg * ML / MMHG
    c_her = case.C_HeR_ml_mmHg * ML / MMHG
    n = pw.size
    spectrum = np.fft.rfft(case.PA_IVC_mmHg * MMHG * pw) / n
    q_hat = np.zeros_like(spectrum)
    q_hat[0] = q_dv
    for k in range(1, spectrum.size):
        w = 2.0 * np.pi * k / case.period_s
        ivc = 1.0 + 1j * w * rc_ivc * c_ivc
        z_d = R_dv + 1j * w * L_dv + z_dv + rc_ivc / ivc
        z_l = R_lpv + 1j * w * L_lpv + z_lpv + rc_her / (1.0 + 1j * w * rc_her * c_her)
        z_u = z_iuv + 1.0 / (1j * w * c_uv) + R_iuv + 1j * w * L_iuv
        e = spectrum[k] / ivc
        p_jk = (e / z_d) / (1.0 / z_u + 1.0 / z_d + 1.0 / z_l)
        q_hat[k] = (p_jk - e) / z_d
    q_t = np.fft.irfft(q_hat * n, n)
    a_in = _area(case.D_DVin_mm * mm)
    return {"Qsplit_DV_IUV": q_dv / q0, "Q_DV_ml_min": q_dv / ML * 60.0, "Q0_ml_min": q0 / ML * 60.0,
            "p_UV_mmHg": p_uv / MMHG, "p_IVC_mmHg": p_ivc / MMHG, "p_DVout_mmHg": p_dv_out / MMHG,
            "portocaval_gradient_mmHg": (p_uv - p_ivc) / MMHG,
            "Vmax_DVin_cm_s": 100.0 * q_dv / (case.h_DVin * a_in),  # Eq. 8.7 solved for Vmax
            "PIV_DVin": float(np.ptp(q_t) / q_dv),  # Eq. 8.8 with Vmax = Q / (h A), A constant
            "c_DVout_m_s": c_dv, "c_LPV_m_s": c_lpv, "Zc_DVout_mmHg_s_ml": z_dv * ML / MMHG}
