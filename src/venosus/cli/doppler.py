"""``venosus doppler flow``: volumetric flow (Eq. 8.7), PIV (Eq. 8.8) and DPI (Eq. 8.9) from Doppler
measurements; the computation and its default uncertainties are :mod:`venosus.clinical.doppler`.
"""

from __future__ import annotations

import json
import sys

from venosus.io.results import plain
from venosus.clinical.doppler import DEFAULT_DIAMETER_SD_MM, DEFAULT_H_SD, DopplerInputs, flow

def register(sub) -> None:
    """Add ``doppler flow`` to the dispatcher's subparsers."""
    p = sub.add_parser("doppler", help="clinical Doppler quantities (chapter 8)",
                       description="Clinical Doppler quantities of the fetal veins (chapter 8).")
    dsub = p.add_subparsers(dest="doppler_command", metavar="SUBCOMMAND")
    f = dsub.add_parser("flow", help="volumetric flow (Eq. 8.7), PIV (Eq. 8.8) and DPI (Eq. 8.9)",
                        description=__doc__.split("\n\n")[0] + " Q = h Vmax_bar pi D^2/4 (Eq. 8.7).")
    v = f.add_mutually_exclusive_group(required=True)
    v.add_argument("--vmax-trace", metavar="FILE", help="CSV t_s,vmax_cm_s of the maximum velocity")
    v.add_argument("--vmax-cm-s", type=float, metavar="CM_S", help="time-averaged maximum velocity (cm/s)")
    d = f.add_mutually_exclusive_group(required=True)
    d.add_argument("--diameter-mm", type=float, metavar="MM", help="vessel diameter (mm)")
    d.add_argument("--diameter-trace", metavar="FILE", help="CSV t_s,d_mm of the diameter")
    f.add_argument("--h", type=float, required=True, metavar="H",
                   help="velocity-profile coefficient h_bar (Eq. 8.5; -), 0 < h <= 1, e.g. 0.69 at the DV inlet")
    f.add_argument("--h-sd", type=float, default=DEFAULT_H_SD, metavar="H",
                   help=f"standard deviation of h (default {DEFAULT_H_SD}: DV-inlet spread, Table 8.4)")
    f.add_argument("--diameter-sd-mm", type=float, default=DEFAULT_DIAMETER_SD_MM, metavar="MM",
                   help=f"standard deviation of the diameter, mm (default {DEFAULT_DIAMETER_SD_MM}; assumed)")
    f.add_argument("--vmax-sd-cm-s", type=float, default=0.0, metavar="CM_S",
                   help="standard deviation of the mean maximum velocity, cm/s (default 0)")
    f.add_argument("--period-s", type=float, default=None, metavar="S",
                   help="treat each trace as one cycle of this period (periodic spline); "
                        "default: the record from first to last sample")
    f.add_argument("--monte-carlo", type=int, default=0, metavar="N",
                   help="also propagate the uncertainties with N random samples (default 0: off)")
    f.add_argument("--seed", type=int, default=0, metavar="N", help="random seed of --monte-carlo (default 0)")
    f.add_argument("--json", action="store_true", help="print the result as one JSON object")
    f.set_defaults(func=flow_command)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])


def compute_flow(args) -> dict:
    """``doppler flow``'s result from the parsed command line."""
    return flow(DopplerInputs(h=args.h, vmax_trace=args.vmax_trace, vmax_cm_s=args.vmax_cm_s,
                              diameter_trace=args.diameter_trace, diameter_mm=args.diameter_mm, h_sd=args.h_sd,
                              diameter_sd_mm=args.diameter_sd_mm, vmax_sd_cm_s=args.vmax_sd_cm_s,
                              period_s=args.period_s, monte_carlo=args.monte_carlo, seed=args.seed))


def flow_command(args) -> int:
    res = compute_flow(args)
    if args.json:  # strict JSON: a value that is not finite is null, never NaN or Infinity
        print(json.dumps(plain(res), allow_nan=False))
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
