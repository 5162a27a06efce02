"""``venosus doppler flow``: volumetric flow, PIV and DPI from Doppler measurements (chapter 8).

Inputs (clinical units at the command line, SI inside):

* maximum velocity: ``--vmax-trace FILE`` (CSV ``t_s,vmax_cm_s``) or a time average ``--vmax-cm-s``;
* diameter: ``--diameter-mm`` or ``--diameter-trace FILE`` (CSV ``t_s,d_mm``);
* velocity-profile coefficient ``--h`` (Eq. 8.5; e.g. 0.69 at the DV inlet, Table 8.4).

Output: ``Q_bar = h Vmax_bar A_bar`` (Eq. 8.7) with ``A_bar`` the time average of ``pi D(t)^2/4``,
PIV (Eq. 8.8, needs a Vmax trace) and DPI (Eq. 8.9, needs a diameter trace), with extrema from cubic
spline interpolation (Sec. 8.3.4) and the first-order standard deviation of Q.

Default uncertainties (override them with your own measurement's):

* ``--h-sd 0.02``: the spread of h_bar at the DV inlet over the nine geometries of Table 8.4,
  (0.69, 0.02), which also covers the difference between the CFD value 0.68 (Pennati) and the
  ultrasound value 0.69 (Kiserud) quoted in Sec. 8.1. Other sites need their own value.
* ``--diameter-sd-mm 0.1``: an assumed error of a single measured DV diameter, not given by the
  thesis; it is of the size of the diameter pulsation itself (DPI 0.06 at the DV inlet, Table 8.4,
  i.e. +-0.05 mm at 1.6 mm; Acharya and Kiserud report a mean DPI of 0.21, i.e. +-0.17 mm), which a
  diameter read from one frame does not resolve.
* ``--vmax-sd-cm-s 0``: the angle-corrected Doppler velocity is taken as exact.
"""

from __future__ import annotations

import json
import math
import sys

import numpy as np

from venosus.errors import InputError
from venosus.clinical import indices
from venosus.clinical.traces import read_diameter_trace, read_vmax_trace

ML_MIN = 1e-6 / 60.0  # m^3/s per ml/min
DEFAULT_H_SD = 0.02
DEFAULT_DIAMETER_SD_MM = 0.1


def register(sub) -> None:
    """Add ``doppler flow`` to the dispatcher's subparsers."""
    p = sub.add_parser("doppler", help="clinical Doppler quantities (chapter 8)",
                       description="Clinical Doppler quantities of the fetal veins (chapter 8).")
    dsub = p.add_subparsers(dest="doppler_command", metavar="SUBCOMMAND")
    f = dsub.add_parser("flow", help="volumetric flow (Eq. 8.7), PIV (Eq. 8.8) and DPI (Eq. 8.9)",
                        description=__doc__.split("\n\n")[0] + " Q = h Vmax_bar pi D^2/4 (Eq. 8.7).")
    v = f.add_mutually_exclusive_group(required=True)
    v.add_argument("--vmax-trace", metavar="FILE", help="CSV t_s,vmax_cm_s of the maximum velocity")
    v.add_argument("--vmax-cm-s", type=float, metavar="V", help="time-averaged maximum velocity, cm/s")
    d = f.add_mutually_exclusive_group(required=True)
    d.add_argument("--diameter-mm", type=float, metavar="D", help="vessel diameter, mm")
    d.add_argument("--diameter-trace", metavar="FILE", help="CSV t_s,d_mm of the diameter")
    f.add_argument("--h", type=float, required=True, help="velocity-profile coefficient h_bar (Eq. 8.5), 0 < h <= 1")
    f.add_argument("--h-sd", type=float, default=DEFAULT_H_SD,
                   help=f"standard deviation of h (default {DEFAULT_H_SD}: DV-inlet spread, Table 8.4)")
    f.add_argument("--diameter-sd-mm", type=float, default=DEFAULT_DIAMETER_SD_MM,
                   help=f"standard deviation of the diameter, mm (default {DEFAULT_DIAMETER_SD_MM}; assumed)")
    f.add_argument("--vmax-sd-cm-s", type=float, default=0.0,
                   help="standard deviation of the mean maximum velocity, cm/s (default 0)")
    f.add_argument("--period-s", type=float, default=None,
                   help="treat each trace as one cycle of this period (periodic spline); "
                        "default: the record from first to last sample")
    f.add_argument("--monte-carlo", type=int, default=0, metavar="N",
                   help="also propagate the uncertainties with N random samples (default 0: off)")
    f.add_argument("--seed", type=int, default=0, help="random seed of --monte-carlo (default 0)")
    f.add_argument("--json", action="store_true", help="print the result as one JSON object")
    f.set_defaults(func=flow_command)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])


