"""``venosus dv fsi``: the compliant bifurcation, fluid and wall coupled by IQN-ILS (thesis Sec. 8.2.2).

    venosus dv fsi --case 2 --grid 1 --out out/dv_fsi_case2
    mpirun -n 2 venosus dv fsi --case 1 --grid 1 --out out/dv_fsi_case1
    venosus dv fsi --case 2 --out out/dv_fsi_case2 --resume          # after a killed run

The flags of ``dv cfd`` (case, grid, schedule, flow solver, lumped ends and their calibration) plus the
coupling's (``--coupling``, ``--reuse``, ``--omega``, ``--tolerance``, ``--max-iterations``), the wall's
``--rho-inf`` and ``--checkpoint-every`` / ``--resume``. Written to ``--out``: ``summary.json`` (the keys
of ``dv cfd`` with ``"model": "FSI"``, ``DPI_DVin``, ``DPI_DVout``, ``mean_coupling_iterations``,
``max_coupling_iterations``, ``coupling_iterations_per_step``, timing), ``history.csv`` (one row per step
as the steps finish: the ``dv cfd`` columns, the coupling iterations and residual, the wall's Newton
iterations, the lumen diameters ``D_<section>_mm``), ``wall.xdmf`` (the wall displacement at the last
step, for ParaView), the figures of ``dv cfd`` and ``checkpoint/``. A failed step exits with status 3,
the steps done kept. See docs/coupling.md, "The compliant bifurcation".
"""

from __future__ import annotations

import pathlib
from dataclasses import asdict

from venosus.cli import dv_flow
from venosus.cli.dv_common import delta_l_flag, int_in
from venosus.cli.fsi import COUPLINGS, REUSE_DEFAULT, algorithm, coupling_flags
from venosus.coupling.quasi_static import QuasiStatic
from venosus.errors import InputError
from venosus.io.schema import check_number

#: the coupling's relative tolerance by default (the tube benchmark's), its absolute floor (m) and cap
TOLERANCE_DEFAULT = 1e-3
ABSOLUTE_FLOOR_M = 1e-12
MAX_ITERATIONS_DEFAULT = 50


def register(dv) -> None:
    f = dv.add_parser("fsi", help="the compliant bifurcation: fluid and Eq. 8.12 wall coupled by IQN-ILS, with the "
                                  "lumped ends (summary.json with DPI, history.csv, wall.xdmf, figures)")
    dv_flow.flow_flags(f, "grid 1 takes about 15 s per step on one rank (README, Speed)", "dv_fsi", fields=False)
    f.add_argument("--coupling", choices=COUPLINGS, default="iqn-ils", help="coupling algorithm (default: iqn-ils)")
    f.add_argument("--reuse", type=int, default=None, metavar="Q",
                   help=f"IQN-ILS: time steps whose columns are reused, 0-100 (default: {REUSE_DEFAULT})")
    f.add_argument("--omega", type=float, default=None, metavar="W",
                   help="relaxation (-) of Gauss-Seidel, Aitken's first iteration or IQN-ILS' empty model")
    f.add_argument("--tolerance", type=float, default=TOLERANCE_DEFAULT, metavar="R",
                   help=f"relative coupling tolerance ||r|| <= R ||r0||, 0 < R < 1 (default: {TOLERANCE_DEFAULT:g})")
    f.add_argument("--max-iterations", type=int, default=MAX_ITERATIONS_DEFAULT, metavar="N",
                   help=f"coupling iterations per step before the run fails, 1-1000 (default: {MAX_ITERATIONS_DEFAULT})")
    f.add_argument("--rho-inf", type=float, default=None, metavar="R",
                   help="the wall's generalised-alpha spectral radius, 0-1 (default: 0.9)")
    f.add_argument("--start", choices=("ramp", "steady"), default="ramp",
                   help="ramp: from rest through the --ramp initialisation; steady: the steady coupled state at "
                        "the constant loads by quasi-static load steps, then the cycles at once (default: ramp)")
    f.add_argument("--static-steps", type=int, default=None, metavar="K",
                   help="--start steady: load steps up to full load, 1-100 (default: 8)")
    f.add_argument("--initial-geometry", metavar="FILE", default="",
                   help="the initial diameters of 'dv unload' (initial_geometry.json); --set items win over them "
                        "(default: Table 8.4's diameters as the initial geometry)")
    f.add_argument("--delta-l-mm", metavar="IUV,DV,LPV", default="",
                   help="the wall's end displacements in mm (default: those --initial-geometry was made with, else "
                        "Sec. 8.2.2's 1.6,1.6,0.6; 'dv stretch' calibrates them)")
    f.add_argument("--checkpoint-every", type=int, default=10, metavar="N",
                   help="write checkpoint/ every N steps, 0: never (default: 10)")
    f.add_argument("--resume", action="store_true", help="continue from --out's checkpoint/")
    f.set_defaults(func=cmd_fsi)


