"""``venosus dv``: meshes, verification and CFD of the IUV / DV / LPV bifurcation (chapter 8).

Only argparse lives here; DOLFINx and gmsh are imported inside the handlers, so that ``venosus``
works without the 3D stack installed.
"""

from __future__ import annotations

import json
import pathlib

from venosus.cli import dv_calibrate, dv_flow, dv_fsi, dv_stretch, dv_wall
from venosus.cli.dv_common import geometry as _geometry
from venosus.cli.dv_common import grid_level as _grid
from venosus.cli.dv_common import int_in as _int_in
from venosus.cli.options import renamed
from venosus.io.outputs import output_dir
from venosus.io.schema import check_number
from venosus.threed.choices import CONVECTION, SCHEMES, SCHUR_CHOICES, SOLVERS


def _mesh(args) -> int:
    from mpi4py import MPI

    from venosus.threed import mesh

    comm = MPI.COMM_WORLD
    name = "bifurcation_wall" if args.wall else "bifurcation"
    geom = _geometry(args)
    _grid(args)
    out = output_dir(args.out, files=("mesh.json", f"case{args.case}_grid{args.grid}_{name}.xdmf"))
    geom, calibration = mesh.calibrated(comm, geom)
    check_number(args.dv_cells, "--dv-cells", lo=0.0, hi=mesh.MAX_DV_ACROSS)
    data, facts = mesh.bifurcation_mesh(comm, geom, mesh.dv_resolved(args.grid, args.dv_cells), wall=args.wall)
    mesh.write_xdmf(out / f"case{args.case}_grid{args.grid}_{name}.xdmf", data)
    if comm.rank == 0:
        print(f"case {args.case} grid {args.grid}: {facts['cells']} cells (fluid), "
              f"quality minSICN min {facts['quality_min']:.3f} mean {facts['quality_mean']:.3f}")
        if args.wall:
            total = data.mesh.topology.index_map(3).size_global
            print(f"wall solid: {total - facts['cells']} cells (conforming, cell tag 2)")
        print(f"isthmus diameter {geom.isthmus_diameter:.3f} mm (sample-volume mean diameter D_DVin "
              f"{geom.D_DVin:.3f} mm)")
        (out / "mesh.json").write_text(json.dumps({"case": args.case, "grid": args.grid, **facts,
                                                   "D_isthmus_mm": geom.isthmus_diameter,
                                                   "isthmus_calibration": calibration}, indent=2))
    return 0


def _pipe(args) -> int:
    from mpi4py import MPI

    from venosus.threed import pipe

    check_number(args.h, "--mesh-size-mm", lo=0.05, hi=1.5, unit="mm")  # below 0.05 mm: millions of cells
    _int_in(args.steps_per_period, "--steps-per-period", 8, 2000)
    check_number(args.periods, "--periods", lo=0.0, hi=20.0, lo_open=True)
    comm = MPI.COMM_WORLD
    out = output_dir(args.out, files=("summary.json",))
    case = pipe.PipeCase(h=args.h * 1e-3)
    if args.steady:
        res = pipe.run_steady(comm, case, solver=args.solver, scheme=args.scheme, convection=args.convection,
                             schur=args.schur)
    else:
        res = pipe.run_womersley(comm, case, args.steps_per_period, args.periods, solver=args.solver,
                                 scheme=args.scheme, convection=args.convection, schur=args.schur)
    if comm.rank == 0:
        (out / "summary.json").write_text(json.dumps(res, indent=2))
        print(f"pipe {res['case']}: {res['cells']} cells, h = {res['h']:.4f} (exact {res['h_exact']:.4f}, "
              f"err {res['err_h']:.2e}), dp = {res['dp_Pa']:.4f} Pa (exact {res['dp_exact_Pa']:.4f}, "
              f"err {res['err_dp']:.2e})")
    return 0


def _cfd(args) -> int:
    from mpi4py import MPI

    from venosus.threed import cfd

    cfg, ends_cal = dv_flow.flow_config(args, cfd.MIN_STEPS)
    output_dir(args.out, files=("summary.json", "history.csv", "fields.xdmf", "velocity_profiles.png",
                                "histories.png"))  # last: a refused run leaves no folder behind
    comm = MPI.COMM_WORLD
    if comm.rank == 0:
        print(f"lumped ends: {dv_calibrate.describe(ends_cal)}", flush=True)
    res = cfd.run(comm, cfg, pathlib.Path(args.out), log=lambda m: print(m, flush=True))
    if comm.rank == 0:
        ref = res["extra"]["thesis_CFD"] or {}
        for key in ("h_DVin", "Qsplit_DV_IUV", "PIV_DVin", "h_DVout", "h_LPV", "h_IUV", "PIV_DVout"):
            thesis = f" (thesis CFD {ref[key]:.2f})" if key in ref else ""
            print(f"{key} = {res[key]:.3f}{thesis}")
        print(f"{res['timing']['seconds_per_cycle']:.1f} s per cardiac cycle on {comm.size} rank(s)")
    return 0


