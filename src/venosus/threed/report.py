"""Reduction of a bifurcation CFD run to the Table 8.4 columns, plus figures and history CSV.

Over the closed last cardiac cycle (period T, samples from its start to its end, one record),
with the indices of :func:`venosus.clinical.sites.site_indices` (the 1D model's outputs use the same):

* ``Qsplit_DV_IUV`` = mean Q through Gamma_DV / mean Q into Gamma_IUV (Eq. 8.6 means);
* ``h_X`` = Q-bar / (Vmax-bar A-bar) (Eq. 8.5) at section X; ``h_DVin``, ``Vmax_DVin_cm_s``,
  ``Vmean_DVin_cm_s`` and ``PIV_DVin`` are means over the three DV-inlet sections (2 mm sample
  volume, :func:`venosus.clinical.sites.sample_volume`); ``Vmean`` is Q/A per instant, then cycle-averaged;
* ``PIV_X`` = (max Vmax - min Vmax) / Vmax-bar (Eq. 8.8) with spline extrema (Sec. 8.3.4);
* ``DPI_*`` are null: the walls are rigid.

Convergence of the initialisation (:func:`convergence`): ``Q_IUV_mean_ml_min``, the last cycle's
mean IUV inflow, and ``Q_IUV_vs_Q0_relative`` = (that - Q0) / Q0 (the UV compartment delivers Q0 on
average once the run is periodic, Eq. 8.21); ``periodicity``, the relative change
(last - previous) / |last| of the cycle-mean face flows Q_IUV, Q_DV, Q_LPV and of h_DVin between the
last two cycles, each reduced exactly as the last one (null for a single cycle);
``step_oscillation``, each section's step-to-step alternation of Vmax over the last cycle relative to
its mean (:func:`step_oscillation`), and ``oscillating``, those above :data:`STEP_OSCILLATION_LIMIT`
(the time scheme does not resolve the flow there: extrapolated convection on fine grids).

Figures: ``velocity_profiles.png``, u.n over the DV sections at the instants t1-t4 of Fig. 8.8
(from Vmax at the isthmus section DVin_0: t1 the A nadir = cycle minimum, t2 the S peak, t3 the ES
nadir, t4 the D peak; t2 and t4 are the two largest local maxima, in cycle order after t1, t3 the
minimum between them), and ``histories.png`` (face flows and pressures, Vmax at DVin_0).
"""

from __future__ import annotations

import csv

import numpy as np

from venosus.clinical.indices import time_average
from venosus.clinical.sites import SiteIndices, sample_volume, site_indices
from venosus.thesis import case_inputs, table_8_4
from venosus.units import ML_PER_MIN

DVIN = ("DVin_0", "DVin_1", "DVin_2")
SECTIONS = (*DVIN, "DVout", "IUV", "LPV")


def thesis_cfd(case: int) -> dict | None:
    """The thesis' rigid-CFD outputs of ``case`` (Table 8.4, CFD rows: cases 1, 6, 9); None otherwise."""
    for row in table_8_4("CFD"):
        if row.case == case:
            return {k: v for k, v in row.outputs.items() if v is not None}
    return None


def _window(hist, last_start):
    """The closed last cycle ``[t0, t0 + T]``: its start point (the sample before ``last_start``) and
    its samples, reduced as one record (:mod:`venosus.clinical.sites`)."""
    i0 = max(last_start - 1, 0)
    return i0, np.asarray(hist["t_s"][i0:], float)


