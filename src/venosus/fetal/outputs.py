"""Clinical outputs of a fetal run, per cardiac cycle, in clinical units (keys name the unit).

Sites (as Table 8.4): the DV inlet (mean of three sections over the 2 mm sample volume), the DV
outlet, the IUV (midpoint) and the LPV (midpoint). A 1D model gives the cross-sectional mean velocity
Vmean = Q/A (Eq. 8.1); the maximum velocity a Doppler trace shows follows from the velocity-profile
coefficient, Vmax = Vmean / h (Eq. 8.4), with the case's h per site. Then PIV (Eq. 8.8, on Vmax),
DPI (Eq. 8.9), the DV shunt fractions and the portocaval pressure gradient (umbilical-vein pressure
at the IUV inlet minus the IVC pressure P0W(t) of Eq. 8.22, cycle means). Extrema use periodic
cubic-spline interpolation of the sampled histories (Sec. 8.3.4).
"""

from __future__ import annotations

import csv
from importlib import resources

import numpy as np

from venosus.errors import InputError
from venosus.fetal.case import FetalCase
from venosus.fetal.indices import spline_extrema, time_average
from venosus.lumped.thesis import MMHG


def ivc_signal(case: FetalCase):
    from venosus.fetal.waveform import ivc_pressure

    return ivc_pressure(case.P0_IVC_mmHg * MMHG, case.PA_IVC_mmHg * MMHG, case.period_s,
                        case.A_wave_extra_mmHg * MMHG, case.ivc_waveform or None)

ML_MIN = 60e6  # m^3/s -> ml/min

#: the output columns of thesis Table 8.4 that reports compare with (the h are inputs of both models)
THESIS_COLUMNS = ("Qsplit_DV_IUV", "Vmax_DVin_cm_s", "Vmax_DVout_cm_s", "Vmean_DVin_cm_s",
                  "Vmean_DVout_cm_s", "PIV_DVin", "PIV_DVout", "DPI_DVin", "DPI_DVout", "h_DVin", "h_IUV")
#: the input columns of thesis Table 8.4 that the 1D model has (FetalCase field names)
THESIS_INPUTS = ("PA_IVC_mmHg", "D_LPV_mm", "D_DVin_mm", "D_DVout_mm", "D_IUV_mm",
                 "h_DVin", "h_DVout", "h_IUV", "h_LPV")
#: Q_DV / Q_UV of the reference case from Haugen's measured flows (Sec. 8.2.2; not in Table 8.4)
Q_DV_OVER_Q_UV_CASE2 = 0.26


def thesis_table(model: str | None = None) -> list[dict]:
    """The rows of thesis Table 8.4 (``venosus/data/table_8_4.csv``): ``case`` and ``model`` ("FSI" or
    "CFD") and the numeric columns (floats; None where the table has no value)."""
    text = resources.files("venosus").joinpath("data/table_8_4.csv").read_text()
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.startswith("#")]
    rows = []
    for r in csv.DictReader(lines):
        row = {"case": int(r["case"]), "model": r["model"]}
        row.update({k: (float(v) if v.strip() else None) for k, v in r.items() if k not in ("case", "model")})
        if model is None or row["model"] == model:
            rows.append(row)
    return rows


def thesis_row(case: FetalCase | int, model: str = "FSI") -> dict | None:
    """The whole Table 8.4 row of the case's ``thesis_case`` (or of a case number); None for 0."""
    n = case if isinstance(case, int) else case.thesis_case
    if n == 0:
        return None
    for row in thesis_table(model):
        if row["case"] == n:
            return row
    raise InputError(f"thesis_case: {n}: thesis Table 8.4 has no {model} row for case {n}")


def thesis_reference(case: FetalCase | int, model: str = "FSI") -> dict:
    """The thesis values a report compares with: the :data:`THESIS_COLUMNS` of the case's Table 8.4 row
    (``case.thesis_case``), plus ``Q_DV_over_Q_UV`` for case 2 only (Haugen's measured flows, Sec.
    8.2.2). Empty for ``thesis_case`` 0 (not a Table 8.4 case)."""
    row = thesis_row(case, model)
    if row is None:
        return {}
    out = {k: row[k] for k in THESIS_COLUMNS if row.get(k) is not None}
    if row["case"] == 2:
        out["Q_DV_over_Q_UV"] = Q_DV_OVER_Q_UV_CASE2
    return out


#: thesis Table 8.4 case 2 (FSI) reference values (kept for compatibility: thesis_reference(FetalCase()))
REFERENCE_CASE2 = thesis_reference(FetalCase())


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


