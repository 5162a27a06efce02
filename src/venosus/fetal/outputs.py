"""Clinical outputs of a fetal run, per cardiac cycle, in clinical units (keys name the unit).

Sites (as Table 8.4): the DV inlet (mean of three sections over the 2 mm sample volume), the DV
outlet, the IUV (midpoint) and the LPV (midpoint). A 1D model gives the cross-sectional mean velocity
Vmean = Q/A (Eq. 8.1); the maximum velocity a Doppler trace shows follows from the velocity-profile
coefficient, Vmax = Vmean / h (Eq. 8.4), with the case's h per site. The indices of each probe
(time means, h of Eq. 8.5, PIV of Eq. 8.8, DPI of Eq. 8.9, spline extrema of Sec. 8.3.4) come from
:func:`venosus.clinical.sites.site_indices`, the function the 3D post-processing uses; a site's value
is the mean over its probes. Then the DV shunt fractions and the portocaval pressure gradient
(umbilical-vein pressure at the IUV inlet minus the IVC pressure P0W(t) of Eq. 8.22, cycle means).
"""

from __future__ import annotations

import numpy as np

from venosus.clinical.features import waveform_features
from venosus.clinical.indices import time_average
from venosus.clinical.sites import last_cycle as closed_last_cycle
from venosus.clinical.sites import sample_volume, site_indices
from venosus.errors import InputError
from venosus.fetal.case import FetalCase
from venosus.lumped.forcing import FEATURE_PHASES
from venosus.thesis import measured_dv_shunt, table_8_4_row
from venosus.units import ML_PER_MIN, MMHG

ML_MIN = 1.0 / ML_PER_MIN  # m^3/s -> ml/min

#: the output columns of thesis Table 8.4 that reports compare with (the h are inputs of both models)
THESIS_COLUMNS = ("Qsplit_DV_IUV", "Vmax_DVin_cm_s", "Vmax_DVout_cm_s", "Vmean_DVin_cm_s",
                  "Vmean_DVout_cm_s", "PIV_DVin", "PIV_DVout", "DPI_DVin", "DPI_DVout", "h_DVin", "h_IUV")
#: the input columns of thesis Table 8.4 that the 1D model has (FetalCase field names)
THESIS_INPUTS = ("PA_IVC_mmHg", "D_LPV_mm", "D_DVin_mm", "D_DVout_mm", "D_IUV_mm",
                 "h_DVin", "h_DVout", "h_IUV", "h_LPV")


def thesis_row(case: FetalCase | int, model: str = "FSI") -> dict | None:
    """The whole Table 8.4 row of the case's ``thesis_case`` (or of a case number); None for 0."""
    n = case if isinstance(case, int) else case.thesis_case
    if n == 0:
        return None
    try:
        return table_8_4_row(n, model).as_dict()
    except InputError:
        raise InputError(f"thesis_case: {n}: thesis Table 8.4 has no {model} row for case {n}") from None


def thesis_reference(case: FetalCase | int, model: str = "FSI") -> dict:
    """The thesis values a report compares with: the :data:`THESIS_COLUMNS` of the case's Table 8.4 row
    (``case.thesis_case``), plus ``Q_DV_over_Q_UV`` for case 2 only (Haugen's measured flows, Sec.
    8.2.2, :func:`venosus.thesis.measured_dv_shunt`). Empty for ``thesis_case`` 0."""
    row = thesis_row(case, model)
    if row is None:
        return {}
    out = {k: row[k] for k in THESIS_COLUMNS if row.get(k) is not None}
    if row["case"] == 2:
        out["Q_DV_over_Q_UV"] = measured_dv_shunt()
    return out


SITES = ("DVin", "DVout", "IUV", "LPV")
#: every key :func:`clinical_outputs` (plus :func:`venosus.fetal.run.run_case`) writes
OUTPUT_NAMES = tuple(
    [q.format(s=s) for s in SITES for q in (
        "Q_{s}_ml_min", "D_{s}_mm", "Vmean_{s}_cm_s", "Vmax_{s}_cm_s", "Vmax_peak_{s}_cm_s",
        "Vmax_nadir_{s}_cm_s", "PIV_{s}", "DPI_{s}", "h_{s}", "p_{s}_mmHg")]
    + ["Qsplit_DV_IUV", "Q_DV_over_Q_UV", "Q_UV_ml_min", "p_UV_mmHg", "p_IVC_mmHg",
       "portocaval_gradient_mmHg", "cycles", "calibration_iterations", "mass_error_relative"])


def last_cycle(t, series: dict, period: float):
    """The samples of the last period, open at its start (the periodic splines close it)."""
    t = np.asarray(t)
    m = t > t[-1] - period + 1e-9 * period
    return t[m], {k: np.asarray(v)[m] for k, v in series.items() if np.ndim(v) == 1}