def summary(case: int, geom, hist: dict, last_start: int, period: float) -> dict:
    i0, t = _window(hist, last_start)

    def arr(key):
        return np.asarray(hist[key][i0:], float)

    def face_mean(key):
        return time_average(t, arr(key))

    sec: dict[str, SiteIndices] = {name: site_indices(t, arr(f"{name}_Q"), arr(f"{name}_A"), arr(f"{name}_Vmax"))
                                   for name in SECTIONS}
    dvin = sample_volume([sec[s] for s in DVIN])
    q_dv = face_mean("Q_DV_ml_min")
    q_iuv = -face_mean("Q_IUV_ml_min")
    q_lpv = face_mean("Q_LPV_ml_min")

    out = {"case": case, "model": "CFD", **case_inputs(case)}
    out.update({"D_LPV_mm": geom.D_LPV, "D_DVin_mm": geom.D_DVin, "D_DVout_mm": geom.D_DVout, "D_IUV_mm": geom.D_IUV})
    out.update({
        "Qsplit_DV_IUV": q_dv / q_iuv,
        "h_LPV": sec["LPV"].h, "h_DVin": dvin.h, "h_DVout": sec["DVout"].h, "h_IUV": sec["IUV"].h,
        "Vmax_DVin_cm_s": 100 * dvin.Vmax, "Vmax_DVout_cm_s": 100 * sec["DVout"].Vmax,
        "Vmean_DVin_cm_s": 100 * dvin.Vmean, "Vmean_DVout_cm_s": 100 * sec["DVout"].Vmean,
        "PIV_DVin": dvin.PIV, "PIV_DVout": sec["DVout"].PIV, "DPI_DVin": None, "DPI_DVout": None,  # rigid walls
    })
    sections = {name: {"h": ix.h, "Vmax": ix.Vmax, "Vmean": ix.Vmean, "PIV": ix.PIV, "Q_ml_min": ix.Q / ML_PER_MIN,
                       "A_mm2": ix.A * 1e6} for name, ix in sec.items()}
    out["extra"] = {
        "Q_IUV_ml_min": q_iuv, "Q_DV_ml_min": q_dv, "Q_LPV_ml_min": q_lpv,
        "mass_balance_rel": (q_iuv - q_dv - q_lpv) / q_iuv,
        "P_IUV_mmHg": face_mean("P_IUV_mmHg"), "P_DV_mmHg": face_mean("P_DV_mmHg"),
        "P_LPV_mmHg": face_mean("P_LPV_mmHg"),
        "D_DVin_sections_mm": float(np.mean([sec[s].D for s in DVIN])) * 1e3,
        "sections": sections, "period_s": period, "window_s": [float(t[0]), float(t[-1])],
        "max_nonlinear_iterations": int(max(hist["iterations"])),
        "thesis_CFD": thesis_cfd(case),
    }
    return out


def skew_toward_lpv(profiles: dict, samplers: dict, geom) -> dict[str, float]:
    """The isthmus jet's lean towards the LPV (Sec. 8.3.3, Fig. 8.9) on each profile section: the mean over
    the recorded last-cycle profiles of :func:`venosus.threed.post.jet_offset` along the in-plane direction
    from the section's centre to the centre of Gamma_LPV; ``DVin`` is the mean of DVin_0-2."""
    from venosus.threed.post import jet_offset
    from venosus.units import MM

    target = geom.faces()["LPV"][0] * MM
    out = {}
    for name, rows in profiles.items():
        s = samplers[name]
        d = target - s.centre
        direction = (d @ s.basis[0], d @ s.basis[1])
        r = float(np.sqrt(s.area / np.pi))
        out[name] = float(np.mean([jet_offset(s.coords, np.asarray(u), direction, r) for u in rows])) if rows else None
    dvin = [out[k] for k in DVIN if out.get(k) is not None]
    out["DVin"] = float(np.mean(dvin)) if dvin else None
    return out


def cycle_means(hist: dict, i0: int, i1: int | None = None) -> dict[str, float]:
    """Mean face flows (ml/min; Q_IUV counted into the domain) and h_DVin over the rows ``i0..i1``
    (both included, one record; ``i1`` None: to the end)."""
    stop = None if i1 is None else i1 + 1
    t = np.asarray(hist["t_s"][i0:stop], float)

    def arr(key):
        return np.asarray(hist[key][i0:stop], float)

    out = {f"Q_{k}": sign * time_average(t, arr(f"Q_{k}_ml_min")) for k, sign in (("IUV", -1), ("DV", 1), ("LPV", 1))}
    out["h_DVin"] = sample_volume([site_indices(t, arr(f"{s}_Q"), arr(f"{s}_A"), arr(f"{s}_Vmax")) for s in DVIN]).h
    return out


def periodicity(hist: dict, last_start: int, n_cycle: int, cycles: int) -> dict | None:
    """Relative cycle-to-cycle change of :func:`cycle_means` between the last two of ``cycles`` cycles
    of ``n_cycle`` steps (the last starts at row ``last_start``); None for fewer than two cycles, or
    when the history does not hold two (a run cut short by ``--steps``)."""
    if cycles < 2 or last_start < n_cycle:
        return None
    i_last = max(last_start - 1, 0)          # start point of the last cycle, as in summary()
    i_prev = max(last_start - 1 - n_cycle, 0)  # row -1 (t = 0, not recorded) when there is no ramp
    prev, last = cycle_means(hist, i_prev, i_last), cycle_means(hist, i_last)
    change = {k: (last[k] - prev[k]) / abs(last[k]) for k in last}
    return {"cycles": [cycles - 1, cycles], "relative_change": change, "previous": prev, "last": last,
            "max_abs_relative_change": max(abs(v) for v in change.values())}