def register(sub) -> None:
    p = sub.add_parser("dv", help="3D model of the IUV/DV/LPV bifurcation (thesis chapter 8)")
    dv = p.add_subparsers(dest="dv_command", metavar="SUBCOMMAND")

    case_grid = dv_flow.case_grid

    m = dv.add_parser("mesh", help="mesh a Table 8.4 case (XDMF for ParaView)")
    case_grid(m, "grid 2 takes about a minute")
    m.add_argument("--wall", action="store_true", help="also mesh the wall solid (conforming)")
    m.add_argument("--out", default="dv_mesh", metavar="DIR", help="output folder (default: dv_mesh)")
    m.set_defaults(func=_mesh)

    q = dv.add_parser("pipe", help="verification: Poiseuille / Womersley flow in a tube with a lumped outlet")
    g = q.add_mutually_exclusive_group(required=True)
    g.add_argument("--steady", action="store_true", help="steady Poiseuille flow")
    g.add_argument("--womersley", action="store_true", help="pulsatile Womersley flow")
    renamed(q, "--mesh-size-mm", "--h", type=float, default=0.6, dest="h", metavar="MM",
            help="mesh size (mm; tube R = 1.5 mm, L = 10 mm; default: 0.6)")
    q.add_argument("--steps-per-period", type=int, default=80, metavar="N", help="time steps per period (default: 80)")
    q.add_argument("--periods", type=float, default=1.0, metavar="N", help="periods to run (default: 1)")
    q.add_argument("--solver", choices=SOLVERS, default="direct",
                   help="flow solver (default: direct; see dv cfd)")
    q.add_argument("--scheme", choices=SCHEMES, default="be", help="time scheme (default: be; see dv cfd)")
    q.add_argument("--convection", choices=CONVECTION, default="implicit", help="(default: implicit; see dv cfd)")
    q.add_argument("--schur", choices=SCHUR_CHOICES, default="pcd", help="krylov only (default: pcd; see dv cfd)")
    q.add_argument("--out", default="dv_pipe", metavar="DIR", help="output folder (default: dv_pipe)")
    q.set_defaults(func=_pipe)

    w = dv.add_parser("wall-static", help="static analysis of the wall solid: lumen area and Zc(P) per interface "
                      "(Sec. 8.2.2, Fig. 8.5)")
    case_grid(w, "Table 8.5 grid level of the wall mesh")
    w.add_argument("--pressures-mmhg", metavar="A:B:STEP", default="",
                   help="lumen pressures in mmHg, from 0 (START:STOP:STEP or P1,P2,...; default: 0-20 mmHg, "
                        "finer below 4 mmHg)")
    w.add_argument("--out", default="dv_wall_static", metavar="DIR",
                   help="output folder (default: dv_wall_static)")
    w.set_defaults(func=dv_wall.wall_static)

    u = dv.add_parser("unload", help="the initial (unloaded) diameters of the compliant model: static inflation "
                      "to Table 8.4's diameters at the design pressures (for dv fsi --initial-geometry)")
    case_grid(u, "Table 8.5 grid level of the wall mesh")
    u.add_argument("--pressures-mmhg", metavar="P_IUV,P_LPV,P_DV", default="",
                   help="the design pressures (default: the cycle-mean face pressures of the calibration's last run)")
    u.add_argument("--ends", metavar="FILE", default="", help="the calibration whose pressures to use (default: packaged)")
    u.add_argument("--rtol", type=float, default=2e-3, metavar="R",
                   help="converged when no initial diameter changes by more than R (relative) in an iteration "
                        "(default: 2e-3)")
    u.add_argument("--resume", metavar="FILE", default="",
                   help="go on from the last iteration of an earlier run's initial_geometry.json (same case, grid, "
                        "--dv-cells and pressures; it is written after every iteration)")
    u.add_argument("--start-from", metavar="FILE", default="",
                   help="start from the last initial diameters of another run's initial_geometry.json (e.g. another "
                        "grid's; same case geometry, pressures and --delta-l-mm)")
    u.add_argument("--delta-l-mm", metavar="IUV,DV,LPV", default="",
                   help="the wall's end displacements in mm (default: Sec. 8.2.2's 1.6,1.6,0.6; 'dv stretch' "
                        "calibrates them)")
    u.add_argument("--out", default="dv_unload", metavar="DIR", help="output folder (default: dv_unload)")
    u.set_defaults(func=dv_wall.unload)

    k = dv.add_parser("calibrate", help="the reference-case calibration of the lumped ends: Rc_HeR for the "
                      "measured flow split (Sec. 8.2.2)")
    case_grid(k, "each run is a dv cfd run on it", dv_cells=False)
    k.add_argument("--target-split", type=float, default=None, metavar="S",
                   help="Q_DV/Q_IUV to reach (default: Haugen's measured 54.2/96.7 = 0.5605)")
    k.add_argument("--cycles", type=int, default=2, metavar="N", help="cardiac cycles per CFD run (default: 2)")
    k.add_argument("--wave-speed-table", metavar="DIR", default="",
                   help="Zc(P) of a 'dv wall-static' folder instead of the tube model")
    k.add_argument("--from", dest="from_run", metavar="DIR", default="",
                   help="a finished 'dv cfd' run of the same case, grid and geometry to start from, uncalibrated or not (saves one run)")
    k.add_argument("--out", default="dv_calibrate", metavar="DIR", help="output folder (default: dv_calibrate)")
    k.set_defaults(func=dv_calibrate.calibrate)

    c = dv.add_parser("cfd", help="rigid-wall CFD of a Table 8.4 case with lumped ends (summary.json, figures, XDMF)")
    dv_flow.flow_flags(c, "one cycle takes about 1 min on grid 1 and 7 min on grid 2 on two ranks (README, Speed)",
                       "dv_cfd")
    c.set_defaults(func=_cfd)

    dv_fsi.register(dv)
    dv_stretch.register(dv)

    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])