def _check(name: str, value: float, *, lo: float, lo_open: bool, hi: float | None = None, unit: str = "") -> float:
    ok = math.isfinite(value) and (value > lo if lo_open else value >= lo) and (hi is None or value <= hi)
    if not ok:
        rng = f"{'>' if lo_open else '>='} {lo:g}" + (f" and <= {hi:g}" if hi is not None else "")
        raise InputError(f"{name} {value!r}{' ' + unit if unit else ''}: expected a finite value {rng}")
    return value


def compute_flow(args) -> dict:
    """The result of ``doppler flow`` as a dict of clinical-unit values (JSON keys)."""
    h = _check("--h", args.h, lo=0.0, lo_open=True, hi=1.0)
    h_sd = _check("--h-sd", args.h_sd, lo=0.0, lo_open=False)
    d_sd = _check("--diameter-sd-mm", args.diameter_sd_mm, lo=0.0, lo_open=False, unit="mm") * 1e-3
    v_sd = _check("--vmax-sd-cm-s", args.vmax_sd_cm_s, lo=0.0, lo_open=False, unit="cm/s") * 1e-2
    period = args.period_s
    if period is not None:
        _check("--period-s", period, lo=0.0, lo_open=True, unit="s")
    out: dict = {"h": h, "h_sd": h_sd}

    if args.vmax_trace is not None:
        tr = read_vmax_trace(args.vmax_trace)
        v_mean = indices.time_average(tr.t, tr.y, period)
        if not v_mean > 0:
            raise InputError(f"{tr.source}: time-averaged vmax_cm_s is {v_mean * 100:.4g}; expected > 0 "
                             f"(forward flow) for Q and PIV")
        e = indices.spline_extrema(tr.t, tr.y, period)
        out |= {"vmax_mean_cm_s": v_mean * 100, "vmax_max_cm_s": e.y_max * 100, "vmax_min_cm_s": e.y_min * 100,
                "PIV": (e.y_max - e.y_min) / v_mean, "vmax_samples": int(tr.t.size)}
    else:
        v_mean = _check("--vmax-cm-s", args.vmax_cm_s, lo=0.0, lo_open=True, unit="cm/s") * 1e-2
        out |= {"vmax_mean_cm_s": v_mean * 100, "vmax_max_cm_s": None, "vmax_min_cm_s": None, "PIV": None}

    if args.diameter_trace is not None:
        tr = read_diameter_trace(args.diameter_trace)
        a_mean = indices.time_average(tr.t, indices.area_from_diameter(tr.y), period)
        d_mean = indices.time_average(tr.t, tr.y, period)
        e = indices.spline_extrema(tr.t, tr.y, period)
        if not e.y_min > 0:
            raise InputError(f"{tr.source}: the spline through d_mm dips to {e.y_min * 1e3:.4g} mm; "
                             f"expected diameters > 0 (sample more densely)")
        out |= {"D_max_mm": e.y_max * 1e3, "D_min_mm": e.y_min * 1e3, "DPI": e.y_max / e.y_min - 1.0,
                "diameter_samples": int(tr.t.size)}
    else:
        d_mean = _check("--diameter-mm", args.diameter_mm, lo=0.0, lo_open=True, unit="mm") * 1e-3
        a_mean = indices.area_from_diameter(d_mean)
        out |= {"D_max_mm": None, "D_min_mm": None, "DPI": None}

    q = h * v_mean * a_mean  # Eq. 8.7
    u = indices.flow_sd(h, v_mean, a_mean, d_mean, h_sd=h_sd, vmax_sd=v_sd, diameter_sd=d_sd)
    out |= {"D_mean_mm": d_mean * 1e3, "A_mean_mm2": a_mean * 1e6, "diameter_sd_mm": d_sd * 1e3,
            "vmax_sd_cm_s": v_sd * 100, "Q_ml_min": q / ML_MIN, "Q_sd_ml_min": u.sd / ML_MIN,
            "Q_rel_sd": u.sd / q, "Q_sd_from_h_ml_min": u.from_h / ML_MIN,
            "Q_sd_from_diameter_ml_min": u.from_diameter / ML_MIN, "Q_sd_from_vmax_ml_min": u.from_vmax / ML_MIN,
            "equation": "Eq. 8.7: Q = h Vmax_bar A_bar", "period_s": period}
    if args.monte_carlo:
        out["monte_carlo"] = _monte_carlo(args.monte_carlo, args.seed, h, h_sd, v_mean, v_sd, a_mean, d_mean, d_sd)
    return out


