"""The outputs of a fetal run: ``summary.json``, ``histories.csv``, the figures and ``report.html``.

:func:`write_outputs` writes everything from a :class:`~venosus.fetal.run.FetalResult` (nothing is
rerun). ``report.html`` is self-contained (figures embedded as base64 data URIs, inline style, no
scripts or external resources) so that it opens offline in any browser. docs/fetal_report.md
describes the files.
"""

from __future__ import annotations

import base64
import csv
import dataclasses
import datetime as _dt
import html
import platform
from pathlib import Path

import numpy as np

from venosus import __version__
from venosus.fetal.case import FetalCase
from venosus.fetal.outputs import (ML_MIN, THESIS_INPUTS, ivc_signal, last_cycle, site_history, thesis_reference,
                                    thesis_row)
from venosus.fetal.plots import FIGURES
from venosus.io.results import write_json
from venosus.units import MMHG

SITES = ("DVin", "DVout", "IUV", "LPV")
SITE_NAMES = {"DVin": "DV inlet (isthmus, 2 mm sample volume)", "DVout": "DV outlet",
              "IUV": "intra-abdominal umbilical vein (midpoint)", "LPV": "left portal vein (midpoint)"}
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
FEATURE_NAMES = {"S": "S: peak in ventricular systole", "D": "D: peak in diastolic filling",
                 "A": "A: nadir in atrial contraction"}
SITE_COLUMNS = (("Q_{s}_ml_min", "Q", "ml/min", 1), ("D_{s}_mm", "D", "mm", 2),
                ("Vmean_{s}_cm_s", "Vmean", "cm/s", 1), ("Vmax_{s}_cm_s", "Vmax", "cm/s", 1),
                ("Vmax_peak_{s}_cm_s", "Vmax peak", "cm/s", 1), ("Vmax_nadir_{s}_cm_s", "Vmax nadir", "cm/s", 1),
                ("PIV_{s}", "PIV", "-", 2), ("DPI_{s}", "DPI", "-", 3), ("h_{s}", "h", "-", 2),
                ("p_{s}_mmHg", "p", "mmHg", 2))


# -- data -----------------------------------------------------------------------------------------------
def case_dict(case: FetalCase) -> dict:
    return dataclasses.asdict(case)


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
        # an input of both models is "shared" only where this case uses the thesis row's value
        shared = key in SHARED_INPUTS and bool(np.isclose(model, ref, rtol=1e-9, atol=1e-12))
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
    p_ivc = float(np.mean(ivc_signal(case)(t))) / MMHG
    q_ml_s = float(np.mean(c["q"])) * 1e6
    r2 = case.Rc_IVC_mmHg_s_ml * q_ml_s
    total = p_out - p_ivc
    return {"p_DVout_mmHg": p_out, "p_IVC_mmHg": p_ivc, "drop_mmHg": total, "R2_part_mmHg": r2,
            "series_impedance_part_mmHg": total - r2,
            "portocaval_gradient_mmHg": fres.outputs.get("portocaval_gradient_mmHg", float("nan"))}


def summary_dict(fres, files: list[str] | None = None) -> dict:
    """Flat clinical outputs and S/D/A features (Table 8.4 column names) plus case, calibration, run."""
    out: dict = {}
    out.update(fres.outputs)
    out.update(fres.features)
    rs = fres.result.summary
    out["case"] = case_dict(fres.case)
    out["changed_from_reference"] = {k: v for k, (v, _) in changed_parameters(fres.case).items()}
    out["calibration"] = list(fres.calibration)
    out["run"] = {"venosus_version": __version__, "created": _dt.datetime.now().isoformat(timespec="seconds"),
                  "wall_time_s": fres.wall_time_s, "python": platform.python_version(),
                  "solver": {k: rs[k] for k in ("t_end", "steps", "dt_min", "dt_max", "nodes", "cycles",
                                                "converged", "mass_error_relative", "cycle_change_Pa",
                                                "wall_time_s") if k in rs}}
    out["reference"] = {"source": reference_source(fres.case), "thesis_case": fres.case.thesis_case,
                        "values": thesis_reference(fres.case),
                        "input_differences": {k: list(v) for k, v in thesis_input_differences(fres.case).items()}}
    out["ivc_end"] = ivc_end_drop(fres)
    if files is not None:
        out["files"] = files
    return out


