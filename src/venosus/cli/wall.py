"""``venosus wall``: inflate a tube model, fit a wall model to data, wave speed versus pressure.

    venosus wall inflate --model iso-exp --param a1=2423.3 --param a2=460.8 --param a3=5.90 \\
        --Ri 2.14e-3 --thickness 0.3057e-3 --pressures 0:2000:100 --out out/curve.csv
    venosus wall fit data.csv --model iso-exp --ri-over-h 7.0 --out params.json --plot fit.png
    venosus wall pwv --params-file params.json --pressures 0:1500:50 --out pwv.csv --plot pwv.png

All options are SI (m, Pa); data files carry their units in the column names.
"""

from __future__ import annotations

import csv
import math

import numpy as np

from venosus.cli.options import renamed
from venosus.errors import InputError
from venosus.io.schema import check_number

from venosus.units import MMHG


#: the most pressures one command evaluates, and their physical range in Pa (a choice: 0-750 mmHg)
MAX_PRESSURES = 100_000
PRESSURE_RANGE_PA = (-1e4, 1e5)


def parse_pressures(text: str, flag: str = "--pressures") -> np.ndarray:
    """``start:stop:step`` (stop included) or ``p1,p2,...`` in Pa; finite, in range, bounded in number."""
    want = f"{flag} '{text}': expected start:stop:step or a comma-separated list of pressures in Pa"
    try:
        if ":" in text:
            parts = [float(x) for x in text.split(":")]
            if len(parts) != 3:
                raise ValueError
            a, b, h = parts
            if not all(math.isfinite(x) for x in parts):
                raise InputError(f"{want}, all finite")
            if h == 0 or (b - a) / h < 0:
                raise InputError(f"{flag} {text}: step {h:g} does not go from {a:g} to {b:g}")
            n = int(math.floor((b - a) / h + 1e-9)) + 1
            if n > MAX_PRESSURES:
                raise InputError(f"{flag} {text}: {n} pressures; at most {MAX_PRESSURES} (take a larger step)")
            values = a + h * np.arange(n)
        else:
            values = np.array([float(x) for x in text.split(",") if x.strip()])
    except ValueError:
        raise InputError(want) from None
    if values.size == 0:
        raise InputError(want)
    if values.size > MAX_PRESSURES:
        raise InputError(f"{flag}: {values.size} pressures; at most {MAX_PRESSURES}")
    lo, hi = PRESSURE_RANGE_PA
    bad = values[~np.isfinite(values) | (values < lo) | (values > hi)]
    if bad.size:
        raise InputError(f"{flag}: {bad[0]:g} Pa is not a finite pressure in {lo:g} ... {hi:g} Pa")
    return values


def _geometry_args(p):
    p.add_argument("--Ri", type=float, metavar="M", help="unloaded inner radius (m)")
    renamed(p, "--thickness", "--H", type=float, dest="H", metavar="M", help="unloaded wall thickness (m)")
    p.add_argument("--Ro", type=float, metavar="M", help="unloaded outer radius (m)")
    p.add_argument("--ri-over-h", type=float, dest="ri_over_h", metavar="RATIO",
                   help="radius-to-thickness ratio Ri/H (-)")
    p.add_argument("--lambda-z", type=float, dest="lambda_z", metavar="STRETCH",
                   help="axial stretch (-; default: 1, or the value in the data or params file)")


#: axial stretch range (a choice: veins in situ are stretched 1.0-1.6; a shortening below 0.5 folds)
LAMBDA_Z = (0.5, 3.0)
#: geometry flags (m) and their physical range (a choice: capillaries to the aorta)
GEOMETRY_FLAGS = {"Ri": (1e-5, 0.05), "H": (1e-6, 0.02), "Ro": (1e-5, 0.07), "ri_over_h": (0.5, 200.0),
                  "A0": (1e-12, 1e-2)}


_FLAG = {"H": "--thickness", "ri_over_h": "--ri-over-h"}


