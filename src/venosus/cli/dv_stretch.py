"""``venosus dv stretch``: the wall's end displacements ``Delta L`` by the thesis' criterion.

    mpirun -n 2 venosus dv stretch --case 2 --grid 1 --dv-cells 3 \\
        --initial-geometry benchmarks/results/fsi/unloaded_case2_grid1_dv3.json --out DIR

Sec. 8.3.2: ``Delta L`` keep the DV's insertion point (the isthmus) where it was in the initial
geometry after pressurisation (:mod:`venosus.threed.end_stretch`). Each iteration is a static analysis
of the wall at the design pressures (those of ``dv unload``). Written to ``--out``:
``end_stretch.json`` (after every analysis: the case, grid, pressures, geometry, each analysis'
``Delta L`` and insertion-point motion, and at the end ``converged`` and ``delta_L_mm``), for
``dv unload --delta-l-mm`` and ``dv fsi --delta-l-mm``. See docs/coupling.md.
"""

from __future__ import annotations

from venosus.cli import dv_flow
from venosus.cli.dv_common import delta_l_flag, geometry, grid_level, int_in
from venosus.errors import InputError
from venosus.io.outputs import output_dir
from venosus.io.schema import check_number

FILE = "end_stretch.json"


def register(dv) -> None:
    from venosus.threed.end_stretch import H_MM, MAX_STEP_MM, TOL_MM

    s = dv.add_parser("stretch", help="the wall's end displacements Delta L that keep the DV's insertion point in "
                                      "place at the design pressures (Sec. 8.3.2)")
    dv_flow.case_grid(s, "Table 8.5 grid level of the wall mesh")
    s.add_argument("--initial-geometry", metavar="FILE", default="",
                   help="the initial diameters of 'dv unload' (default: Table 8.4's); --set items win over them")
    s.add_argument("--pressures-mmhg", metavar="P_IUV,P_LPV,P_DV", default="",
                   help="the design pressures (default: the cycle-mean face pressures of the calibration's last run)")
    s.add_argument("--ends", metavar="FILE", default="", help="the calibration whose pressures to use (default: packaged)")
    s.add_argument("--delta-l-mm", metavar="IUV,DV,LPV", default="",
                   help="where to start, mm (default: Sec. 8.2.2's 1.6,1.6,0.6)")
    s.add_argument("--tol-mm", type=float, default=TOL_MM, metavar="MM",
                   help=f"converged when the insertion point moves by at most this (default: {TOL_MM:g} mm)")
    s.add_argument("--difference-mm", type=float, default=H_MM, metavar="MM",
                   help=f"the forward-difference step of the first Jacobian (default: {H_MM:g} mm)")
    s.add_argument("--max-step-mm", type=float, default=MAX_STEP_MM, metavar="MM",
                   help=f"the longest change of one end in a step (default: {MAX_STEP_MM:g} mm)")
    s.add_argument("--max-iter", type=int, default=6, metavar="N", help="steps before it fails, 1-30 (default: 6)")
    s.add_argument("--resume", metavar="FILE", default="",
                   help=f"replay the analyses of an earlier run's {FILE} (same problem) and go on")
    s.add_argument("--out", default="dv_stretch", metavar="DIR", help="output folder (default: dv_stretch)")
    s.set_defaults(func=stretch)


def stretch(args) -> int:
    import json
    from dataclasses import asdict

    from mpi4py import MPI

    from venosus.cli.dv_common import overrides
    from venosus.cli.dv_wall import design_pressures, initial_geometry
    from venosus.errors import ConvergenceError
    from venosus.threed import end_stretch as es
    from venosus.threed import mesh as mesh_mod
    from venosus.units import MMHG

    base = geometry(args)
    grid_level(args)
    check_number(args.dv_cells, "--dv-cells", lo=0.0, hi=12.0)
    tol = check_number(args.tol_mm, "--tol-mm", lo=0.0, lo_open=True, hi=5.0)
    h = check_number(args.difference_mm, "--difference-mm", lo=0.0, lo_open=True, hi=2.0)
    max_step = check_number(args.max_step_mm, "--max-step-mm", lo=0.0, lo_open=True, hi=5.0)
    max_iter = int_in(args.max_iter, "--max-iter", 1, 30)
    start = delta_l_flag(args.delta_l_mm)
    pressures, source = design_pressures(args)
    initial = initial_geometry(args.initial_geometry, args.case) if args.initial_geometry else {}
    head = {"case": args.case, "grid": args.grid, "dv_cells_across": args.dv_cells,
            "design_pressures_mmHg": {k: getattr(pressures, k) / MMHG for k in ("P_IUV", "P_LPV", "P_DV")},
            "pressures_from": source, "initial_geometry": args.initial_geometry or None,
            "set": {**initial, **overrides(args)}, "start_mm": start, "tol_mm": tol}
    resume = _resume(args.resume, head) if args.resume else None
    out = output_dir(args.out, files=(FILE,))
    comm = MPI.COMM_WORLD
    say = (lambda m: print(m, flush=True)) if comm.rank == 0 else (lambda m: None)
    say(f"design pressures ({source}): P_IUV {pressures.P_IUV / MMHG:.2f}, P_LPV {pressures.P_LPV / MMHG:.2f}, "
        f"P_DV {pressures.P_DV / MMHG:.2f} mmHg")

    def write(record):
        if comm.rank == 0:
            (out / FILE).write_text(json.dumps({**head, **record}, indent=2))

    geom, _ = mesh_mod.calibrated(comm, base.replace(**initial, **overrides(args)))
    evaluate = es.static_evaluation(comm, geom, mesh_mod.dv_resolved(args.grid, args.dv_cells), pressures, log=say)
    try:
        rep = es.calibrate(evaluate, start, tol_mm=tol, h_mm=h, max_step_mm=max_step, max_iter=max_iter,
                           resume=resume, log=say,
                           on_analysis=lambda hist: write({"converged": False, "status": "running", "history": hist}))
    except ConvergenceError as err:  # a failed calibration keeps what it measured
        write({"converged": False, "error": str(err), "history": getattr(err, "partial", None) or []})
        raise ConvergenceError(f"{err}; the analyses done are in {out / FILE} (converged: false)") from None
    write({**{k: v for k, v in asdict(rep).items() if k != "dL_mm"}, "delta_L_mm": rep.dL_mm})
    flag = ",".join(f"{rep.dL_mm[k]:.4f}" for k in es.ENDS)
    say(f"Delta L after {rep.iterations} steps ({len(rep.history)} static analyses): the insertion point moves by "
        f"{rep.residual_mm:.3f} mm; --delta-l-mm {flag} (IUV,DV,LPV) for dv unload and dv fsi; in {out / FILE}")
    return 0


def _resume(path: str, head: dict) -> list:
    """The analyses of an earlier ``end_stretch.json`` of the same problem (``--resume``)."""
    from venosus.cli.dv_wall import _read_json, same_pressures

    data = _read_json(path, "--resume")
    if not isinstance(data, dict) or not isinstance(data.get("history"), list):
        raise InputError(f"--resume {path}: expected the {FILE} of 'dv stretch' (a 'history' list)")
    for key in ("case", "grid", "dv_cells_across", "set", "start_mm"):
        if data.get(key) != head[key]:
            raise InputError(f"--resume {path}: made with {key} {data.get(key)}, this run has {head[key]}")
    same_pressures(data, head, f"--resume {path}")
    return data["history"]