def history_columns(fres) -> dict[str, np.ndarray]:
    """t and the site histories of the whole run in clinical units; headers name the units."""
    case, res = fres.case, fres.result
    cols = {"t_s": np.asarray(res.t)}
    for s in SITES:
        h = site_history(res, case, s)
        cols[f"Q_{s}_ml_min"] = h["Q"] * ML_MIN
        cols[f"Vmean_{s}_cm_s"] = h["Vmean"] * 100
        cols[f"Vmax_{s}_cm_s"] = h["Vmax"] * 100
        cols[f"D_{s}_mm"] = h["D"] * 1e3
        cols[f"p_{s}_mmHg"] = h["p"] / MMHG
    cols["p_UV_mmHg"] = np.asarray(res.probes["IUV_in"]["p"]) / MMHG
    cols["p_IVC_P0W_mmHg"] = np.asarray(ivc_signal(case)(np.asarray(res.t))) / MMHG
    return cols


def write_histories(fres, path) -> Path:
    path = Path(path)
    cols = history_columns(fres)
    names = list(cols)
    data = np.column_stack([cols[n] for n in names])
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for row in data:
            w.writerow([f"{v:.7g}" for v in row])
    return path


# -- html -----------------------------------------------------------------------------------------------
def _fmt(v, digits: int = 2) -> str:
    if v is None:
        return "&ndash;"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        if not np.isfinite(v):
            return "&ndash;"
        if v != 0 and (abs(v) >= 1e4 or abs(v) < 10 ** -(digits + 1)):
            return f"{v:.3g}"
        return f"{v:.{digits}f}"
    return html.escape(str(v))


def _pfmt(v) -> str:
    """A parameter value as given (no padding zeros)."""
    if isinstance(v, str):
        return html.escape(v) if v else "&ndash;"
    if isinstance(v, float):
        return f"{v:.6g}"
    return html.escape(str(v))


def _digits(unit: str, key: str = "") -> int:
    return 1 if unit == "cm/s" else 3 if key.startswith("DPI") else 2


def _unit_of(name: str) -> str:
    for suffix, unit in (("_mm", "mm"), ("_mmHg_s_ml", "mmHg s/ml"), ("_ml_mmHg", "ml/mmHg"),
                         ("_mmHg", "mmHg"), ("_ml_min", "ml/min"), ("_Pa", "Pa"), ("_kg_m3", "kg/m\u00b3"),
                         ("_cP", "cP"), ("_s", "s"), ("_weeks", "weeks"), ("_per_mm", "1/mm")):
        if name.endswith(suffix):
            return unit
    return ""


def _img(path: Path, alt: str) -> str:
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return f'<img src="data:image/png;base64,{data}" alt="{html.escape(alt)}">'