def _check_geometry_flags(args) -> None:
    for name, (lo, hi) in GEOMETRY_FLAGS.items():
        v = getattr(args, name, None)
        if v is not None:
            flag = _FLAG.get(name, "--" + name)
            check_number(v, flag, lo=lo, hi=hi, unit="" if name == "ri_over_h" else ("m^2" if name == "A0" else "m"))


def _model(args):
    from venosus.fitting.result import read_params_file
    from venosus.wall.models import make_material, parse_param_options
    from venosus.wall.tube import TubeGeometry

    _check_geometry_flags(args)
    pf = None
    if args.params_file:
        pf = read_params_file(args.params_file)
        material = pf.material
        extra = parse_param_options(args.param)
        if extra:
            raise InputError("--param cannot be combined with --params-file")
    else:
        if not args.model:
            raise InputError("give --model (with --param NAME=VALUE) or --params-file")
        material = make_material(args.model, parse_param_options(args.param))
    if args.Ri is None and pf is None:
        raise InputError("give the unloaded inner radius --Ri (m)")
    Ri = args.Ri if args.Ri is not None else pf.geometry.Ri
    thick = [k for k in ("H", "Ro", "ri_over_h") if getattr(args, k) is not None]
    if len(thick) > 1:
        raise InputError(f"give only one of --thickness, --Ro, --ri-over-h (got {', '.join(_FLAG.get(k, '--' + k) for k in thick)})")
    if args.H is not None:
        geom = TubeGeometry.from_thickness(Ri, args.H)
    elif args.Ro is not None:
        geom = TubeGeometry(Ri, args.Ro)
    elif args.ri_over_h is not None:
        geom = TubeGeometry.from_ratio(Ri, args.ri_over_h)
    elif pf is not None:
        geom = TubeGeometry(Ri, pf.geometry.Ro if args.Ri is None else Ri + pf.geometry.H)
    else:
        raise InputError("give the wall thickness: --thickness, --Ro or --ri-over-h")
    lz = args.lambda_z if args.lambda_z is not None else (pf.lambda_z if pf else 1.0)
    check_number(lz, "--lambda-z", lo=LAMBDA_Z[0], hi=LAMBDA_Z[1])
    return material, geom, lz


def _write_csv(path, header, cols):
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for row in zip(*cols):
            w.writerow([f"{v:.10g}" for v in row])


def cmd_inflate(args) -> int:
    from venosus.io.outputs import output_file

    output_file(args.out)
    if not 1 <= args.n_elements <= 10_000:
        raise InputError(f"--n-elements {args.n_elements}: expected 1 ... 10000")
    material, geom, lz = _model(args)
    p = parse_pressures(args.pressures)
    if material.kappa is None:
        from venosus.wall.tube import inflate

        sol = inflate(material, geom, lz, p)
        ri, ro, Fz = sol.ri, sol.ro, sol.Fz
        how = f"incompressible, {sol.iterations} Newton iterations, residual {sol.residual:.2g} Pa"
    else:
        from venosus.wall.tube_fe import inflate_fe

        res = inflate_fe(material, geom, lz, p, n_elements=args.n_elements)
        ri, ro, Fz = (np.array([getattr(r, k) for r in res]) for k in ("ri", "ro", "Fz"))
        how = f"penalty FE, {args.n_elements} elements, max {max(r.iterations for r in res)} Newton iterations"
    _write_csv(args.out, ["p_Pa", "ri_m", "ro_m", "Fz_N"], [p, ri, ro, Fz])
    print(f"wrote {args.out}: {p.size} pressures ({how})")
    return 0


