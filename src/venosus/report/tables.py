"""The tables of ``report.html`` as HTML fragments, and the formatting of their values.

Each table function returns one ``<table>``; :func:`fmt` and :func:`pfmt` write a result and a
parameter value (HTML-escaped). The page around them is :mod:`venosus.report.html`.
"""

from __future__ import annotations

import dataclasses
import html

import numpy as np

from venosus.fetal.case import FetalCase
from venosus.report.data import COMPARED_OUTPUTS, LABELS, SITES, digits

SITE_NAMES = {"DVin": "DV inlet (isthmus, 2 mm sample volume)", "DVout": "DV outlet",
              "IUV": "intra-abdominal umbilical vein (midpoint)", "LPV": "left portal vein (midpoint)"}
FEATURE_NAMES = {"S": "S: peak in ventricular systole", "D": "D: peak in diastolic filling",
                 "A": "A: nadir in atrial contraction"}
SITE_COLUMNS = (("Q_{s}_ml_min", "Q", "ml/min", 1), ("D_{s}_mm", "D", "mm", 2),
                ("Vmean_{s}_cm_s", "Vmean", "cm/s", 1), ("Vmax_{s}_cm_s", "Vmax", "cm/s", 1),
                ("Vmax_peak_{s}_cm_s", "Vmax peak", "cm/s", 1), ("Vmax_nadir_{s}_cm_s", "Vmax nadir", "cm/s", 1),
                ("PIV_{s}", "PIV", "-", 2), ("DPI_{s}", "DPI", "-", 3), ("h_{s}", "h", "-", 2),
                ("p_{s}_mmHg", "p", "mmHg", 2))


def fmt(v, digits: int = 2) -> str:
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


def pfmt(v) -> str:
    """A parameter value as given (no padding zeros)."""
    if isinstance(v, str):
        return html.escape(v) if v else "&ndash;"
    if isinstance(v, float):
        return f"{v:.6g}"
    return html.escape(str(v))


def _unit_of(name: str) -> str:
    for suffix, unit in (("_mm", "mm"), ("_mmHg_s_ml", "mmHg s/ml"), ("_ml_mmHg", "ml/mmHg"),
                         ("_mmHg", "mmHg"), ("_ml_min", "ml/min"), ("_Pa", "Pa"), ("_kg_m3", "kg/m\u00b3"),
                         ("_cP", "cP"), ("_s", "s"), ("_weeks", "weeks"), ("_per_mm", "1/mm")):
        if name.endswith(suffix):
            return unit
    return ""


def comparison_table(rows, case: FetalCase, outputs: dict) -> str:
    n = case.thesis_case
    if not n:
        out = ['<table id="comparison-table"><tr><th class="l">index</th><th class="l">description</th>'
               '<th>unit</th><th>1D model</th><th>thesis FSI</th></tr>']
        for key in COMPARED_OUTPUTS:
            if key not in outputs:
                continue
            desc, unit = LABELS[key]
            d = digits(unit, key)
            out.append(f'<tr><td class="l"><code>{html.escape(key)}</code></td>'
                       f'<td class="l">{html.escape(desc)}</td><td>{html.escape(unit)}</td>'
                       f'<td>{fmt(outputs[key], d)}</td><td class="muted">no thesis row</td></tr>')
        out.append("</table>")
        return "\n".join(out)
    out = ['<table id="comparison-table"><tr><th class="l">index</th><th class="l">description</th><th>unit</th>'
           f'<th>1D model</th><th>thesis FSI<br>(Table 8.4 case {n})</th><th>difference<br>(model &minus; '
           'thesis)</th><th>relative<br>difference</th></tr>']
    for r in rows:
        d = digits(r["unit"], r["key"])
        if r["shared_input"]:
            diff = rel = '<span class="muted">input</span>'
        else:
            cls = "neg" if r["difference"] < 0 else "pos"
            diff = f'<span class="{cls}">{r["difference"]:+.{d}f}</span>'
            rel = f'<span class="{cls}">{100 * r["relative_difference"]:+.0f} %</span>'
        out.append(f'<tr><td class="l"><code>{html.escape(r["key"])}</code></td>'
                   f'<td class="l">{html.escape(r["description"])}</td><td>{html.escape(r["unit"])}</td>'
                   f'<td>{fmt(r["model"], d)}</td><td>{fmt(r["thesis"], d)}</td><td>{diff}</td>'
                   f'<td>{rel}</td></tr>')
    out.append("</table>")
    return "\n".join(out)


def site_table(o) -> str:
    head = "".join(f"<th>{lab}<br>({u})</th>" for _, lab, u, _ in SITE_COLUMNS)
    out = [f'<table><tr><th class="l">site</th>{head}</tr>']
    for s in SITES:
        cells = "".join(f"<td>{fmt(o.get(k.format(s=s)), d)}</td>" for k, _, _, d in SITE_COLUMNS)
        out.append(f'<tr><td class="l">{html.escape(SITE_NAMES[s])}</td>{cells}</tr>')
    out.append("</table>")
    return "\n".join(out)


def features_table(fres) -> str:
    T = fres.case.period_s
    t_end = float(fres.result.t[-1])
    out = ['<table><tr><th class="l">feature</th><th>Vmax (cm/s)</th><th>time in the last cycle (ms)</th>'
           '<th>phase t/T</th></tr>']
    for k in ("S", "D", "A"):
        v, t = fres.features.get(f"{k}_cm_s"), fres.features.get(f"t_{k}_s")
        if v is None or t is None:
            continue
        dt = t - (t_end - T)
        out.append(f'<tr><td class="l">{FEATURE_NAMES[k]}</td><td>{fmt(v, 1)}</td><td>{dt * 1e3:.0f}</td>'
                   f'<td>{dt / T:.2f}</td></tr>')
    out.append("</table>")
    return "\n".join(out)


def parameter_table(case: FetalCase) -> str:
    ref = FetalCase()
    out = ['<table><tr><th class="l">parameter</th><th>unit</th><th>this scenario</th>'
           '<th>reference (36 weeks)</th></tr>']
    for f in dataclasses.fields(FetalCase):
        v, r = getattr(case, f.name), getattr(ref, f.name)
        mark = ' style="font-weight:bold;background:#fff3d6"' if v != r and f.name != "name" else ""
        out.append(f'<tr{mark}><td class="l"><code>{f.name}</code></td><td>{_unit_of(f.name)}</td>'
                   f'<td class="l">{pfmt(v)}</td><td class="l">{pfmt(r)}</td></tr>')
    out.append("</table>")
    return "\n".join(out)


def calibration_table(cal) -> str:
    out = ['<table><tr><th>iteration</th><th>cycles to periodic state</th><th>periodic</th>'
           '<th>largest diameter error</th></tr>']
    for c in cal:
        out.append(f"<tr><td>{c.get('iteration')}</td><td>{c.get('cycles')}</td><td>{fmt(c.get('periodic'))}"
                   f"</td><td>{100 * c.get('max_diameter_error', float('nan')):.2f} %</td></tr>")
    out.append("</table>")
    return "\n".join(out)