CSS = """
body{font-family:-apple-system,"Segoe UI",Helvetica,Arial,sans-serif;color:#1d2733;max-width:1060px;
margin:24px auto;padding:0 18px;line-height:1.45;font-size:15px}
h1{font-size:1.55em;margin-bottom:.1em}h2{font-size:1.2em;border-bottom:2px solid #1f5fa8;padding-bottom:3px;
margin-top:1.8em}h3{font-size:1.02em;margin-bottom:.3em}
.sub{color:#566;margin-top:0}
table{border-collapse:collapse;margin:.6em 0 1em;font-size:.92em}
th,td{border:1px solid #cdd5de;padding:4px 9px;text-align:right}
th{background:#eef3f9;text-align:center}td.l,th.l{text-align:left}
tr:nth-child(even) td{background:#fafcfe}
.neg{color:#b03a2e}.pos{color:#1f6f43}.muted{color:#7a8794}
.kpi{display:flex;flex-wrap:wrap;gap:12px;margin:1em 0}
.kpi div{border:1px solid #cdd5de;border-radius:6px;padding:8px 14px;min-width:150px;background:#f7fafd}
.kpi b{display:block;font-size:1.35em;color:#1f5fa8}.kpi span{font-size:.85em;color:#566}
figure{margin:1.2em 0;text-align:center}figure img{max-width:100%;height:auto;border:1px solid #e3e8ee}
figcaption{font-size:.9em;color:#445;text-align:left;margin-top:.4em}
code,pre{font-family:Menlo,Consolas,monospace;font-size:.9em;background:#f3f5f8}
pre{padding:8px 12px;border-radius:4px;overflow-x:auto}
.note{background:#fff8e6;border-left:4px solid #d9822b;padding:8px 12px}
@media print{body{max-width:none}figure{page-break-inside:avoid}}
"""

def captions(case: FetalCase) -> dict[str, tuple[str, str]]:
    """Figure file name -> (title, caption), naming the case's thesis row (``case.thesis_case``)."""
    n = case.thesis_case
    vmax_line = "; the dotted line is the thesis time-averaged Vmax (Table 8.4 case {n})" if n else ""
    if n:
        flows = ("Time-averaged flows (ml/min). Q_UV and Q_HeL are inputs of both models (Sec. 8.2.2); "
                 f"the thesis bars apply the Table 8.4 case {n} split Q_DV/Q_IUV to the flow reaching the "
                 "junction, Q_UV \u2212 Q_HeL (Eq. 8.21).")
        comparison = (f"Model against thesis Table 8.4 case {n}",
                      "Key indices of the 1D model next to the 3D FSI results of the thesis "
                      f"(Table 8.4, case {n}): velocities (left) and dimensionless indices (right).")
    else:
        flows = ("Time-averaged flows (ml/min) of the 1D model. Q_UV and Q_HeL are inputs (Sec. 8.2.2). "
                 "This scenario is not a case of thesis Table 8.4, so there is no thesis split to show.")
        comparison = ("Key indices of the 1D model",
                      "Key indices of the 1D model: velocities (left) and dimensionless indices (right). "
                      "This scenario is not a case of thesis Table 8.4: there is no thesis row to compare with.")
    return {
        "dv_velocity.png": ("DV-inlet velocity and IVC pressure",
                            "Top: maximum velocity Vmax = Vmean / h at the DV inlet (the quantity a Doppler "
                            "trace shows; h is the case's velocity-profile coefficient) and the cross-section "
                            "mean velocity Vmean = Q/A that the 1D model computes, over the last two cycles, "
                            "with the S (systolic peak), D (diastolic peak) and A (atrial nadir) features of "
                            f"Fig. 2.3a{vmax_line.format(n=n)}. Bottom: the IVC pressure P0W(t) (Eq. 8.22) "
                            "that drives the pulsation, and the DV-inlet pressure."),
        "pressure_path.png": ("Pressure along the venous-return paths",
                              "Cycle-mean pressure (line, probes marked) and its minimum-maximum band over the "
                              "last cycle along the umbilical vein / IUV \u2192 DV \u2192 IVC path and the IUV "
                              "\u2192 LPV \u2192 right-liver (HeR) path. The squares are the downstream "
                              "pressures of the lumped ends (IVC: P0W(t) with its range; HeR: P0); the dotted "
                              "segment is the drop across the end's 3-element Windkessel."),
        "flow_distribution.png": ("Flow distribution", flows),
        "comparison.png": comparison,
    }


#: the captions of the reference case (Table 8.4 case 2)
CAPTIONS = captions(FetalCase())


