"""The flags that ``venosus dv cfd`` and ``venosus dv fsi`` share: the case, grid, schedule, flow solver
and lumped ends, checked once into a :class:`venosus.threed.cfd.CFDConfig` before any meshing.

Only argparse and the checks live here; DOLFINx is imported by the handlers.
"""

from __future__ import annotations

from venosus.cli import dv_calibrate
from venosus.cli.dv_common import DEFAULT_CASE, DEFAULT_GRID, MAX_CYCLES
from venosus.cli.dv_common import geometry as _geometry
from venosus.cli.dv_common import grid_level as _grid
from venosus.cli.dv_common import int_in as _int_in
from venosus.cli.dv_common import overrides as _overrides
from venosus.io.schema import check_number
from venosus.threed.choices import CONVECTION, SCHEMES, SCHUR_CHOICES, SOLVER_CHOICES


def case_grid(q, grid_help: str, dv_cells: bool = True) -> None:
    q.add_argument("--case", type=int, default=DEFAULT_CASE, metavar="N",
                   help=f"case of thesis Table 8.4, 1-9 (default: {DEFAULT_CASE}, the reference case)")
    q.add_argument("--grid", type=int, default=DEFAULT_GRID, metavar="N",
                   help=f"grid level 1-4 of Table 8.5 (default: {DEFAULT_GRID}, the coarsest); {grid_help}")
    q.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="override a geometry parameter (mm, deg), repeatable, e.g. notch_radius=0.5")
    if dv_cells:
        q.add_argument("--dv-cells", type=float, default=0.0, metavar="N",
                       help="cells across the local DV radius, 0-12 (the DV-resolved grids; default: 0, the "
                            "grid level as it is)")


def flow_flags(c, grid_help: str, out_default: str, fields: bool = True) -> None:
    """The flags of a flow run of the bifurcation (``dv cfd``, ``dv fsi``); ``fields``: offer
    ``--fields-every`` (the rigid CFD's XDMF flow fields)."""
    case_grid(c, grid_help)
    c.add_argument("--cycles", type=int, default=3, metavar="N",
                   help="cardiac cycles after the ramp (0.43 s each; default: 3, as the thesis)")
    c.add_argument("--ramp", type=float, default=0.2, metavar="S", help="initialisation ramp (s; default: 0.2)")
    c.add_argument("--solver", choices=SOLVER_CHOICES, default="auto",
                   help="auto (default): lagged below 150 k unknowns, compressed up to 1 M (krylov with "
                        "--convection extrapolated or linearised), krylov from there on; "
                        "lagged: GMRES "
                        "preconditioned by a lagged MUMPS LU; compressed: the same with a single-precision "
                        "block-low-rank LU (half the memory, faster on fine grids); direct: LU every iteration; "
                        "krylov: FGMRES + Schur field split, memory linear in the grid; projection (experimental, "
                        "rigid CFD only): pressure correction with the ends implicit in its pressure step, "
                        "several times faster but percent-level splitting errors (docs/threed.md, Flow solvers)")
    c.add_argument("--scheme", choices=SCHEMES, default="be",
                   help="time scheme: be (backward Euler, default) or bdf2 (second order)")
    c.add_argument("--convection", choices=CONVECTION, default="implicit",
                   help="implicit: the convection iterated to the tolerance in each step (default); extrapolated: "
                        "the convecting velocity from the last two levels (one matrix per step; alternates "
                        "at the isthmus on grids 3-4); linearised: one Newton step about that velocity (one "
                        "matrix per step, the velocity components coupled)")
    c.add_argument("--schur", choices=SCHUR_CHOICES, default="pcd",
                   help="krylov only: the Schur complement approximation, pcd (pressure convection-diffusion, "
                        "default) or cc (Cahouet-Chabard)")
    c.add_argument("--ksp-rtol", type=float, default=1e-8, metavar="RTOL",
                   help="lagged, compressed, krylov: each linear solve's residual relative to its right-hand "
                        "side (default 1e-8; docs/threed.md, Flow solvers, for what a looser one changes)")
    c.add_argument("--steps", type=int, default=None, metavar="N",
                   help="stop after N time steps (timing; summary.json then holds the last steps run, "
                        "with truncated: true)")
    c.add_argument("--wave-speed", type=float, default=None, metavar="M_S",
                   help="constant wave speed (m/s) for Zc = rho c / A (default: the tube model of Table 8.2)")
    c.add_argument("--wave-speed-table", metavar="DIR", default="",
                   help="Zc(P) of a 'dv wall-static' folder (the static analysis, Fig. 8.5) instead of the tube model")
    c.add_argument("--ends", metavar="FILE", default="",
                   help="a calibration of the lumped ends ('dv calibrate' ends.json; default: the packaged "
                        "reference calibration of case 2)")
    c.add_argument("--uncalibrated", action="store_true",
                   help="the raw Table 8.3 ends, without the reference-case calibration")
    c.add_argument("--ivc-waveform", metavar="FILE", default="",
                   help="CSV table t_over_T,PW replacing the built-in IVC waveform PW(t) of Eq. 8.22 (the "
                        "1D scenarios' ivc_waveform)")
    c.add_argument("--a-wave-extra-mmhg", type=float, default=0.0, metavar="MMHG",
                   help="extra height of the IVC A wave (mmHg; raised end-diastolic pressure; the 1D "
                        "scenarios' A_wave_extra_mmHg; default: 0)")
    if fields:
        c.add_argument("--fields-every", type=int, default=4, metavar="N",
                       help="XDMF output every N steps of the last cycle (0: none; default: 4)")
    c.add_argument("--out", default=out_default, metavar="DIR", help=f"output folder (default: {out_default})")


