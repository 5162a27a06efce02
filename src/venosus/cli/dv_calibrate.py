"""``venosus dv calibrate`` and the choice of lumped ends of ``dv cfd`` (:mod:`venosus.threed.calibration`)."""

from __future__ import annotations

import json
import pathlib

from venosus.cli.dv_common import MAX_CYCLES, grid_level, int_in
from venosus.errors import ComputationError, InputError
from venosus.io.outputs import output_dir


def ends_calibration(args) -> dict | None:
    """The calibration ``dv cfd`` runs with: ``--ends FILE``, none with ``--uncalibrated``, else the packaged
    reference one when the run's wave-speed model is the one it was made with (else none, said)."""
    from venosus.threed import calibration as cal
    from venosus.threed.ends import read_tables

    if args.wave_speed_table:
        read_tables(args.wave_speed_table)  # a bad table is refused before any meshing
        if args.wave_speed is not None:
            raise InputError("give --wave-speed or --wave-speed-table, not both")
    if args.uncalibrated:
        if args.ends:
            raise InputError("give --ends FILE or --uncalibrated, not both")
        return None
    if not args.ends and (args.wave_speed is not None or args.wave_speed_table):
        return None  # the packaged calibration belongs to the tube model's Zc
    data = cal.load(args.ends or None)
    made_with = data.get("wave_speed_table", "")
    if args.ends:
        if args.wave_speed is not None or made_with != args.wave_speed_table:
            raise InputError(f"--ends {args.ends}: made with the wave speeds of "
                             f"{made_with or 'the tube model'}; this run uses "
                             f"{args.wave_speed_table or ('--wave-speed ' + str(args.wave_speed) if args.wave_speed else 'the tube model')}")
    return data


def describe(ends_cal: dict | None) -> str:
    if not ends_cal:
        return "uncalibrated (Table 8.3 Rc_HeR)"
    return (f"calibrated Rc_HeR = {ends_cal['Rc_HeR_mmHg_s_ml']:.4g} mmHg s/ml from {ends_cal['source']} "
            f"(case {ends_cal['case']} grid {ends_cal['grid']} split {ends_cal['split']:.3f})")


def calibrate(args) -> int:
    from dataclasses import replace

    from mpi4py import MPI

    from venosus.threed import calibration as cal
    from venosus.threed import cfd, ends
    from venosus.threed.geometry import Bifurcation
    from venosus.units import MM

    grid_level(args)
    target = cal.TARGET_SPLIT if args.target_split is None else cal.check_target(args.target_split)
    int_in(args.cycles, "--cycles", 1, MAX_CYCLES)
    if args.wave_speed_table:
        ends.read_tables(args.wave_speed_table)  # a bad table is refused before any run
    first = None
    table_rc = cal.INPUTS.Rc_HeR_mmHg_s_ml
    rc_first = table_rc
    if args.from_run:
        first, rc_first = _first_run(args, cal)
    out = output_dir(args.out, files=("ends.json",))
    comm = MPI.COMM_WORLD
    base = cfd.CFDConfig(case=args.case, grid=args.grid, cycles=args.cycles, fields_every=0,
                         wave_speed_table=args.wave_speed_table)
    period = cal.INPUTS.period_s
    log = (lambda m: print(m, flush=True)) if comm.rank == 0 else (lambda m: None)

    def run(rc, name=None):
        folder = out / (name or f"run_Rc_HeR_{rc:.4g}")
        folder.mkdir(exist_ok=True)
        cfg = base if rc is None else replace(base, Rc_HeR_mmHg_s_ml=rc)
        if _finished(folder, cfg):  # a resumed calibration: this run is done already
            log(f"calibration: reusing the finished run in {folder}")
        else:
            cfd.run(comm, cfg, folder, log=lambda m: None)
        return comm.bcast(cal.MeanState.from_history(folder / "history.csv", period) if comm.rank == 0 else None)

    if first is None:
        log(f"calibration: run 1, the uncalibrated ends (Table 8.3 Rc_HeR = {table_rc} mmHg s/ml), case "
            f"{args.case} grid {args.grid}, {args.cycles} cycles")
        first = run(None, "run_uncalibrated")
    radii = {k: v[2] * MM for k, v in Bifurcation.from_case(args.case).faces().items()}
    ecfg = ends.EndsConfig(wave_speed_table=args.wave_speed_table)
    record = cal.Calibration(args.case, args.grid, target, float("nan"), table_rc, args.wave_speed_table,
                             False, first.split)
    try:
        rc, runs = cal.calibrate(run, first, rc_first, cal.end_paths(ecfg, radii), target, log=log)
    except ComputationError as err:
        record.runs = getattr(err, "partial", None) or []
        if comm.rank == 0:
            cal.write(out / "ends.json", record)
        raise type(err)(f"{err} (every run measured is in {out / 'ends.json'}, \"converged\": false)") from None
    record.Rc_HeR_mmHg_s_ml, record.runs, record.converged, record.split = rc, runs, True, runs[-1]["split"]
    if comm.rank == 0:
        cal.write(out / "ends.json", record)
        log(f"calibrated: Rc_HeR = {rc:.4g} mmHg s/ml (Table 8.3: {table_rc}), split {record.split:.4f} "
            f"(target {target:.4f}) after {len(runs)} runs; use it with: venosus dv cfd --ends {out / 'ends.json'}")
    return 0


def _finished(folder: pathlib.Path, cfg) -> bool:
    """Whether ``folder`` holds a finished ``dv cfd`` run of exactly ``cfg`` (resuming a calibration)."""
    from dataclasses import asdict

    try:
        done = json.loads((folder / "summary.json").read_text()).get("config")
    except (OSError, json.JSONDecodeError):
        return False
    return done == json.loads(json.dumps(asdict(cfg))) and (folder / "history.csv").is_file()


def _first_run(args, cal):
    """``--from DIR``: the MeanState and Rc_HeR of a finished ``dv cfd`` run of the same case, grid,
    geometry and wave speeds (uncalibrated, or with any Rc_HeR: the calibration starts from it)."""
    from venosus.threed.geometry import Bifurcation

    folder = pathlib.Path(args.from_run)
    try:
        summary = json.loads((folder / "summary.json").read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError(f"--from {folder}: no readable summary.json of a 'dv cfd' run ({exc})") from None
    c = summary.get("config", {})
    default_notch = Bifurcation.from_case(args.case).notch_radius if 1 <= args.case <= 9 else None
    want = {"case": args.case, "grid": args.grid, "wave_speed_table": args.wave_speed_table, "wave_speed_m_s": None}
    for k, v in want.items():
        if c.get(k, "" if k == "wave_speed_table" else None) != v:
            raise InputError(f"--from {folder}: its run has {k} = {c.get(k)!r}; the calibration needs {v!r}")
    extra = {k: v for k, v in (c.get("geometry") or {}).items() if not (k == "notch_radius" and v == default_notch)}
    if extra or summary.get("notch_radius_mm", default_notch) != default_notch:
        raise InputError(f"--from {folder}: its run changes the geometry ({extra or summary.get('notch_radius_mm')}); "
                         f"the calibration is of the default geometry of case {args.case}")
    rc = c.get("Rc_HeR_mmHg_s_ml")
    return (cal.MeanState.from_history(folder / "history.csv", cal.INPUTS.period_s),
            cal.INPUTS.Rc_HeR_mmHg_s_ml if rc is None else float(rc))