def _comparison_table(rows, case: FetalCase, outputs: dict) -> str:
    n = case.thesis_case
    if not n:
        out = ['<table id="comparison-table"><tr><th class="l">index</th><th class="l">description</th>'
               '<th>unit</th><th>1D model</th><th>thesis FSI</th></tr>']
        for key in COMPARED_OUTPUTS:
            if key not in outputs:
                continue
            desc, unit = LABELS[key]
            d = _digits(unit, key)
            out.append(f'<tr><td class="l"><code>{html.escape(key)}</code></td>'
                       f'<td class="l">{html.escape(desc)}</td><td>{html.escape(unit)}</td>'
                       f'<td>{_fmt(outputs[key], d)}</td><td class="muted">no thesis row</td></tr>')
        out.append("</table>")
        return "\n".join(out)
    out = ['<table id="comparison-table"><tr><th class="l">index</th><th class="l">description</th><th>unit</th>'
           f'<th>1D model</th><th>thesis FSI<br>(Table 8.4 case {n})</th><th>difference<br>(model &minus; '
           'thesis)</th><th>relative<br>difference</th></tr>']
    for r in rows:
        d = _digits(r["unit"], r["key"])
        if r["shared_input"]:
            diff = rel = '<span class="muted">input</span>'
        else:
            cls = "neg" if r["difference"] < 0 else "pos"
            diff = f'<span class="{cls}">{r["difference"]:+.{d}f}</span>'
            rel = f'<span class="{cls}">{100 * r["relative_difference"]:+.0f} %</span>'
        out.append(f'<tr><td class="l"><code>{html.escape(r["key"])}</code></td>'
                   f'<td class="l">{html.escape(r["description"])}</td><td>{html.escape(r["unit"])}</td>'
                   f'<td>{_fmt(r["model"], d)}</td><td>{_fmt(r["thesis"], d)}</td><td>{diff}</td>'
                   f'<td>{rel}</td></tr>')
    out.append("</table>")
    return "\n".join(out)


def _site_table(o) -> str:
    head = "".join(f"<th>{lab}<br>({u})</th>" for _, lab, u, _ in SITE_COLUMNS)
    out = [f'<table><tr><th class="l">site</th>{head}</tr>']
    for s in SITES:
        cells = "".join(f"<td>{_fmt(o.get(k.format(s=s)), d)}</td>" for k, _, _, d in SITE_COLUMNS)
        out.append(f'<tr><td class="l">{html.escape(SITE_NAMES[s])}</td>{cells}</tr>')
    out.append("</table>")
    return "\n".join(out)


def _features_table(fres) -> str:
    T = fres.case.period_s
    t_end = float(fres.result.t[-1])
    out = ['<table><tr><th class="l">feature</th><th>Vmax (cm/s)</th><th>time in the last cycle (ms)</th>'
           '<th>phase t/T</th></tr>']
    for k in ("S", "D", "A"):
        v, t = fres.features.get(f"{k}_cm_s"), fres.features.get(f"t_{k}_s")
        if v is None or t is None:
            continue
        dt = t - (t_end - T)
        out.append(f'<tr><td class="l">{FEATURE_NAMES[k]}</td><td>{_fmt(v, 1)}</td><td>{dt * 1e3:.0f}</td>'
                   f'<td>{dt / T:.2f}</td></tr>')
    out.append("</table>")
    return "\n".join(out)


def _parameter_table(case: FetalCase) -> str:
    ref = FetalCase()
    out = ['<table><tr><th class="l">parameter</th><th>unit</th><th>this scenario</th>'
           '<th>reference (36 weeks)</th></tr>']
    for f in dataclasses.fields(FetalCase):
        v, r = getattr(case, f.name), getattr(ref, f.name)
        mark = ' style="font-weight:bold;background:#fff3d6"' if v != r and f.name != "name" else ""
        out.append(f'<tr{mark}><td class="l"><code>{f.name}</code></td><td>{_unit_of(f.name)}</td>'
                   f'<td class="l">{_pfmt(v)}</td><td class="l">{_pfmt(r)}</td></tr>')
    out.append("</table>")
    return "\n".join(out)