def _monte_carlo(n: int, seed: int, h, h_sd, v, v_sd, a_mean, d_mean, d_sd) -> dict:
    """Independent normal errors of h, Vmax and a common diameter offset; A_bar shifts exactly by
    ``pi/4 (2 delta D_mean + delta^2)``."""
    if n < 2:
        raise InputError(f"--monte-carlo {n}: expected at least 2 samples (or 0 for off)")
    rng = np.random.default_rng(seed)
    hs = h + h_sd * rng.standard_normal(n)
    vs = v + v_sd * rng.standard_normal(n)
    dd = d_sd * rng.standard_normal(n)
    q = hs * vs * (a_mean + np.pi / 4 * (2 * dd * d_mean + dd * dd)) / ML_MIN
    lo, hi = np.percentile(q, [2.5, 97.5])
    return {"n": n, "seed": seed, "Q_mean_ml_min": float(q.mean()), "Q_sd_ml_min": float(q.std(ddof=1)),
            "Q_p2_5_ml_min": float(lo), "Q_p97_5_ml_min": float(hi)}


def flow_command(args) -> int:
    res = compute_flow(args)
    if args.json:
        print(json.dumps(res))
        return 0
    from rich.console import Console
    from rich.table import Table

    def fmt(x, spec=".3g"):
        return "-" if x is None else format(x, spec)

    t = Table(title="venosus doppler flow (Eq. 8.7)")
    t.add_column("quantity")
    t.add_column("value", justify="right")
    t.add_column("sd", justify="right")
    t.add_row("Q (ml/min)", fmt(res["Q_ml_min"], ".1f"), fmt(res["Q_sd_ml_min"], ".1f"))
    t.add_row("h", fmt(res["h"]), fmt(res["h_sd"]))
    t.add_row("mean Vmax (cm/s)", fmt(res["vmax_mean_cm_s"]), fmt(res["vmax_sd_cm_s"]))
    t.add_row("mean D (mm)", fmt(res["D_mean_mm"]), fmt(res["diameter_sd_mm"]))
    t.add_row("PIV (Eq. 8.8)", fmt(res["PIV"]), "")
    t.add_row("DPI (Eq. 8.9)", fmt(res["DPI"]), "")
    if "monte_carlo" in res:
        mc = res["monte_carlo"]
        t.add_row(f"Q Monte Carlo, n={mc['n']} (ml/min)", fmt(mc["Q_mean_ml_min"], ".1f"), fmt(mc["Q_sd_ml_min"], ".1f"))
        t.add_row("Q 95% interval (ml/min)", f"{mc['Q_p2_5_ml_min']:.1f} - {mc['Q_p97_5_ml_min']:.1f}", "")
    Console(file=sys.stdout).print(t)
    return 0