#: the probes of each site: the DV inlet is the 2 mm sample volume of three sections (Table 8.4 note)
SITE_PROBES = {"DVin": ("DVin1", "DVin2", "DVin3"), "DVout": ("DVout",), "IUV": ("IUV",), "LPV": ("LPV",)}


def site_h(case: FetalCase, site: str) -> float:
    """The velocity-profile coefficient the case assumes at ``site`` (Eq. 8.4: Vmax = Vmean / h)."""
    return getattr(case, f"h_{site}")


def site_history(result, case: FetalCase, site: str):
    """(t, Q, A, Vmean, Vmax, D, p) histories of one site over the run (SI), means over its probes
    (for plots and the histories file; the indices are computed per probe, :func:`clinical_outputs`)."""
    probes = SITE_PROBES[site]
    h = site_h(case, site)
    q = np.mean([result.probes[n]["q"] for n in probes], axis=0)
    A = np.mean([result.probes[n]["A"] for n in probes], axis=0)
    p = np.mean([result.probes[n]["p"] for n in probes], axis=0)
    vmean = np.mean([result.probes[n]["q"] / result.probes[n]["A"] for n in probes], axis=0)
    D = np.mean([2.0 * np.sqrt(result.probes[n]["A"] / np.pi) for n in probes], axis=0)
    return {"t": result.t, "Q": q, "A": A, "Vmean": vmean, "Vmax": vmean / h, "D": D, "p": p, "h": h}


def _site(result, case: FetalCase, site: str):
    """The :class:`~venosus.clinical.sites.SiteIndices` of a site over the last cycle, and its mean p."""
    h = site_h(case, site)
    m = closed_last_cycle(result.t, case.period_s)
    t = np.asarray(result.t)[m]
    per_probe, p_mean = [], []
    for name in SITE_PROBES[site]:
        q, A, p = (np.asarray(result.probes[name][k])[m] for k in ("q", "A", "p"))
        per_probe.append(site_indices(t, q, A, q / A / h))
        p_mean.append(time_average(t, p))
    return sample_volume(per_probe), float(np.mean(p_mean))


def clinical_outputs(result, case: FetalCase) -> dict:
    """The clinical summary of the last cycle; keys follow table_8_4_parametric_study.csv.

    Every site's indices come from :func:`venosus.clinical.sites.site_indices` (the 3D post-processing
    uses the same function); h is Eq. 8.5 of the model's own histories, which equals the assumed
    coefficient up to the area pulsation (Vmax = Vmean / h per instant, Eq. 8.4).
    """
    T = case.period_s
    out: dict = {}
    site_q = {}
    for site in SITES:
        ix, p_mean = _site(result, case, site)
        site_q[site] = ix.Q
        out[f"Q_{site}_ml_min"] = ix.Q * ML_MIN
        out[f"D_{site}_mm"] = ix.D * 1e3
        out[f"Vmean_{site}_cm_s"] = ix.Vmean * 100
        out[f"Vmax_{site}_cm_s"] = ix.Vmax * 100
        out[f"Vmax_peak_{site}_cm_s"] = ix.Vmax_peak * 100
        out[f"Vmax_nadir_{site}_cm_s"] = ix.Vmax_nadir * 100
        out[f"PIV_{site}"] = ix.PIV
        out[f"DPI_{site}"] = ix.DPI
        out[f"h_{site}"] = ix.h
        out[f"p_{site}_mmHg"] = p_mean / MMHG
    out["Qsplit_DV_IUV"] = site_q["DVin"] / site_q["IUV"]
    out["Q_DV_over_Q_UV"] = site_q["DVin"] * ML_MIN / case.Q_UV_ml_min
    out["Q_UV_ml_min"] = case.Q_UV_ml_min
    m = closed_last_cycle(result.t, T)
    t = np.asarray(result.t)[m]
    out["p_UV_mmHg"] = time_average(t, np.asarray(result.probes["IUV_in"]["p"])[m]) / MMHG
    out["p_IVC_mmHg"] = time_average(t, case.ivc_forcing()(t)) / MMHG  # the IVC pressure P0W(t), Eq. 8.22
    out["portocaval_gradient_mmHg"] = out["p_UV_mmHg"] - out["p_IVC_mmHg"]
    return out


def dv_waveform_features(result, case: FetalCase) -> dict:
    """S peak, D peak and A nadir of the DV-inlet Vmax over the last cycle (Fig. 2.3a), cm/s and s.

    :func:`venosus.clinical.features.waveform_features` with the phases of the IVC-pressure features
    that drive them (:data:`venosus.lumped.forcing.FEATURE_PHASES`), each +/- 0.15 T.
    """
    T = case.period_s
    hist = site_history(result, case, "DVin")
    t, c = last_cycle(hist["t"], hist, T)
    out = {}
    for key, (value, when) in waveform_features(t, c["Vmax"] * 100, T, FEATURE_PHASES).items():
        out[f"{key}_cm_s"], out[f"t_{key}_s"] = value, when
    return out