def _calibration_table(cal) -> str:
    out = ['<table><tr><th>iteration</th><th>cycles to periodic state</th><th>periodic</th>'
           '<th>largest diameter error</th></tr>']
    for c in cal:
        out.append(f"<tr><td>{c.get('iteration')}</td><td>{c.get('cycles')}</td><td>{_fmt(c.get('periodic'))}"
                   f"</td><td>{100 * c.get('max_diameter_error', float('nan')):.2f} %</td></tr>")
    out.append("</table>")
    return "\n".join(out)


def _differences_text(fres) -> str:
    drop = ivc_end_drop(fres)
    o = fres.outputs
    grad = drop["portocaval_gradient_mmHg"]
    share = drop["series_impedance_part_mmHg"] / grad if grad else float("nan")
    ref_split = thesis_reference(fres.case).get("Qsplit_DV_IUV")
    split_text = f"model {o.get('Qsplit_DV_IUV', float('nan')):.2f}" + (
        f" against {ref_split:.2f}, Table 8.4 case {fres.case.thesis_case}" if ref_split is not None
        else "; this scenario has no thesis row to compare with")
    items = [
        "<b>Cross-section mean velocity only.</b> The 1D model computes Vmean = Q/A. The maximum velocity a "
        "Doppler trace (and the thesis) reports is obtained as Vmax = Vmean / h with an <i>assumed</i> "
        f"velocity-profile coefficient (h_DVin = {fres.case.h_DVin:g}, taken from the 3D result); the "
        "profile itself is not computed, so Vmax and PIV inherit any error in h and in Vmean.",
        "<b>No 3D jet at the isthmus.</b> The 3D FSI model resolves the jet that forms at the narrow DV "
        "inlet, its vena contracta, the secondary (swirling) flow in the curved bifurcation and the "
        "separation at the IUV/DV/LPV junction. The 1D junction conserves mass and total pressure only; "
        "losses and the flow split that these 3D effects cause are absent, which shifts the DV shunt "
        f"fraction ({split_text}).",
        "<b>Windkessel series impedance.</b> Each outlet is a 3-element Windkessel whose series resistance "
        "is the characteristic impedance &rho;c/A of the vessel end (Eq. 8.16). In 1D this resistance also "
        "acts on the <i>mean</i> flow and dissipates a steady pressure drop: in this run the mean drop from "
        f"the DV outlet ({drop['p_DVout_mmHg']:.2f} mmHg) to the IVC pressure ({drop['p_IVC_mmHg']:.2f} "
        f"mmHg) is {drop['drop_mmHg']:.2f} mmHg, of which R2&middot;Q accounts for "
        f"{drop['R2_part_mmHg']:.3f} mmHg and &rho;c/A for {drop['series_impedance_part_mmHg']:.2f} mmHg "
        f"({100 * share:.0f} % of the portocaval gradient of {grad:.2f} mmHg). This drop limits the DV flow "
        "and its velocities.",
        "<b>Wall law of an idealised tube.</b> The pressure-area law of each 1D section follows from the "
        "thick-walled, straight-tube mechanics with the Table 8.2 materials, a D/H ratio and the axial "
        "pre-stretch, and is local: a section responds to its own pressure only. The 3D FSI wall is a solid "
        "continuum on the curved bifurcation of Fig. 8.2, where neighbouring sections and bending interact. "
        "The diameter pulsatility (DPI) is therefore that of a straight tube under the local pressure.",
        "<b>Geometry.</b> The DV is three conical 1D segments (D from the inlet to the outlet value); the "
        "curvature of the IUV (tract angle beta0, radius R0, Table 8.1) and the DV branch angle alpha0 do "
        "not enter the 1D model, so the angle cases of Table 8.4 (cases 4, 5) are the same 1D case.",
        "<b>Same inputs.</b> Both models use the Table 8.1-8.3 inputs, the flows of Sec. 8.2.2 and the IVC "
        "pressure P0W(t) of Eq. 8.22 (whose waveform is constructed from the features of Fig. 8.7).",
    ]
    return "<ul>" + "".join(f"<li>{i}</li>" for i in items) + "</ul>"