#: ``step_oscillation`` above this (a step-to-step alternation of 2 % of the mean Vmax) is reported
#: (measured, case 2, BDF2, the DV inlet's section 0 over a cycle: about 5e-4 with implicit or
#: linearised convection on grids 2-3; with extrapolated convection 0.004 on grid 2, 0.12 on grid 3
#: and 0.035 on grid 4; docs/threed.md, "Extrapolated convection at the isthmus")
STEP_OSCILLATION_LIMIT = 0.02


def step_oscillation(values) -> float:
    """The amplitude of a step-to-step alternation in a record, relative to its mean magnitude:
    std(second differences) / (4 mean |x|). An alternation ``a (-1)^n`` has second differences of
    ``4 a (-1)^n``, so it gives ``a / mean|x|``; a sine resolved by its steps (phase step ``w dt``)
    gives ``(w dt)^2 / (4 sqrt 2)`` times its amplitude relative to the mean (5e-4 for 10 % at the
    5 ms step of a 0.43 s cycle)."""
    x = np.asarray(values, float)
    if len(x) < 4:
        return 0.0
    return float(np.std(np.diff(x, 2)) / (4 * np.mean(np.abs(x))))


def oscillations(hist: dict, last_start: int, truncated: bool = False) -> dict:
    """``step_oscillation`` of each section's Vmax over the last cycle (:func:`step_oscillation`), and
    ``oscillating``: the sections above :data:`STEP_OSCILLATION_LIMIT`; null and empty for a run cut
    short by ``--steps`` (no closed cycle: its window would hold the start from rest)."""
    if truncated:
        return {"step_oscillation": None, "oscillating": []}
    i0 = max(last_start - 1, 0)
    osc = {name: step_oscillation(hist[f"{name}_Vmax"][i0:]) for name in SECTIONS if f"{name}_Vmax" in hist}
    return {"step_oscillation": osc, "oscillating": [k for k, v in osc.items() if v > STEP_OSCILLATION_LIMIT]}


def convergence(hist: dict, last_start: int, n_cycle: int, cycles: int, q0_ml_min: float,
                truncated: bool = False) -> dict:
    """``periodicity``, ``Q_IUV_mean_ml_min`` and ``Q_IUV_vs_Q0_relative`` (the module docstring), and
    :func:`oscillations`."""
    q_iuv = cycle_means(hist, max(last_start - 1, 0))["Q_IUV"]
    return {"periodicity": periodicity(hist, last_start, n_cycle, cycles), "Q_IUV_mean_ml_min": q_iuv,
            "Q_IUV_vs_Q0_relative": (q_iuv - q0_ml_min) / q0_ml_min, **oscillations(hist, last_start, truncated)}


def convergence_line(conv: dict) -> str:
    """One log line of :func:`convergence`'s record."""
    line = f"mean Q_IUV {conv['Q_IUV_mean_ml_min']:.2f} ml/min ({100 * conv['Q_IUV_vs_Q0_relative']:+.2f} % of Q0)"
    per = conv["periodicity"]
    if per is None:
        line += "; periodicity: one cycle only"
    else:
        changes = ", ".join(f"{k} {100 * v:+.3f} %" for k, v in per["relative_change"].items())
        line += f"; change cycle {per['cycles'][0]} -> {per['cycles'][1]}: {changes}"
    if conv.get("oscillating"):
        worst = ", ".join(f"{k} {conv['step_oscillation'][k]:.3f}" for k in conv["oscillating"])
        line += (f"; WARNING: Vmax alternates from step to step ({worst} of its mean): the PIV there is not "
                 f"trustworthy; run --convection linearised or implicit, or a smaller step")
    return line


def write_history(path, hist: dict) -> None:
    keys = list(hist)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(keys)
        for row in zip(*(hist[k] for k in keys)):
            w.writerow([f"{v:.9g}" for v in row])