def site_history(result, case: FetalCase, site: str):
    """(t, Q, A, Vmean, Vmax, D, p) histories of one site over the run (SI)."""
    probes = {"DVin": ["DVin1", "DVin2", "DVin3"], "DVout": ["DVout"], "IUV": ["IUV"], "LPV": ["LPV"]}[site]
    h = {"DVin": case.h_DVin, "DVout": case.h_DVout, "IUV": case.h_IUV, "LPV": case.h_LPV}[site]
    q = np.mean([result.probes[n]["q"] for n in probes], axis=0)
    A = np.mean([result.probes[n]["A"] for n in probes], axis=0)
    p = np.mean([result.probes[n]["p"] for n in probes], axis=0)
    vmean = np.mean([result.probes[n]["q"] / result.probes[n]["A"] for n in probes], axis=0)
    D = np.mean([2.0 * np.sqrt(result.probes[n]["A"] / np.pi) for n in probes], axis=0)
    return {"t": result.t, "Q": q, "A": A, "Vmean": vmean, "Vmax": vmean / h, "D": D, "p": p, "h": h}


def clinical_outputs(result, case: FetalCase) -> dict:
    """The clinical summary of the last cycle; keys follow table_8_4_parametric_study.csv."""
    T = case.period_s
    out: dict = {}
    site_q = {}
    for site in SITES:
        hist = site_history(result, case, site)
        t, c = last_cycle(hist["t"], hist, T)
        Q = time_average(t, c["Q"], T)
        vmax_mean = time_average(t, c["Vmax"], T)
        ext = spline_extrema(t, c["Vmax"], T)
        dext = spline_extrema(t, c["D"], T)
        site_q[site] = Q
        out[f"Q_{site}_ml_min"] = Q * ML_MIN
        out[f"D_{site}_mm"] = time_average(t, c["D"], T) * 1e3
        out[f"Vmean_{site}_cm_s"] = time_average(t, c["Vmean"], T) * 100
        out[f"Vmax_{site}_cm_s"] = vmax_mean * 100
        out[f"Vmax_peak_{site}_cm_s"] = ext.y_max * 100
        out[f"Vmax_nadir_{site}_cm_s"] = ext.y_min * 100
        out[f"PIV_{site}"] = (ext.y_max - ext.y_min) / vmax_mean if vmax_mean > 0 else float("nan")
        out[f"DPI_{site}"] = dext.y_max / dext.y_min - 1.0
        out[f"h_{site}"] = hist["h"]
        out[f"p_{site}_mmHg"] = time_average(t, c["p"], T) / MMHG
    out["Qsplit_DV_IUV"] = site_q["DVin"] / site_q["IUV"]
    out["Q_DV_over_Q_UV"] = site_q["DVin"] * ML_MIN / case.Q_UV_ml_min
    out["Q_UV_ml_min"] = case.Q_UV_ml_min
    t, c = last_cycle(result.t, {"p_uv": result.probes["IUV_in"]["p"]}, T)
    out["p_UV_mmHg"] = time_average(t, c["p_uv"], T) / MMHG
    out["p_IVC_mmHg"] = float(np.mean(ivc_signal(case)(t))) / MMHG  # the IVC pressure P0W(t), Eq. 8.22
    out["portocaval_gradient_mmHg"] = out["p_UV_mmHg"] - out["p_IVC_mmHg"]
    return out


def _window(fine, centre, half):
    return np.abs((fine - centre + 0.5) % 1.0 - 0.5) <= half


def dv_waveform_features(result, case: FetalCase) -> dict:
    """S peak, D peak and A nadir of the DV-inlet Vmax over the last cycle (Fig. 2.3a), cm/s and s.

    Each is searched in a phase window (s = t/T, circular) around the IVC-pressure feature that drives
    it (:data:`venosus.fetal.waveform.FEATURES`): S around the x descent, D around the y descent, A
    around the a wave, each +/- 0.15 T.
    """
    from scipy.interpolate import CubicSpline

    from venosus.fetal.waveform import FEATURES

    T = case.period_s
    hist = site_history(result, case, "DVin")
    t, c = last_cycle(hist["t"], hist, T)
    s = ((t - t[0]) / T) % 1.0
    order = np.argsort(s)
    ss, vv = s[order], c["Vmax"][order] * 100
    keep = np.concatenate([[True], np.diff(ss) > 1e-9])
    spline = CubicSpline(np.append(ss[keep], ss[keep][0] + 1), np.append(vv[keep], vv[keep][0]),
                         bc_type="periodic")
    fine = np.linspace(0, 1, 4000, endpoint=False)
    vf = spline(fine)
    centres = {name.split()[0]: s0 for name, s0, _, _ in FEATURES}
    out = {}
    for key, pick in (("S", np.argmax), ("D", np.argmax), ("A", np.argmin)):
        idx = np.nonzero(_window(fine, centres[key], 0.15))[0]
        i = idx[pick(vf[idx])]
        out[f"{key}_cm_s"] = float(vf[i])
        out[f"t_{key}_s"] = float(t[0] + fine[i] * T)
    return out