def _comparison_note(case: FetalCase) -> str:
    """What the thesis column of the comparison table is, and how the scenario's inputs relate to it."""
    esc = html.escape
    changed = changed_parameters(case)
    n = case.thesis_case
    said = ("This scenario changes " + ", ".join(
        f"<code>{esc(k)}</code> = {_pfmt(v)} (reference {_pfmt(r)})" for k, (v, r) in changed.items())
        + " from the reference case. ") if changed else ""
    if not n:
        return (f"<p class='note'>{said}This scenario is not a case of thesis Table 8.4 "
                "(<code>thesis_case</code> = 0), so there is no thesis row to compare with: the table lists "
                "the 1D model only.</p>")
    diffs = thesis_input_differences(case)
    if diffs:
        return (f"<p class='note'>{said}The thesis column is Table 8.4 case {n} (3D FSI), whose inputs differ "
                "from this scenario's in " + ", ".join(
                    f"<code>{esc(k)}</code> (scenario {_pfmt(v)}, thesis {_pfmt(r)})" for k, (v, r) in diffs.items())
                + ", so the differences below also contain the effect of these inputs.</p>")
    if not changed:
        return ("<p>This is the thesis reference case, so the thesis column is the 3D FSI result for the "
                f"same inputs (Table 8.4 case {n}).</p>")
    return (f"<p>{said}The thesis column is Table 8.4 case {n}, the 3D FSI result for the same Table 8.4 "
            "inputs (IVC pulsation, diameters, velocity-profile coefficients).</p>")


def render_html(fres, figures: dict[str, Path], files: list[str], scenario: str | None = None) -> str:
    case, o = fres.case, fres.outputs
    esc = html.escape
    rows = comparison_rows(fres)
    note = _comparison_note(case)
    kpis = [("Q_DV / Q_IUV", o.get("Qsplit_DV_IUV"), "", 2), ("Vmax DV inlet", o.get("Vmax_DVin_cm_s"), "cm/s", 1),
            ("PIV DV inlet", o.get("PIV_DVin"), "", 2),
            ("Portocaval gradient", o.get("portocaval_gradient_mmHg"), "mmHg", 2),
            ("Q_DV", o.get("Q_DVin_ml_min"), "ml/min", 1)]
    kpi_html = "".join(f"<div><span>{esc(n)}</span><b>{_fmt(v, d)} <small>{u}</small></b></div>"
                       for n, v, u, d in kpis)
    figs = []
    caps = captions(case)
    for i, (name, path) in enumerate(figures.items(), start=1):
        title, cap = caps.get(name, (name, ""))
        figs.append(f'<figure id="fig-{Path(name).stem}">{_img(path, title)}<figcaption><b>Figure {i}. '
                    f'{esc(title)}.</b> {esc(cap)}</figcaption></figure>')
    scen = scenario or "reference"
    other = (f"<p>Pressures: umbilical vein {_fmt(o.get('p_UV_mmHg'))} mmHg, IVC (mean P0W) "
             f"{_fmt(o.get('p_IVC_mmHg'))} mmHg, portocaval gradient "
             f"{_fmt(o.get('portocaval_gradient_mmHg'))} mmHg.</p>")
    rs = fres.result.summary
    run = (f"<p>Periodic state after {o.get('cycles')} cycles (cycle-to-cycle pressure change below "
           f"{case.tolerance_mmHg:g} mmHg) in {len(fres.calibration)} geometry-calibration pass(es); "
           f"relative mass error {_fmt(o.get('mass_error_relative'))}; {rs.get('nodes', '?')} nodes, "
           f"{rs.get('steps', '?')} time steps in the last pass; wall time {fres.wall_time_s:.1f} s. "
           f"venosus {__version__}, Python {platform.python_version()}, "
           f"{_dt.datetime.now().strftime('%Y-%m-%d %H:%M')}.</p>")
    file_list = "".join(f"<li><code>{esc(f)}</code></li>" for f in files)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>venosus fetal venous return: {esc(case.name)}</title>