def cmd_fit(args) -> int:
    from venosus.errors import ConvergenceError
    from venosus.fitting import chapter6, chapter7
    from venosus.fitting.data import read_inflation_csv
    from venosus.fitting.quality import assess
    from venosus.io.outputs import output_file, written
    from venosus.fitting.geometry import subtract_unloaded_offset, thickness_geometry, unloaded_radius

    out = output_file(args.out)
    if args.plot:
        output_file(args.plot, "--plot")
    check_number(args.a1_min, "--a1-min", lo=0.0, hi=1e6, unit="Pa")
    if not 0 <= args.bootstrap <= 10_000:
        raise InputError(f"--bootstrap {args.bootstrap}: expected 0 ... 10000 refits")
    if args.seed < 0:
        raise InputError(f"--seed {args.seed}: expected an integer >= 0")
    _check_geometry_flags(args)
    data = read_inflation_csv(args.data, radius_noise=args.radius_noise)
    if args.subtract_p0:
        data = subtract_unloaded_offset(data)
    lz = args.lambda_z if args.lambda_z is not None else data.meta.get("lambda_z", 1.0)
    check_number(lz, "--lambda-z" if args.lambda_z is not None else f"{args.data}: lambda_z", lo=LAMBDA_Z[0],
                 hi=LAMBDA_Z[1])
    if args.model == "iso-exp":
        Ri = unloaded_radius(data, args.Ri)
        geom = thickness_geometry(data, Ri, H=args.H, Ro=args.Ro, ri_over_h=args.ri_over_h, A0=args.A0)
        method = args.method or "direct"
        if method == "direct":
            res = chapter6.fit_direct(data, geom, lz, a1_min=args.a1_min, n_boot=args.bootstrap, seed=args.seed)
        elif method in ("alg1", "alg1-log"):
            res = chapter6.fit_alg1(data, geom, lz, a1_min=args.a1_min, mean="log" if method == "alg1-log" else "thickness")
        else:
            raise InputError(f"--method {method}: for iso-exp use direct, alg1 or alg1-log")
    else:
        method = args.method or "direct"
        A0 = args.A0 if args.A0 is not None else data.meta.get("A0")
        geom = None
        if A0 is None or args.Ri is not None:
            Ri = unloaded_radius(data, args.Ri)
            geom = thickness_geometry(data, Ri, H=args.H, Ro=args.Ro, ri_over_h=args.ri_over_h, A0=args.A0)
            A0 = None
        if method == "direct":
            res = chapter7.fit_direct(data, lz, geometry=geom, A0=A0, n_boot=args.bootstrap, seed=args.seed)
        elif method == "alg2":
            if A0 is None:
                raise InputError("--method alg2 fits Ri with the area constraint: give --A0 (m^2), not --Ri")
            res = chapter7.fit_alg2(data, lz, A0)
        else:
            raise InputError(f"--method {method}: for fiber use direct or alg2")
    res, problem = assess(res, data)
    with written(out):
        res.write(out)
    if problem:
        raise ConvergenceError(f"wall fit {args.data}: {problem}; {out} holds the best parameters found, "
                               f"with \"converged\": false", residual=res.rms_pressure_Pa)
    print(f"wrote {args.out}: {res.model} {res.method}, " +
          ", ".join(f"{k}={v:.4g}" for k, v in res.params.items()) +
          f"; Ri={res.geometry.Ri:.4g} m, Ro={res.geometry.Ro:.4g} m; rms {res.rms_pressure_Pa / MMHG:.3g} mmHg")
    if res.uncertainty is not None:
        for w in res.uncertainty.warnings:
            print(f"warning: {w}")
    if args.plot:
        from venosus.wall.plots import plot_fit

        plot_fit(res, args.plot)
        print(f"wrote {args.plot}")
    return 0


def cmd_pwv(args) -> int:
    from venosus.wall.pressure_area import fit_exponential_law, pressure_area

    from venosus.io.outputs import output_file

    for flag, path in (("--out", args.out), ("--plot", args.plot)):
        if path:
            output_file(path, flag)
    check_number(args.rho, "--rho", lo=500.0, hi=2000.0, unit="kg/m^3")
    material, geom, lz = _model(args)
    p = parse_pressures(args.pressures)
    pa = pressure_area(material, geom, lz, p, rho=args.rho)
    law = fit_exponential_law(pa.p, pa.A)
    if args.out:
        _write_csv(args.out, ["p_Pa", "A_m2", "C_m2_per_Pa", "c_m_per_s"], [pa.p, pa.A, pa.C, pa.c])
        print(f"wrote {args.out}")
    print(f"wave speed {pa.c.min():.3g}..{pa.c.max():.3g} m/s over {p.min():g}..{p.max():g} Pa; "
          f"exponential law (Eq. 7.3): b = {law.b:.3f}, As = {law.As:.4g} m^2 (ps = 5 mmHg)")
    if args.plot:
        from venosus.wall.plots import plot_pwv

        plot_pwv(pa, args.plot)
        print(f"wrote {args.plot}")
    return 0


