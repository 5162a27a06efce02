"""What a fetal report states about a run, whatever its format (HTML page, terminal table).

The labels of the clinical outputs, the comparison with the case's thesis Table 8.4 row
(``case.thesis_case``), the inputs a scenario changes and the pressure drop across the IVC end.
:mod:`venosus.report.html` and ``venosus demo`` present them.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from venosus.fetal.case import FetalCase
from venosus.fetal.outputs import THESIS_INPUTS, last_cycle, thesis_reference, thesis_row
from venosus.units import MMHG

SITES = ("DVin", "DVout", "IUV", "LPV")
#: thesis inputs that both models share (listed in the table, not compared as results)
SHARED_INPUTS = {"h_DVin", "h_IUV"}
#: FetalCase fields that label a scenario rather than change the model (not "changed" parameters)
LABEL_FIELDS = {"name", "thesis_case"}

#: output key -> (description, unit)
LABELS = {
    "Qsplit_DV_IUV": ("DV shunt fraction of the IUV flow, Q_DV / Q_IUV", "-"),
    "Q_DV_over_Q_UV": ("DV shunt fraction of the umbilical flow, Q_DV / Q_UV", "-"),
    "Vmax_DVin_cm_s": ("time-averaged maximum velocity, DV inlet", "cm/s"),
    "Vmax_DVout_cm_s": ("time-averaged maximum velocity, DV outlet", "cm/s"),
    "Vmean_DVin_cm_s": ("time-averaged mean velocity, DV inlet", "cm/s"),
    "Vmean_DVout_cm_s": ("time-averaged mean velocity, DV outlet", "cm/s"),
    "PIV_DVin": ("pulsatility index for veins (Eq. 8.8), DV inlet", "-"),
    "PIV_DVout": ("pulsatility index for veins (Eq. 8.8), DV outlet", "-"),
    "DPI_DVin": ("diameter pulsatility index (Eq. 8.9), DV inlet", "-"),
    "DPI_DVout": ("diameter pulsatility index (Eq. 8.9), DV outlet", "-"),
    "h_DVin": ("velocity-profile coefficient Vmean/Vmax, DV inlet (input)", "-"),
    "h_IUV": ("velocity-profile coefficient Vmean/Vmax, IUV (input)", "-"),
    "portocaval_gradient_mmHg": ("portocaval pressure gradient, UV minus IVC (cycle means)", "mmHg"),
    "p_UV_mmHg": ("umbilical-vein pressure at the IUV inlet (cycle mean)", "mmHg"),
    "p_IVC_mmHg": ("IVC pressure P0W(t), Eq. 8.22 (cycle mean)", "mmHg"),
}


def digits(unit: str, key: str = "") -> int:
    return 1 if unit == "cm/s" else 3 if key.startswith("DPI") else 2


def changed_parameters(case: FetalCase) -> dict[str, tuple]:
    """Model inputs that differ from the 36-week reference case: name -> (value, reference value).

    The labels ``name`` and ``thesis_case`` (which thesis row a report compares with) are not inputs.
    """
    ref = FetalCase()
    return {f.name: (getattr(case, f.name), getattr(ref, f.name)) for f in dataclasses.fields(FetalCase)
            if f.name not in LABEL_FIELDS and getattr(case, f.name) != getattr(ref, f.name)}


def reference_source(case: FetalCase) -> str:
    """Which thesis result a report compares the case with (``case.thesis_case``), in words."""
    row = thesis_row(case)
    if row is None:
        return "no thesis Table 8.4 row: thesis_case 0, not a Table 8.4 case"
    base = thesis_row(2)
    labels = {"alpha0_DV_deg": ("alpha0_DV", "\u00b0"), "alpha0_IUV_deg": ("alpha0_IUV", "\u00b0"),
              "D_LPV_mm": ("D_LPV", " mm"), "D_DVin_mm": ("D_DVin", " mm"), "D_DVout_mm": ("D_DVout", " mm"),
              "D_IUV_mm": ("D_IUV", " mm")}
    extra = "".join(f", {name} = {row[k]:g}{unit}" for k, (name, unit) in labels.items() if row[k] != base[k])
    return f"thesis Table 8.4, case {row['case']} (3D FSI, PA_IVC = {row['PA_IVC_mmHg']:g} mmHg{extra})"


def thesis_input_differences(case: FetalCase) -> dict[str, tuple]:
    """Inputs of the case's Table 8.4 row that the case does not share: name -> (case value, thesis value).

    Empty when the scenario has the inputs of its thesis row (or has no row, ``thesis_case`` 0).
    """
    row = thesis_row(case)
    if row is None:
        return {}
    return {k: (getattr(case, k), row[k]) for k in THESIS_INPUTS
            if row.get(k) is not None and not np.isclose(getattr(case, k), row[k], rtol=1e-9, atol=1e-12)}


def comparison_rows(fres) -> list[dict]:
    """The outputs that the case's thesis Table 8.4 row reports (``case.thesis_case``): model, thesis,
    difference, relative difference. Empty for ``thesis_case`` 0 (no thesis row)."""
    reference = thesis_reference(fres.case)
    rows = []
    order = [k for k in LABELS if k in reference] + [k for k in reference if k not in LABELS]
    for key in order:
        ref = reference[key]
        model = fres.outputs.get(key)
        if model is None:
            continue
        desc, unit = LABELS.get(key, (key, ""))
        diff = float(model) - float(ref)
        # an input of both models (an h) is "shared" only where this case's input is the thesis row's
        # value; the model's output h is Eq. 8.5 of its own histories, equal to it up to the area pulsation
        shared = key in SHARED_INPUTS and bool(np.isclose(getattr(fres.case, key), ref, rtol=1e-9, atol=1e-12))
        rows.append({"key": key, "description": desc, "unit": unit, "model": float(model),
                     "thesis": float(ref), "difference": diff,
                     "relative_difference": diff / ref if ref else float("nan"),
                     "shared_input": shared})
    return rows


#: the outputs the comparison table lists (model only when a scenario has no thesis row)
COMPARED_OUTPUTS = tuple(k for k in LABELS if k in thesis_reference(2))


def ivc_end_drop(fres) -> dict:
    """Cycle-mean pressure drop across the IVC end (DV outlet -> P0W), split into R2 Q and the rest.

    In periodic state the capacitor carries no mean flow, so the mean drop is R1 <Q> + R2 <Q>: what is
    left after R2 <Q> is dissipated by the series impedance R1 = rho c / A of the matched 3WK.
    """
    case, res = fres.case, fres.result
    T = case.period_s
    t, c = last_cycle(res.t, {"p": res.probes["DVout"]["p"], "q": res.probes["DVout"]["q"]}, T)
    p_out = float(np.mean(c["p"])) / MMHG
    p_ivc = float(np.mean(case.ivc_forcing()(t))) / MMHG
    q_ml_s = float(np.mean(c["q"])) * 1e6
    r2 = case.Rc_IVC_mmHg_s_ml * q_ml_s
    total = p_out - p_ivc
    return {"p_DVout_mmHg": p_out, "p_IVC_mmHg": p_ivc, "drop_mmHg": total, "R2_part_mmHg": r2,
            "series_impedance_part_mmHg": total - r2,
            "portocaval_gradient_mmHg": fres.outputs.get("portocaval_gradient_mmHg", float("nan"))}


#: why the 1D model departs from the 3D FSI model, per kind of output (report.html, "Why the 1D model differs");
#: {drop}: :func:`ivc_end_drop`'s series-impedance part, {p_dvin} / {p_dvout}: the run's cycle-mean DV inlet
#: and outlet pressures (mmHg; 7.8 / 7.1 on the calibrated reference case, 5.9 / 5.3 on Table 8.3's ends)
DEPARTURE_REASONS = {
    "flow": "no 3D isthmus jet, and the Windkessel series impedance rho c/A that dissipates {drop:.2f} mmHg of "
            "mean pressure at the DV outlet",
    "velocity": "Vmax = Vmean/h with an assumed h, and the flow limited by the series impedance rho c/A",
    "pulsatility": "the pulsation of a 1D wave model with an assumed h (no 3D jet or secondary flow)",
    "diameter": "the wall law of a straight, locally loaded tube (stiff at the run's mean DV pressures, "
                "{p_dvout:.1f}-{p_dvin:.1f} mmHg), not the 3D solid",
}


def _kind(key: str) -> str:
    if key.startswith("DPI"):
        return "diameter"
    if key.startswith("PIV"):
        return "pulsatility"
    if key.startswith(("Vmax", "Vmean")):
        return "velocity"
    return "flow"


def lead(fres) -> tuple[str, str]:
    """(what is compared with what, where the model departs most and why): the first lines of the demo's
    terminal output and of report.html (whose section ``#differences`` explains the departures)."""
    rows = [r for r in comparison_rows(fres) if not r["shared_input"]]
    what = (f"Compared: the 1D model's time averages over its last cardiac cycle against "
            f"{reference_source(fres.case)}." if rows else
            f"The 1D model alone: {reference_source(fres.case)}.")
    if not rows:
        return what, ""
    worst = sorted(rows, key=lambda r: -abs(r["relative_difference"]))[:3]
    drop = ivc_end_drop(fres)["series_impedance_part_mmHg"]
    groups: dict[str, list[str]] = {}
    for r in worst:
        d = digits(r["unit"], r["key"])
        groups.setdefault(_kind(r["key"]), []).append(
            f"{r['key']} {r['model']:.{d}f} vs {r['thesis']:.{d}f} ({100 * r['relative_difference']:+.0f} %)")
    o = fres.outputs
    parts = [f"{', '.join(items)}: "
             f"{DEPARTURE_REASONS[kind].format(drop=drop, p_dvin=o['p_DVin_mmHg'], p_dvout=o['p_DVout_mmHg'])}"
             for kind, items in groups.items()]
    why = f"Largest departures: {'; '.join(parts)} (report.html, section 'Why the 1D model differs')."
    return what, why
