"""``report.html`` of a fetal run: one self-contained page (figures embedded as base64 data URIs,
inline style, no scripts or external resources) that opens offline in any browser.

The page's prose is here (figure captions, the note on the thesis column, why the 1D model differs
from the 3D FSI model); its tables are :mod:`venosus.report.tables`.
"""

from __future__ import annotations

import base64
import datetime as _dt
import html
import platform
from pathlib import Path

from venosus import __version__
from venosus.fetal.case import FetalCase
from venosus.fetal.outputs import thesis_reference
from venosus.report.data import (changed_parameters, lead, comparison_rows, ivc_end_drop, reference_source,
                                       thesis_input_differences)
from venosus.report.tables import (calibration_table, comparison_table, features_table, fmt,
                                         parameter_table, pfmt, site_table)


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
        f"<code>{esc(k)}</code> = {pfmt(v)} (reference {pfmt(r)})" for k, (v, r) in changed.items())
        + " from the reference case. ") if changed else ""
    if not n:
        return (f"<p class='note'>{said}This scenario is not a case of thesis Table 8.4 "
                "(<code>thesis_case</code> = 0), so there is no thesis row to compare with: the table lists "
                "the 1D model only.</p>")
    diffs = thesis_input_differences(case)
    if diffs:
        return (f"<p class='note'>{said}The thesis column is Table 8.4 case {n} (3D FSI), whose inputs differ "
                "from this scenario's in " + ", ".join(
                    f"<code>{esc(k)}</code> (scenario {pfmt(v)}, thesis {pfmt(r)})" for k, (v, r) in diffs.items())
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
    kpi_html = "".join(f"<div><span>{esc(n)}</span><b>{fmt(v, d)} <small>{u}</small></b></div>"
                       for n, v, u, d in kpis)
    figs = []
    caps = captions(case)
    for i, (name, path) in enumerate(figures.items(), start=1):
        title, cap = caps.get(name, (name, ""))
        figs.append(f'<figure id="fig-{Path(name).stem}">{_img(path, title)}<figcaption><b>Figure {i}. '
                    f'{esc(title)}.</b> {esc(cap)}</figcaption></figure>')
    scen = scenario or "reference"
    other = (f"<p>Pressures: umbilical vein {fmt(o.get('p_UV_mmHg'))} mmHg, IVC (mean P0W) "
             f"{fmt(o.get('p_IVC_mmHg'))} mmHg, portocaval gradient "
             f"{fmt(o.get('portocaval_gradient_mmHg'))} mmHg.</p>")
    rs = fres.result.summary
    run = (f"<p>Periodic state after {o.get('cycles')} cycles (cycle-to-cycle pressure change below "
           f"{case.tolerance_mmHg:g} mmHg) in {len(fres.calibration)} geometry-calibration pass(es); "
           f"relative mass error {fmt(o.get('mass_error_relative'))}; {rs.get('nodes', '?')} nodes, "
           f"{rs.get('steps', '?')} time steps in the last pass; wall time {fres.wall_time_s:.1f} s. "
           f"venosus {__version__}, Python {platform.python_version()}, "
           f"{_dt.datetime.now().strftime('%Y-%m-%d %H:%M')}.</p>")
    file_list = "".join(f"<li><code>{esc(f)}</code></li>" for f in files)
    lead_what, lead_why = lead(fres)
    suffix = " (report.html, section 'Why the 1D model differs')."
    if lead_why.endswith(suffix):  # in the page itself: a link to that section
        lead_why = esc(lead_why[:-len(suffix)]) + ' (<a href="#differences">why the 1D model differs</a>).'
    else:
        lead_why = esc(lead_why)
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
<p class="lead">{esc(lead_what)} {lead_why}</p>
<div class="kpi">{kpi_html}</div>

<h2 id="comparison">Clinical outputs and thesis reference</h2>
<p>Thesis reference: {esc(reference_source(case))}.</p>
{note}
{comparison_table(rows, case, o)}
<p class="muted">Velocities and indices are time averages over the last cardiac cycle (Sec. 8.3.4);
DV-inlet values are means over three sections of the 2 mm sample volume. The h rows are inputs
of both models (the 1D model takes h from a 3D result); where this scenario's h is that of its thesis
row they are marked "input", otherwise the difference is shown.</p>
{other}

<h2 id="figures">Figures</h2>
{''.join(figs)}

<h2 id="features">DV waveform features (Fig. 2.3a)</h2>
{features_table(fres)}

<h2 id="sites">All outputs by site</h2>
{site_table(o)}

<h2 id="differences">Why the 1D model differs from the 3D FSI model</h2>
{_differences_text(fres)}

<h2 id="parameters">Scenario parameters</h2>
<p>Scenario <code>{esc(scen)}</code>. Highlighted rows differ from the 36-week reference case
(thesis Tables 8.1-8.4 case 2 and Sec. 8.2.2).</p>
{parameter_table(case)}

<h2 id="run">Calibration and run</h2>
<p>The Table 8.4 diameters are loaded, time-averaged diameters; the unloaded areas of the wall laws are
calibrated until the cycle-mean diameters match them.</p>
{calibration_table(fres.calibration)}
{run}

<h2 id="reproduce">How to reproduce</h2>
<pre>make setup                      # creates .venv with venosus
.venv/bin/venosus demo --scenario {esc(scen)} --out demo-out
# or: .venv/bin/venosus fetal run {esc(scen)} --out OUT</pre>
<p>From Python:</p>
<pre>from venosus.fetal.scenarios import load_scenario
from venosus.fetal.run import run_case
from venosus.report.write import write_outputs
write_outputs(run_case(load_scenario("{esc(scen)}")), "demo-out")</pre>
<p>Files written next to this report:</p><ul>{file_list}</ul>
</body></html>
"""
