"""Figures of a fetal venous-return run (PNG, matplotlib Agg), clinical units on the axes.

Every function takes a :class:`~venosus.fetal.run.FetalResult` and a path and writes one PNG; nothing
is rerun. The figures use :class:`matplotlib.figure.Figure` directly (no pyplot state), so they are
safe in threads and in headless runs.

- :func:`dv_velocity_figure` -- DV-inlet maximum velocity Vmax = Vmean / h over the last two cycles
  with the S, D and A features (Fig. 2.3a), above the IVC pressure P0W(t) (Eq. 8.22) that drives it;
- :func:`pressure_path_figure` -- cycle-mean pressure and its min/max band along UV/IUV -> DV -> IVC
  and IUV -> LPV -> HeR, from the probes of the network;
- :func:`flow_figure` -- the flow distribution Q_UV, Q_HeL, Q_IUV, Q_DV, Q_LPV (ml/min), model next to
  the thesis split of the case's Table 8.4 row (``case.thesis_case``);
- :func:`comparison_figure` -- key indices, model against that thesis row.

A case with ``thesis_case`` 0 (not a Table 8.4 case) has no thesis values: the figures show the model
only and say so.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from venosus.fetal.network import DV_SEGMENTS
from venosus.fetal.outputs import last_cycle, site_history, thesis_reference
from venosus.units import MMHG

MODEL_COLOUR = "#1f5fa8"
THESIS_COLOUR = "#d9822b"
IVC_COLOUR = "#7a3b8f"
LPV_COLOUR = "#2e8b57"
DPI = 150

#: the two paths of the pressure figure: (label, vessels in order, lumped end, colour)
PATHS = (("UV/IUV \u2192 DV \u2192 IVC", ("IUV",) + tuple(f"DV{k + 1}" for k in range(DV_SEGMENTS)), "IVC",
          MODEL_COLOUR),
         ("IUV \u2192 LPV \u2192 HeR", ("IUV", "LPV"), "HeR", LPV_COLOUR))

#: key indices of the comparison figure: (output key, label) by panel
COMPARE_VELOCITIES = (("Vmax_DVin_cm_s", "time-avg. Vmax DV inlet"), ("Vmean_DVin_cm_s", "time-avg. Vmean DV inlet"),
                      ("Vmax_DVout_cm_s", "time-avg. Vmax DV outlet"), ("Vmean_DVout_cm_s", "time-avg. Vmean DV outlet"))
COMPARE_INDICES = (("Qsplit_DV_IUV", "Q_DV / Q_IUV"), ("Q_DV_over_Q_UV", "Q_DV / Q_UV"),
                   ("PIV_DVin", "PIV DV inlet"), ("PIV_DVout", "PIV DV outlet"),
                   ("DPI_DVin", "DPI DV inlet"), ("DPI_DVout", "DPI DV outlet"))


def _figure(w: float, h: float, rows: int = 1, cols: int = 1, **kw):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(w, h), dpi=DPI, layout="constrained")
    axes = fig.subplots(rows, cols, **kw)
    return fig, axes


def _style(ax) -> None:
    ax.grid(True, color="0.88", lw=0.6)
    ax.set_axisbelow(True)
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)


def _save(fig, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format="png", dpi=DPI, facecolor="white")
    return path


def _period(fres) -> float:
    return fres.case.period_s


# -- (a) DV velocity and IVC pressure -------------------------------------------------------------------
def dv_velocity_figure(fres, path) -> Path:
    """Vmax (and Vmean) at the DV inlet over the last two cycles, S/D/A marked; P0W(t) below."""
    case, res, feat = fres.case, fres.result, fres.features
    T = _period(fres)
    hist = site_history(res, case, "DVin")
    t = np.asarray(res.t)
    t0 = t[-1] - 2.0 * T
    m = t >= t0 - 1e-9 * T
    tt = t[m] - t0
    vmax = hist["Vmax"][m] * 100
    vmean = hist["Vmean"][m] * 100
    p_ivc = np.asarray(case.ivc_forcing()(t[m])) / MMHG
    p_dv = hist["p"][m] / MMHG

    fig, (ax, bx) = _figure(8.0, 6.2, 2, 1, sharex=True, gridspec_kw={"height_ratios": [1.6, 1.0]})
    ax.plot(tt, vmax, color=MODEL_COLOUR, lw=2.0, label=f"Vmax = Vmean/h (h = {hist['h']:g})")
    ax.plot(tt, vmean, color=MODEL_COLOUR, lw=1.0, ls="--", alpha=0.8, label="Vmean = Q/A (1D)")
    ref = thesis_reference(case).get("Vmax_DVin_cm_s")
    if ref is not None:
        ax.axhline(ref, color=THESIS_COLOUR, lw=1.2, ls=":",
                   label=f"thesis: time-averaged Vmax {ref:g} cm/s (Table 8.4 case {case.thesis_case}, 3D FSI)")
    colours = {"S": "#c0392b", "D": "#27ae60", "A": "#8e44ad"}
    for key in ("S", "D", "A"):
        v = feat.get(f"{key}_cm_s")
        tk = feat.get(f"t_{key}_s")
        if v is None or tk is None:
            continue
        for shift in (0.0, -T):
            x = tk + shift - t0
            if not (-1e-9 <= x <= 2 * T + 1e-9):
                continue
            ax.plot([x], [v], "o", ms=7, color=colours[key], zorder=5)
            ax.annotate(f"{key}\n{v:.0f}", (x, v), xytext=(0, 10 if key != "A" else -28),
                        textcoords="offset points", ha="center", fontsize=9, fontweight="bold",
                        color=colours[key])
            for a in (ax, bx):
                a.axvline(x, color=colours[key], lw=0.7, ls=":", alpha=0.7)
    ax.axvline(T, color="0.5", lw=0.8)
    ax.set_ylabel("DV-inlet velocity (cm/s)")
    v_lo = min(float(np.min(vmax)), float(np.min(vmean)), 0.0)
    v_hi = max(float(np.max(vmax)), ref or 0.0)
    span = v_hi - v_lo
    ax.set_ylim(v_lo - (0.25 * span if v_lo < 0 else 0.0), v_hi + 0.18 * span)
    if v_lo < 0:
        ax.axhline(0.0, color="0.3", lw=0.8)  # reversed flow below
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncols=3, fontsize=8, frameon=False)
    fig.suptitle(f"Ductus venosus inlet velocity, last two cycles (T = {T * 1000:.0f} ms)\n{case.name}",
                 fontsize=10)
    _style(ax)

    bx.plot(tt, p_ivc, color=IVC_COLOUR, lw=1.8, label="IVC pressure P0W(t) (Eq. 8.22)")
    bx.plot(tt, p_dv, color=MODEL_COLOUR, lw=1.2, label="DV-inlet pressure (model)")
    bx.set_ylabel("pressure (mmHg)")
    bx.set_xlabel("time (s), last two cardiac cycles")
    bx.set_xlim(0, 2 * T)
    bx.legend(loc="best", fontsize=8, framealpha=0.9)
    _style(bx)
    return _save(fig, path)


# -- (b) pressures along the paths --------------------------------------------------------------------------
def path_pressures(fres) -> list[dict]:
    """Cycle-mean, min and max pressure (mmHg) at the probes along each path of :data:`PATHS`.

    Each path is ``{"label", "vessels": [(name, x0_mm, x1_mm)], "x_mm", "mean", "min", "max",
    "probes", "end": {"name", "x_mm", "mean", "min", "max"}}``, x measured from the IUV inlet.
    """
    net, res, case = fres.network, fres.result, fres.case
    T = _period(fres)
    vessels = {v.name: v for v in net.vessels}
    out = []
    for label, names, end, colour in PATHS:
        names = [n for n in names if n in vessels]
        offsets, x = {}, 0.0
        for n in names:
            offsets[n] = x
            x += vessels[n].length * 1e3
        pts = {}
        for probe in net.probes:
            if probe.vessel not in offsets or probe.name not in res.probes:
                continue
            xp = round(offsets[probe.vessel] + probe.fraction * vessels[probe.vessel].length * 1e3, 6)
            if xp in pts:
                continue  # two probes at one place (e.g. IUV and mid_IUV)
            _, c = last_cycle(res.t, {"p": res.probes[probe.name]["p"]}, T)
            p = c["p"] / MMHG
            pts[xp] = (probe.name, float(np.mean(p)), float(np.min(p)), float(np.max(p)))
        xs = sorted(pts)
        tc, _ = last_cycle(res.t, {}, T)
        if end == "IVC":
            pe = np.asarray(case.ivc_forcing()(tc)) / MMHG
            end_name = "IVC, P0W(t)"
        else:
            pe = np.full(len(tc), case.P0_HeR_mmHg)
            end_name = "HeR, P0"
        out.append({"label": label, "colour": colour,
                    "vessels": [(n, offsets[n], offsets[n] + vessels[n].length * 1e3) for n in names],
                    "x_mm": np.array(xs), "probes": [pts[k][0] for k in xs],
                    "mean": np.array([pts[k][1] for k in xs]), "min": np.array([pts[k][2] for k in xs]),
                    "max": np.array([pts[k][3] for k in xs]),
                    "end": {"name": end_name, "x_mm": x, "mean": float(np.mean(pe)),
                            "min": float(np.min(pe)), "max": float(np.max(pe))}})
    return out


def pressure_path_figure(fres, path) -> Path:
    """Cycle-mean pressure (line) and min-max band along the two paths, with the lumped ends."""
    paths = path_pressures(fres)
    fig, ax = _figure(8.0, 4.8)
    gap = 3.0  # mm between the last vessel probe and the lumped end marker
    shown = set()
    for k, pth in enumerate(paths):
        c = pth["colour"]
        ax.fill_between(pth["x_mm"], pth["min"], pth["max"], color=c, alpha=0.18, lw=0)
        ax.plot(pth["x_mm"], pth["mean"], "-o", color=c, ms=4, lw=1.8, label=f"{pth['label']}: cycle mean")
        e = pth["end"]
        xe = e["x_mm"] + gap
        ax.plot([pth["x_mm"][-1], xe], [pth["mean"][-1], e["mean"]], ":", color=c, lw=1.2)
        yerr = [[max(0.0, e["mean"] - e["min"])], [max(0.0, e["max"] - e["mean"])]]
        ax.errorbar([xe], [e["mean"]], yerr=yerr, fmt="s", color=c, ms=7, capsize=4, lw=1.4)
        ax.annotate(f"{e['name']}\nmean {e['mean']:.1f}", (xe, e["mean"]),
                    xytext=(8, 0) if k == 0 else (0, -12), textcoords="offset points",
                    ha="left" if k == 0 else "center", va="center" if k == 0 else "top", fontsize=8, color=c)
    # vessel extents: the DV path on the upper row, the LPV on the lower one (IUV shared)
    ymax = max(max(float(np.max(p["max"])), p["end"]["max"]) for p in paths)
    ymin = min(min(float(np.min(p["min"])), p["end"]["min"]) for p in paths)
    span = ymax - ymin
    ax.set_ylim(ymin - 0.08 * span, ymax + 0.25 * span)
    for row, pth in enumerate(paths):
        yl = ymax + (0.17 - 0.09 * row) * span
        for name, x0, x1 in pth["vessels"]:
            if name in shown:
                continue
            shown.add(name)
            ax.annotate("", (x0, yl), (x1, yl), arrowprops={"arrowstyle": "|-|", "color": pth["colour"],
                                                             "lw": 0.8, "shrinkA": 0, "shrinkB": 0,
                                                             "mutation_scale": 3})
            ax.text(0.5 * (x0 + x1), yl, name, ha="center", va="bottom", fontsize=8, color=pth["colour"])
            ax.axvline(x1, color=pth["colour"], lw=0.5, alpha=0.35)
    xmax = max(p["end"]["x_mm"] for p in paths) + gap
    ax.set_xlim(-1.0, xmax + 9.0)
    ax.plot([], [], color="0.5", alpha=0.3, lw=6, label="min-max over the cycle")
    ax.plot([], [], ":s", color="0.4", ms=5, label="lumped end: 3-element Windkessel, downstream pressure")
    p_uv = paths[0]["mean"][0]
    ax.annotate("UV (IUV inlet)", (paths[0]["x_mm"][0], p_uv), xytext=(4, -14), textcoords="offset points",
                fontsize=8, color="0.3")
    ax.set_xlabel("distance from the IUV inlet (umbilical vein) along the path (mm)")
    ax.set_ylabel("pressure (mmHg)")
    ax.set_title(f"Pressure along the venous-return paths (last cycle)\n{fres.case.name}", fontsize=10)
    ax.legend(loc="lower left", fontsize=8, framealpha=0.9)
    _style(ax)
    return _save(fig, path)


# -- (c) flow distribution -------------------------------------------------------------------------------
def flow_distribution(fres) -> dict:
    """Model and thesis-split flows (ml/min): Q_UV, Q_HeL, Q_IUV, Q_DV, Q_LPV.

    The thesis column applies the split Q_DV / Q_IUV of the case's Table 8.4 row (``thesis_case``) to this
    case's flow reaching the junction, Q_UV - Q_HeL (Eq. 8.21): Q_UV and Q_HeL are inputs of both models.
    ``thesis`` is None when the case has no thesis row (``thesis_case`` 0).
    """
    case, o = fres.case, fres.outputs
    q0 = case.Q0_ml_min
    split = thesis_reference(case).get("Qsplit_DV_IUV")
    model = {"Q_UV": case.Q_UV_ml_min, "Q_HeL": case.Q_HeL_ml_min, "Q_IUV": o["Q_IUV_ml_min"],
             "Q_DV": o["Q_DVin_ml_min"], "Q_LPV": o["Q_LPV_ml_min"]}
    if split is None:
        return {"model": model, "thesis": None}
    thesis = {"Q_UV": case.Q_UV_ml_min, "Q_HeL": case.Q_HeL_ml_min, "Q_IUV": q0,
              "Q_DV": split * q0, "Q_LPV": (1.0 - split) * q0}
    return {"model": model, "thesis": thesis}


FLOW_LABELS = {"Q_UV": "Q_UV  umbilical vein (placenta)", "Q_HeL": "Q_HeL  left liver lobe",
               "Q_IUV": "Q_IUV  to the DV/LPV junction", "Q_DV": "Q_DV  ductus venosus \u2192 IVC",
               "Q_LPV": "Q_LPV  left portal vein \u2192 right lobe"}


def flow_figure(fres, path) -> Path:
    d = flow_distribution(fres)
    n = fres.case.thesis_case
    keys = list(FLOW_LABELS)
    y = np.arange(len(keys))[::-1]
    fig, ax = _figure(8.0, 4.4)
    if d["thesis"] is None:
        h = 0.6
        all_bars = [ax.barh(y, [d["model"][k] for k in keys], h, color=MODEL_COLOUR, label="1D model")]
    else:
        h = 0.38
        bm = ax.barh(y + h / 2, [d["model"][k] for k in keys], h, color=MODEL_COLOUR, label="1D model")
        bt = ax.barh(y - h / 2, [d["thesis"][k] for k in keys], h, color=THESIS_COLOUR,
                     label=f"thesis (3D FSI, Table 8.4 case {n} split)")
        all_bars = [bm, bt]
    xmax = max(d["model"]["Q_UV"], (d["thesis"] or d["model"])["Q_UV"]) * 1.15
    for bars in all_bars:
        for b in bars:
            ax.text(b.get_width() + 0.01 * xmax, b.get_y() + b.get_height() / 2, f"{b.get_width():.1f}",
                    va="center", fontsize=8)
    ax.set_yticks(y, [FLOW_LABELS[k] for k in keys], fontsize=9)
    ax.set_xlabel("time-averaged flow (ml/min)")
    ax.set_xlim(0, xmax)
    o = fres.outputs
    thesis = (f"{d['thesis']['Q_DV'] / d['thesis']['Q_IUV']:.2f} (thesis, Table 8.4 case {n})"
              if d["thesis"] is not None else "no thesis row")
    ax.set_title(f"Flow distribution: Q_DV / Q_IUV = {o['Qsplit_DV_IUV']:.2f} (model), {thesis}\n"
                 "Q_UV and Q_HeL are inputs (Sec. 8.2.2); Q_IUV = Q_UV \u2212 Q_HeL (Eq. 8.21)", fontsize=10)
    ax.legend(loc="lower right", fontsize=8, framealpha=0.9)
    _style(ax)
    ax.grid(False, axis="y")
    return _save(fig, path)


# -- (d) model vs thesis --------------------------------------------------------------------------------
def comparison_figure(fres, path) -> Path:
    """Key indices, the 1D model next to the case's thesis Table 8.4 row (model only without a row)."""
    o = fres.outputs
    ref = thesis_reference(fres.case)
    n = fres.case.thesis_case
    fig, (ax, bx) = _figure(9.0, 4.4, 1, 2, gridspec_kw={"width_ratios": [1.0, 1.4]})
    for a, items, unit in ((ax, COMPARE_VELOCITIES, "time-averaged velocity (cm/s)"),
                           (bx, COMPARE_INDICES, "index (dimensionless)")):
        items = [(k, lab) for k, lab in items if k in o and (k in ref or not ref)]
        x = np.arange(len(items))
        model = [o[k] for k, _ in items]
        if ref:
            w = 0.38
            thesis = [ref[k] for k, _ in items]
            all_bars = [a.bar(x - w / 2, model, w, color=MODEL_COLOUR, label="1D model"),
                        a.bar(x + w / 2, thesis, w, color=THESIS_COLOUR,
                              label=f"thesis FSI (Table 8.4 case {n})")]
        else:
            thesis = []
            all_bars = [a.bar(x, model, 0.6, color=MODEL_COLOUR, label="1D model")]
        for bars in all_bars:
            for b in bars:
                v = b.get_height()
                a.text(b.get_x() + b.get_width() / 2, v, f"{v:.2f}" if abs(v) < 10 else f"{v:.0f}",
                       ha="center", va="bottom", fontsize=7)
        a.set_xticks(x, [lab for _, lab in items], rotation=30, ha="right", fontsize=8)
        a.set_ylabel(unit)
        top = max(model + thesis)
        a.set_ylim(min(0.0, min(model) * 1.2), top * 1.3)
        _style(a)
        a.grid(False, axis="x")
    bx.legend(loc="upper center", fontsize=8, framealpha=0.9, ncols=2)
    title = ("Key indices: 1D model against the thesis 3D FSI model" if ref else
             "Key indices of the 1D model (no thesis Table 8.4 row for this scenario)")
    fig.suptitle(f"{title}\n{fres.case.name}", fontsize=10)
    return _save(fig, path)


#: file name -> figure function, in report order
FIGURES = {"dv_velocity.png": dv_velocity_figure, "pressure_path.png": pressure_path_figure,
           "flow_distribution.png": flow_figure, "comparison.png": comparison_figure}


def write_figures(fres, out_dir) -> dict[str, Path]:
    out_dir = Path(out_dir)
    return {name: fn(fres, out_dir / name) for name, fn in FIGURES.items()}
