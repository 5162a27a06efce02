"""Volumetric flow, PIV and DPI from Doppler measurements (chapter 8): the computation of
``venosus doppler flow``.

``Q_bar = h Vmax_bar A_bar`` (Eq. 8.7) with ``A_bar`` the time average of ``pi D(t)^2/4``; PIV
(Eq. 8.8, from a Vmax trace) and DPI (Eq. 8.9, from a diameter trace) come from
:mod:`venosus.clinical.sites` / :mod:`venosus.clinical.indices`, the functions the models use, with
extrema from cubic-spline interpolation (Sec. 8.3.4); the first-order standard deviation of Q
(:func:`venosus.clinical.indices.flow_sd`) and, optionally, a Monte Carlo propagation.

Default uncertainties (override them with your own measurement's):

* ``h_sd = 0.02``: the spread of h_bar at the DV inlet over the nine geometries of Table 8.4,
  (0.69, 0.02), which also covers the difference between the CFD value 0.68 (Pennati) and the
  ultrasound value 0.69 (Kiserud) quoted in Sec. 8.1. Other sites need their own value.
* ``diameter_sd = 0.1 mm``: an assumed error of a single measured DV diameter, not given by the
  thesis; it is of the size of the diameter pulsation itself (DPI 0.06 at the DV inlet, Table 8.4,
  i.e. +-0.05 mm at 1.6 mm; Acharya and Kiserud report a mean DPI of 0.21, i.e. +-0.17 mm), which a
  diameter read from one frame does not resolve.
* ``vmax_sd = 0``: the angle-corrected Doppler velocity is taken as exact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from venosus.clinical import indices
from venosus.clinical.sites import velocity_indices
from venosus.clinical.traces import read_diameter_trace, read_vmax_trace
from venosus.errors import InputError
from venosus.units import ML_PER_MIN

DEFAULT_H_SD = 0.02
DEFAULT_DIAMETER_SD_MM = 0.1
#: physical bounds of the inputs (a choice: far above any venous velocity or vein of a fetus or an adult)
MAX_VMAX_CM_S = 500.0
MAX_DIAMETER_MM = 50.0
#: the most Monte Carlo samples (a bound on memory: 4 arrays of 8 bytes each, 320 MB)
MAX_MONTE_CARLO = 10_000_000


@dataclass(frozen=True)
class DopplerInputs:
    """What a user measured, in the clinical units of the command line (names say the unit).

    Exactly one of ``vmax_trace`` (CSV ``t_s,vmax_cm_s``) and ``vmax_cm_s`` (a time average), and one
    of ``diameter_trace`` (CSV ``t_s,d_mm``) and ``diameter_mm``. ``period_s``: treat each trace as
    one cycle of this period (periodic spline); None: the record from first to last sample.
    """

    h: float
    vmax_trace: str | None = None
    vmax_cm_s: float | None = None
    diameter_trace: str | None = None
    diameter_mm: float | None = None
    h_sd: float = DEFAULT_H_SD
    diameter_sd_mm: float = DEFAULT_DIAMETER_SD_MM
    vmax_sd_cm_s: float = 0.0
    period_s: float | None = None
    monte_carlo: int = 0
    seed: int = 0


def _check(name: str, value: float, *, lo: float, lo_open: bool, hi: float | None = None, unit: str = "") -> float:
    ok = math.isfinite(value) and (value > lo if lo_open else value >= lo) and (hi is None or value <= hi)
    if not ok:
        rng = f"{'>' if lo_open else '>='} {lo:g}" + (f" and <= {hi:g}" if hi is not None else "")
        raise InputError(f"{name} {value!r}{' ' + unit if unit else ''}: expected a finite value {rng}")
    return value


def flow(args: DopplerInputs) -> dict:
    """The result of ``doppler flow`` as a dict of clinical-unit values (JSON keys; None: not measured)."""
    h = _check("--h", args.h, lo=0.0, lo_open=True, hi=1.0)
    if not 0 <= args.seed < 2**63:
        raise InputError(f"--seed {args.seed}: expected an integer >= 0")
    h_sd = _check("--h-sd", args.h_sd, lo=0.0, lo_open=False, hi=1.0)
    d_sd = _check("--diameter-sd-mm", args.diameter_sd_mm, lo=0.0, lo_open=False, hi=MAX_DIAMETER_MM, unit="mm") * 1e-3
    v_sd = _check("--vmax-sd-cm-s", args.vmax_sd_cm_s, lo=0.0, lo_open=False, hi=MAX_VMAX_CM_S, unit="cm/s") * 1e-2
    period = args.period_s
    if period is not None:
        _check("--period-s", period, lo=0.0, lo_open=True, hi=10.0, unit="s")
    out: dict = {"h": h, "h_sd": h_sd}

    if args.vmax_trace is not None:
        tr = read_vmax_trace(args.vmax_trace)
        v_mean = indices.time_average(tr.t, tr.y, period)
        if not v_mean > 0:
            raise InputError(f"{tr.source}: time-averaged vmax_cm_s is {v_mean * 100:.4g}; expected > 0 "
                             f"(forward flow) for Q and PIV")
        v = velocity_indices(tr.t, tr.y, period)
        out |= {"vmax_mean_cm_s": v_mean * 100, "vmax_max_cm_s": v.Vmax_peak * 100, "vmax_min_cm_s": v.Vmax_nadir * 100,
                "PIV": v.PIV, "vmax_samples": int(tr.t.size)}
    else:
        v_mean = _check("--vmax-cm-s", args.vmax_cm_s, lo=0.0, lo_open=True, hi=MAX_VMAX_CM_S, unit="cm/s") * 1e-2
        out |= {"vmax_mean_cm_s": v_mean * 100, "vmax_max_cm_s": None, "vmax_min_cm_s": None, "PIV": None}

    if args.diameter_trace is not None:
        tr = read_diameter_trace(args.diameter_trace)
        a_mean = indices.time_average(tr.t, indices.area_from_diameter(tr.y), period)
        d_mean = indices.time_average(tr.t, tr.y, period)
        e = indices.spline_extrema(tr.t, tr.y, period)
        if not e.y_min > 0:
            raise InputError(f"{tr.source}: the spline through d_mm dips to {e.y_min * 1e3:.4g} mm; "
                             f"expected diameters > 0 (sample more densely)")
        out |= {"D_max_mm": e.y_max * 1e3, "D_min_mm": e.y_min * 1e3, "DPI": indices.dpi_value(e.y_max, e.y_min),
                "diameter_samples": int(tr.t.size)}
    else:
        d_mean = _check("--diameter-mm", args.diameter_mm, lo=0.0, lo_open=True, hi=MAX_DIAMETER_MM, unit="mm") * 1e-3
        a_mean = indices.area_from_diameter(d_mean)
        out |= {"D_max_mm": None, "D_min_mm": None, "DPI": None}

    q = h * v_mean * a_mean  # Eq. 8.7
    u = indices.flow_sd(h, v_mean, a_mean, d_mean, h_sd=h_sd, vmax_sd=v_sd, diameter_sd=d_sd)
    out |= {"D_mean_mm": d_mean * 1e3, "A_mean_mm2": a_mean * 1e6, "diameter_sd_mm": d_sd * 1e3,
            "vmax_sd_cm_s": v_sd * 100, "Q_ml_min": q / ML_PER_MIN, "Q_sd_ml_min": u.sd / ML_PER_MIN,
            "Q_rel_sd": u.sd / q, "Q_sd_from_h_ml_min": u.from_h / ML_PER_MIN,
            "Q_sd_from_diameter_ml_min": u.from_diameter / ML_PER_MIN, "Q_sd_from_vmax_ml_min": u.from_vmax / ML_PER_MIN,
            "equation": "Eq. 8.7: Q = h Vmax_bar A_bar", "period_s": period}
    if args.monte_carlo:
        out["monte_carlo"] = _monte_carlo(args.monte_carlo, args.seed, h, h_sd, v_mean, v_sd, a_mean, d_mean, d_sd)
    return out


def _monte_carlo(n: int, seed: int, h, h_sd, v, v_sd, a_mean, d_mean, d_sd) -> dict:
    """Independent normal errors of h, Vmax and a common diameter offset; A_bar shifts exactly by
    ``pi/4 (2 delta D_mean + delta^2)``."""
    if not 2 <= n <= MAX_MONTE_CARLO:
        raise InputError(f"--monte-carlo {n}: expected 2 ... {MAX_MONTE_CARLO} samples (or 0 for off)")

    rng = np.random.default_rng(seed)
    hs = h + h_sd * rng.standard_normal(n)
    vs = v + v_sd * rng.standard_normal(n)
    dd = d_sd * rng.standard_normal(n)
    q = hs * vs * (a_mean + np.pi / 4 * (2 * dd * d_mean + dd * dd)) / ML_PER_MIN
    lo, hi = np.percentile(q, [2.5, 97.5])
    return {"n": n, "seed": seed, "Q_mean_ml_min": float(q.mean()), "Q_sd_ml_min": float(q.std(ddof=1)),
            "Q_p2_5_ml_min": float(lo), "Q_p97_5_ml_min": float(hi)}