def flow_config(args, min_steps: int):
    """The flags of :func:`flow_flags` checked (one-line InputError naming the flag) into a
    ``CFDConfig``; with the lumped ends' calibration record (None: uncalibrated)."""
    from venosus.lumped.forcing import load
    from venosus.threed.cfd import CFDConfig

    _geometry(args)  # validates --case and --set before any meshing
    _grid(args)
    check_number(args.dv_cells, "--dv-cells", lo=0.0, hi=12.0)
    _int_in(args.cycles, "--cycles", 1, MAX_CYCLES)
    check_number(args.ramp, "--ramp", lo=0.0, hi=2.0, unit="s")
    fields_every = _int_in(getattr(args, "fields_every", 0), "--fields-every", 0, 10_000)
    if args.steps is not None:
        _int_in(args.steps, "--steps", min_steps, 1_000_000)
    check_number(args.ksp_rtol, "--ksp-rtol", lo=1e-14, hi=1e-3)
    if args.wave_speed is not None:
        check_number(args.wave_speed, "--wave-speed", lo=0.0, hi=100.0, lo_open=True, unit="m/s")
    if args.ivc_waveform:
        load(args.ivc_waveform)  # a bad table is refused before any meshing
    check_number(args.a_wave_extra_mmhg, "--a-wave-extra-mmhg", lo=0.0, hi=30.0, unit="mmHg")
    ends_cal = dv_calibrate.ends_calibration(args)
    cfg = CFDConfig(case=args.case, grid=args.grid, dv_cells=args.dv_cells, cycles=args.cycles, t_ramp=args.ramp,
                    solver=args.solver, scheme=args.scheme, convection=args.convection, schur=args.schur,
                    ksp_rtol=args.ksp_rtol, max_steps=args.steps,
                    wave_speed_m_s=args.wave_speed, geometry=_overrides(args),
                    fields_every=fields_every, ivc_waveform=args.ivc_waveform or "",
                    A_wave_extra_mmHg=args.a_wave_extra_mmhg, wave_speed_table=args.wave_speed_table,
                    Rc_HeR_mmHg_s_ml=ends_cal["Rc_HeR_mmHg_s_ml"] if ends_cal else None,
                    calibration=ends_cal["source"] if ends_cal else "")
    return cfg, ends_cal