<style>{CSS}</style></head>
<body>
<h1>Fetal venous return: {esc(case.name)}</h1>
<p class="sub">1D model of the umbilical vein, ductus venosus (DV) and left portal vein (LPV) at
{case.gestational_age_weeks:g} weeks, compared with the 3D fluid-structure-interaction (FSI) model of the
thesis. Generated by venosus {__version__}.</p>
<div class="kpi">{kpi_html}</div>

<h2 id="comparison">Clinical outputs and thesis reference</h2>
<p>Thesis reference: {esc(reference_source(case))}.</p>
{note}
{_comparison_table(rows, case, o)}
<p class="muted">Velocities and indices are time averages over the last cardiac cycle (Sec. 8.3.4);
DV-inlet values are means over three sections of the 2 mm sample volume. The h rows are inputs
of both models (the 1D model takes h from a 3D result); where this scenario's h is that of its thesis
row they are marked "input", otherwise the difference is shown.</p>
{other}

<h2 id="figures">Figures</h2>
{''.join(figs)}

<h2 id="features">DV waveform features (Fig. 2.3a)</h2>
{_features_table(fres)}

<h2 id="sites">All outputs by site</h2>
{_site_table(o)}

<h2 id="differences">Why the 1D model differs from the 3D FSI model</h2>
{_differences_text(fres)}

<h2 id="parameters">Scenario parameters</h2>
<p>Scenario <code>{esc(scen)}</code>. Highlighted rows differ from the 36-week reference case
(thesis Tables 8.1-8.4 case 2 and Sec. 8.2.2).</p>
{_parameter_table(case)}

<h2 id="run">Calibration and run</h2>
<p>The Table 8.4 diameters are loaded, time-averaged diameters; the unloaded areas of the wall laws are
calibrated until the cycle-mean diameters match them.</p>
{_calibration_table(fres.calibration)}
{run}

<h2 id="reproduce">How to reproduce</h2>
<pre>make setup                      # creates .venv with venosus
.venv/bin/venosus demo --scenario {esc(scen)} --out demo-out
# or: .venv/bin/venosus fetal run {esc(scen)} --out OUT</pre>
<p>From Python:</p>
<pre>from venosus.fetal.scenarios import load_scenario
from venosus.fetal.run import run_case
from venosus.fetal.report import write_outputs
write_outputs(run_case(load_scenario("{esc(scen)}")), "demo-out")</pre>
<p>Files written next to this report:</p><ul>{file_list}</ul>
</body></html>
"""


# -- everything -------------------------------------------------------------------------------------------
def write_outputs(fres, out_dir, scenario: str | None = None) -> dict[str, Path]:
    """Write summary.json, histories.csv, the PNG figures and report.html; return name -> path."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths: dict[str, Path] = {}
    figures = {name: fn(fres, out_dir / name) for name, fn in FIGURES.items()}
    paths["histories"] = write_histories(fres, out_dir / "histories.csv")
    files = ["summary.json", "histories.csv", *figures, "report.html"]
    paths["summary"] = write_json(out_dir / "summary.json", summary_dict(fres, files))
    for name, p in figures.items():
        paths[Path(name).stem] = p
    report = out_dir / "report.html"
    report.write_text(render_html(fres, figures, files, scenario), encoding="utf-8")
    paths["report"] = report
    return paths