def check(args) -> dict:
    """The coupling flags checked (one-line InputError naming the flag)."""
    from venosus.threed.dv_fsi import RHO_INF, START

    return {**coupling_flags(args),
            "tolerance": check_number(args.tolerance, "--tolerance", lo=0.0, lo_open=True, hi=1.0, hi_open=True),
            "max_iterations": int_in(args.max_iterations, "--max-iterations", 1, 1000),
            "rho_inf": RHO_INF if args.rho_inf is None else check_number(args.rho_inf, "--rho-inf", lo=0.0, hi=1.0),
            "checkpoint_every": int_in(args.checkpoint_every, "--checkpoint-every", 0, 10_000),
            "static_steps": (START["load_steps"] if args.static_steps is None
                             else int_in(args.static_steps, "--static-steps", 1, 100))}


def cmd_fsi(args) -> int:
    from mpi4py import MPI

    from venosus.coupling import AbsoluteNorm, Convergence, Linear, RelativeNorm
    from venosus.io import checkpoint
    from venosus.io.outputs import output_dir
    from venosus.threed.dv_fsi import DVFSI
    from venosus.threed import dv_fsi_run
    from venosus.threed.wall_static import DELTA_L_MM, delta_l

    cfg, ends_cal = dv_flow.flow_config(args, 1)  # a truncated FSI summary holds counts, no splined columns
    s = check(args)
    dL = delta_l_flag(args.delta_l_mm)
    if args.initial_geometry:
        from dataclasses import replace

        from venosus.cli.dv_wall import initial_delta_l, initial_geometry

        cfg = replace(cfg, geometry={**initial_geometry(args.initial_geometry, args.case), **cfg.geometry})
        dL = dL or initial_delta_l(args.initial_geometry)  # the wall the initial geometry was unloaded with
    wall_dL = delta_l(dL)
    if wall_dL != DELTA_L_MM:  # in the settings a checkpoint is checked against (the default: absent, as before)
        s["delta_L_mm"] = wall_dL
    start = None
    if args.start == "steady":
        from dataclasses import replace

        from venosus.threed.dv_fsi import START

        start = QuasiStatic(**(START | {"load_steps": s["static_steps"]}))
        cfg = replace(cfg, t_ramp=0.0)
    elif args.static_steps is not None:
        raise InputError(f"--static-steps {args.static_steps}: only with --start steady")
    s["start"] = args.start
    comm = MPI.COMM_WORLD
    settings = {**{k: v for k, v in asdict(cfg).items() if k not in ("max_steps", "cycles")}, **s}
    if args.resume and not checkpoint.path(pathlib.Path(args.out), comm).is_file():
        checkpoint.read(pathlib.Path(args.out), comm, settings)  # the one-line refusal, before any meshing
    out = output_dir(args.out, files=dv_fsi_run.FILES)  # last: a refused run leaves no folder behind
    say = (lambda m: print(m, flush=True)) if comm.rank == 0 else (lambda m: None)
    say(f"lumped ends: {dv_flow.dv_calibrate.describe(ends_cal)}")
    criterion = RelativeNorm(s["tolerance"]) | AbsoluteNorm(ABSOLUTE_FLOOR_M)
    model = DVFSI(comm, cfg, algorithm(s), Linear(), Convergence(criterion, max_iterations=s["max_iterations"]),
                  rho_inf=s["rho_inf"], log=say, delta_l_mm=wall_dL)
    try:
        res = dv_fsi_run.run(model, cfg, pathlib.Path(out), checkpoint_every=s["checkpoint_every"],
                             resume=args.resume, settings=settings, start=start, log=say)
    finally:
        model.close()  # on every rank together (a collective destroy left to exit deadlocked)
    if "h_DVin" in res:
        ref = res["extra"]["thesis_FSI"]
        for key in ("h_DVin", "Qsplit_DV_IUV", "PIV_DVin", "DPI_DVin", "DPI_DVout", "h_DVout", "h_LPV"):
            thesis = f" (thesis FSI {ref[key]:.2f})" if key in ref else ""
            say(f"{key} = {res[key]:.3f}{thesis}")
    say(f"{res['steps']} steps, {res['mean_coupling_iterations']:.2f} coupling iterations per step (max "
        f"{res['max_coupling_iterations']}), {res['timing']['s_per_step']['total']:.1f} s per step on {comm.size} "
        f"rank(s); files in {out}/")
    return 0