def instants(t, vmax) -> dict[str, float]:
    """t1-t4 of Fig. 8.8 from the isthmus Vmax history of one cycle (see the module docstring)."""
    from scipy.interpolate import CubicSpline

    tt = np.linspace(t[0], t[-1], 40 * len(t))
    y = CubicSpline(t, vmax)(tt)
    i1 = int(np.argmin(y))
    order = np.r_[np.arange(i1, len(tt)), np.arange(0, i1)]  # cycle order from the A nadir
    yo = y[order]
    peaks = [i for i in range(1, len(yo) - 1) if yo[i] >= yo[i - 1] and yo[i] > yo[i + 1]]
    if len(peaks) >= 2:
        p2, p4 = sorted(sorted(peaks, key=lambda i: -yo[i])[:2])
        i3 = p2 + int(np.argmin(yo[p2:p4 + 1]))
    else:  # no double-humped profile: quarter cycles after the nadir
        n = len(yo)
        p2, i3, p4 = n // 4, n // 2, 3 * n // 4
    return {"t1": float(tt[i1]), "t2": float(tt[order[p2]]), "t3": float(tt[order[i3]]), "t4": float(tt[order[p4]])}


def figures(out, hist, last_start, samplers, profiles, summary) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    i0 = max(last_start - 1, 0)  # the profiles are stored from the cycle's start point on
    t = np.asarray(hist["t_s"][i0:], float)
    vmax = np.asarray(hist["DVin_0_Vmax"][i0:], float)
    inst = instants(t, vmax)
    summary["extra"]["instants_s"] = inst
    names = list(samplers)
    fig, axes = plt.subplots(len(names), 4, figsize=(12, 3 * len(names)), squeeze=False)
    vmax_all = max(np.nanmax(np.abs(np.asarray(p))) for p in profiles.values())
    for j, (label, ti) in enumerate(inst.items()):
        k = int(np.argmin(np.abs(t - ti)))
        for i, name in enumerate(names):
            s, ax = samplers[name], axes[i, j]
            img = np.full((s.n, s.n), np.nan)
            img[s.keep] = profiles[name][k]
            r = float(np.max(np.abs(s.coords))) * 1e3
            im = ax.imshow(img * 100, origin="lower", extent=(-r, r, -r, r), vmin=-10, vmax=vmax_all * 100,
                           cmap="viridis")
            ax.set_title(f"{name}, {label} = {t[k]:.3f} s", fontsize=9)
            ax.set_xlabel("mm", fontsize=8)
    fig.colorbar(im, ax=axes, label="u.n (cm/s)", shrink=0.6)
    fig.suptitle(f"case {summary['case']}: velocity normal to the DV sections at t1-t4 (Fig. 8.8)")
    fig.savefig(out / "velocity_profiles.png", dpi=110)
    plt.close(fig)

    history_figure(out / "histories.png", hist, f"case {summary['case']}")


#: the lumen diameters a compliant run records (``dv fsi``'s history.csv), drawn in a fourth panel
DIAMETER_COLUMNS = {"D_DVin_0_mm": "DV inlet, section 0", "D_DVin_1_mm": "DV inlet, section 1",
                    "D_DVin_2_mm": "DV inlet, section 2", "D_DVout_mm": "DV outlet"}


def history_figure(path, hist, title: str) -> None:
    """Face flows and pressures and the DV's Vmax against time, and, where the history has them
    (a compliant wall), the DV lumen diameters (:data:`DIAMETER_COLUMNS`)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    diameters = [k for k in DIAMETER_COLUMNS if k in hist]
    n = 3 + bool(diameters)
    fig, ax = plt.subplots(n, 1, figsize=(8, 2.6 * n + 1.2), sharex=True)
    tt = np.asarray(hist["t_s"], float)
    for k, sgn in (("IUV", -1), ("DV", 1), ("LPV", 1)):
        ax[0].plot(tt, sgn * np.asarray(hist[f"Q_{k}_ml_min"], float), label=k)
        ax[1].plot(tt, np.asarray(hist[f"P_{k}_mmHg"], float), label=k)
    ax[2].plot(tt, 100 * np.asarray(hist["DVin_0_Vmax"], float), label="Vmax DV isthmus")
    ax[2].plot(tt, 100 * np.asarray(hist["DVout_Vmax"], float), label="Vmax DV outlet")
    labels = ["Q (ml/min)", "face pressure (mmHg)", "Vmax (cm/s)"]
    for k in diameters:
        ax[3].plot(tt, np.asarray(hist[k], float), label=DIAMETER_COLUMNS[k])
    if diameters:
        labels.append("lumen diameter (mm)")
    for a, lab in zip(ax, labels):
        a.set_ylabel(lab)
        a.legend(fontsize=8, loc="best", ncol=2 if lab.startswith("lumen") else 1)
        a.grid(alpha=0.3)
    ax[-1].set_xlabel("t (s)")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