def register(sub) -> None:
    wall = sub.add_parser("wall", help="vessel-wall mechanics and parameter fitting (chapters 6-7)",
                          description=__doc__.splitlines()[0])
    ws = wall.add_subparsers(dest="wall_command", metavar="ACTION")
    ws.required = True

    def model_args(p):
        p.add_argument("--model", metavar="MODEL", help="neo-hooke, iso-exp, fiber or hgo")
        p.add_argument("--param", action="append", metavar="NAME=VALUE",
                       help="model parameter, repeatable (SI: Pa; angles in deg)")
        p.add_argument("--params-file", dest="params_file", metavar="FILE", help="params.json written by 'wall fit'")
        _geometry_args(p)

    p = ws.add_parser("inflate", help="pressure -> inner/outer radius and reduced axial force")
    model_args(p)
    p.add_argument("--pressures", required=True, metavar="PA",
                   help="transmural pressures (Pa): start:stop:step (stop included) or a comma-separated list")
    p.add_argument("--n-elements", dest="n_elements", type=int, default=20, metavar="N",
                   help="radial finite elements when the model has kappa (default: 20)")
    p.add_argument("--out", required=True, metavar="FILE", help="CSV with columns p_Pa, ri_m, ro_m, Fz_N")
    p.set_defaults(func=cmd_inflate)

    p = ws.add_parser("fit", help="fit a wall model to inflation(-extension) data")
    p.add_argument("data", metavar="FILE", help="CSV with p_mmHg|p_Pa, ri_mm|ri_m|di_mm, optional Fz_mN|Fz_N")
    p.add_argument("--model", required=True, choices=("iso-exp", "fiber"), help="iso-exp (chapter 6) or fiber (chapter 7)")
    _geometry_args(p)
    p.add_argument("--A0", type=float, metavar="M2",
                   help="unloaded wall area pi (Ro^2 - Ri^2) (m^2); fiber: Ri is then fitted")
    p.add_argument("--method", metavar="METHOD",
                   help="iso-exp: direct, alg1, alg1-log; fiber: direct, alg2 (default: direct)")
    p.add_argument("--a1-min", dest="a1_min", type=float, default=100.0, metavar="PA",
                   help="lower bound of a1 (Pa; default: 100, as the thesis' fits)")
    p.add_argument("--subtract-p0", dest="subtract_p0", action="store_true",
                   help="subtract the lowest pressure from all points (Sec. 6.2.1)")
    p.add_argument("--radius-noise", dest="radius_noise", type=float, default=0.01, metavar="FRACTION",
                   help="allowed radius drop with rising pressure, fraction of the largest radius (default: 0.01)")
    p.add_argument("--bootstrap", type=int, default=0, metavar="N", help="bootstrap refits for the uncertainty (default: 0)")
    p.add_argument("--seed", type=int, default=0, metavar="N", help="random seed of the bootstrap (default: 0)")
    p.add_argument("--out", required=True, metavar="FILE", help="params.json")
    p.add_argument("--plot", metavar="FILE", help="PNG of data and model")
    p.set_defaults(func=cmd_fit)

    p = ws.add_parser("pwv", help="Bramwell-Hill wave speed versus pressure (Fig. 7.7)")
    model_args(p)
    p.add_argument("--pressures", default="0:1500:50", metavar="PA",
                   help="transmural pressures (Pa), start:stop:step or a list (default: 0:1500:50)")
    p.add_argument("--rho", type=float, default=1060.0, metavar="KG_M3",
                   help="blood density (kg/m^3; default: 1060, Sec. 8.2.2)")
    p.add_argument("--out", metavar="FILE", help="CSV with p_Pa, A_m2, C_m2_per_Pa, c_m_per_s")
    p.add_argument("--plot", metavar="FILE", help="PNG of wave speed against pressure")
    p.set_defaults(func=cmd_pwv)
