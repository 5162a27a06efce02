"""``venosus dv wall-static``: the static analysis of the wall solid (:mod:`venosus.threed.wall_static`)."""

from __future__ import annotations

from venosus.cli.dv_common import delta_l_flag, geometry, grid_level
from venosus.errors import InputError
from venosus.io.outputs import output_dir
from venosus.io.schema import check_number


def _pressure_list(text: str, flag: str) -> list[float]:
    """``A:B:STEP`` (inclusive) or ``P1,P2,...`` in mmHg."""
    try:
        if ":" in text:
            a, b, step = (float(x) for x in text.split(":"))
            if not step > 0 or b < a:
                raise ValueError
            n = int(round((b - a) / step))
            return [a + k * step for k in range(n + 1)]
        return [float(x) for x in text.split(",")]
    except ValueError:
        raise InputError(f"{flag} {text!r}: expected START:STOP:STEP or P1,P2,... in mmHg") from None


def wall_static(args) -> int:
    from mpi4py import MPI

    from venosus.threed import wall_static

    geom = geometry(args)
    grid_level(args)
    p = wall_static.check_pressures(
        _pressure_list(args.pressures_mmhg, "--pressures-mmhg") if args.pressures_mmhg
        else wall_static.PRESSURES_MMHG, "--pressures-mmhg")
    out = output_dir(args.out, files=("summary.json", "zc.png", "wave_speed_IUV.csv"))
    comm = MPI.COMM_WORLD
    check_number(args.dv_cells, "--dv-cells", lo=0.0, hi=12.0)
    res = wall_static.run(comm, geom, args.grid, p, out, log=lambda m: print(m, flush=True), dv_cells=args.dv_cells)
    if comm.rank == 0:
        for f, d in res["faces"].items():
            print(f"Gamma_{f}: A {d['A_mm2'][0]:.3f} -> {d['A_mm2'][-1]:.3f} mm^2, c {min(d['c_m_s']):.2f}-"
                  f"{max(d['c_m_s']):.2f} m/s over 0-{p[-1]:g} mmHg")
        print(f"{res['newton']['load_steps']} load steps, {res['newton']['iterations_total']} Newton iterations, "
              f"{res['seconds']:.0f} s; tables in {out}/wave_speed_*.csv (use with dv cfd --wave-speed-table {out})")
    return 0


def unload(args) -> int:
    """``venosus dv unload``: the initial diameters whose static inflation gives Table 8.4's
    (:mod:`venosus.threed.unloaded`), into ``initial_geometry.json`` for ``dv fsi --initial-geometry``."""
    import json

    from mpi4py import MPI

    from venosus.cli.dv_common import overrides
    from venosus.errors import ConvergenceError
    from venosus.threed.unloaded import unload as find
    from venosus.units import MMHG

    geometry(args)
    grid_level(args)
    pressures, source = design_pressures(args)
    dL = delta_l_flag(args.delta_l_mm)
    out = output_dir(args.out, files=("initial_geometry.json",))
    comm = MPI.COMM_WORLD
    say = (lambda m: print(m, flush=True)) if comm.rank == 0 else (lambda m: None)
    say(f"design pressures ({source}): P_IUV {pressures.P_IUV / MMHG:.2f}, P_LPV {pressures.P_LPV / MMHG:.2f}, "
        f"P_DV {pressures.P_DV / MMHG:.2f} mmHg")
    check_number(args.dv_cells, "--dv-cells", lo=0.0, hi=12.0)
    head = {"case": args.case, "grid": args.grid, "dv_cells_across": args.dv_cells,
            "design_pressures_mmHg": {k: getattr(pressures, k) / MMHG for k in ("P_IUV", "P_LPV", "P_DV")},
            "pressures_from": source}
    if dL is not None:  # the wall's end displacements, when not the thesis'
        head["delta_L_mm"] = dL
    check_number(args.rtol, "--rtol", lo=1e-6, hi=0.1)
    resume = _resume_history(args.resume, head) if args.resume else None
    if args.start_from and args.resume:
        raise InputError("--start-from and --resume: give one (a resume goes on from its own last iteration)")
    start = _start_diameters(args.start_from, head) if args.start_from else None

    def keep(history):  # after every iteration: a stopped run keeps what it computed
        if comm.rank == 0:
            (out / "initial_geometry.json").write_text(json.dumps(
                {**head, "converged": False, "status": "running", "history": history}, indent=2))

    try:
        rep = find(comm, args.case, args.grid, pressures, overrides(args), log=say, dv_cells=args.dv_cells,
                   rtol=args.rtol, resume=resume, on_iteration=keep, dL_mm=dL, start=start)
    except ConvergenceError as err:  # a failed calibration keeps what it measured
        if comm.rank == 0:
            (out / "initial_geometry.json").write_text(json.dumps(
                {**head, "converged": False, "error": str(err), "history": err.partial or []}, indent=2))
        raise ConvergenceError(f"{err}; the iterations done are in {out / 'initial_geometry.json'} "
                               f"(converged: false)") from None
    record = {**head, "converged": rep.converged, "iterations": rep.iterations, "residual": rep.residual,
              "set": {k: round(v, 4) for k, v in rep.D0_mm.items()}, "history": rep.history}
    if comm.rank == 0:
        (out / "initial_geometry.json").write_text(json.dumps(record, indent=2))
    flags = " ".join(f"--set {k}={v:.4f}" for k, v in rep.D0_mm.items())
    say(f"initial diameters after {rep.iterations} iterations (change {rep.residual:.1e}): {flags}; "
        f"written to {out / 'initial_geometry.json'} (dv fsi --initial-geometry)")
    return 0


def design_pressures(args):
    """The design pressures of ``--pressures-mmhg`` or of the calibration ``--ends`` (packaged by
    default), and where they came from (dv unload, dv stretch)."""
    from venosus.threed import calibration as cal
    from venosus.threed.unloaded import DesignPressures
    from venosus.units import MMHG

    if args.pressures_mmhg:
        values = _pressure_list(args.pressures_mmhg, "--pressures-mmhg")
        if len(values) != 3:
            raise InputError(f"--pressures-mmhg {args.pressures_mmhg!r}: expected P_IUV,P_LPV,P_DV (three values)")
        return DesignPressures(*(v * MMHG for v in values)), "--pressures-mmhg"
    data = cal.load(args.ends or None)
    return (DesignPressures.from_calibration(data),
            f"the cycle-mean face pressures of the last run of {args.ends or 'the packaged calibration'}")


def _read_json(path: str, flag: str):
    """The JSON of the file a flag names (a one-line InputError naming both otherwise)."""
    import json
    from pathlib import Path

    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        raise InputError(f"{flag} {path}: cannot read it as JSON ({exc})") from None


def same_pressures(data: dict, head: dict, where: str) -> None:
    """A one-line InputError naming ``where`` unless the file record ``data`` was made at the design
    pressures of ``head`` (``design_pressures_mmHg``, to 1e-6 relative)."""
    mine, theirs = head["design_pressures_mmHg"], data.get("design_pressures_mmHg") or {}
    for k, v in mine.items():
        if not isinstance(theirs.get(k), (int, float)) or abs(theirs[k] - v) > 1e-6 * max(1.0, abs(v)):
            raise InputError(f"{where}: made at {k} = {theirs.get(k)} mmHg, this run has {v:.6g} mmHg")


def _resume_history(path: str, head: dict) -> list:
    """The ``history`` of an earlier ``dv unload`` file made for the same problem (``--resume``)."""
    data = _read_json(path, "--resume")
    if not isinstance(data, dict) or not isinstance(data.get("history"), list) or not data["history"]:
        raise InputError(f"--resume {path}: expected the initial_geometry.json of 'dv unload' with a non-empty 'history'")
    for key in ("case", "grid", "dv_cells_across", "delta_L_mm"):
        if data.get(key) != head.get(key):
            raise InputError(f"--resume {path}: made with {key} {data.get(key)}, this run has {head.get(key)}")
    same_pressures(data, head, f"--resume {path}")
    return data["history"]


#: the Table 8.4 inputs that make a case's geometry (the IVC pulsation PA_IVC does not)
GEOMETRY_INPUTS = ("D_IUV_mm", "D_LPV_mm", "D_DVin_mm", "D_DVout_mm", "alpha0_DV_deg", "alpha0_IUV_deg")


def geometry_difference(a: int, b: int) -> str:
    """'' when Table 8.4 cases ``a`` and ``b`` have one geometry, else which input differs and how."""
    from venosus.thesis import case_inputs

    ra, rb = case_inputs(a), case_inputs(b)
    for k in GEOMETRY_INPUTS:
        if ra[k] != rb[k]:
            return f"{k} is {rb[k]:g}, not {ra[k]:g}"
    return ""


def _start_diameters(path: str, head: dict) -> dict[str, float]:
    """``--start-from``: the initial diameters (mm) of the last iteration of another ``dv unload`` file of
    the same case geometry, pressures and end displacements (another grid's, say)."""
    from venosus.threed.unloaded import DIAMETERS

    data = _read_json(path, "--start-from")
    hist = data.get("history") if isinstance(data, dict) else None
    if not isinstance(hist, list) or not hist or not isinstance(hist[-1].get("D0_mm"), dict):
        raise InputError(f"--start-from {path}: expected the initial_geometry.json of 'dv unload' with iterations")
    differ = geometry_difference(data.get("case"), head["case"]) if data.get("case") in range(1, 10) else "case"
    if differ or data.get("delta_L_mm") != head.get("delta_L_mm"):
        raise InputError(f"--start-from {path}: made for case {data.get('case')} with delta_L_mm "
                         f"{data.get('delta_L_mm')}; this run is case {head['case']} with {head.get('delta_L_mm')}")
    same_pressures(data, head, f"--start-from {path}")
    last = hist[-1]["D0_mm"]
    try:
        return {k: float(last[k]) for k in DIAMETERS}
    except (KeyError, TypeError, ValueError):
        raise InputError(f"--start-from {path}: its last iteration lacks D0_mm of " + ", ".join(DIAMETERS)) from None


def initial_geometry(path: str, case: int) -> dict[str, float]:
    """The ``set`` of a ``dv unload`` file for ``case`` (one-line InputError naming the file otherwise).
    A file made for another case with the same Table 8.4 geometry is accepted: cases 1-3 differ in the
    IVC pulsation alone, and ``dv unload``'s design pressures are the calibration's, not the case's."""
    from venosus.threed.geometry import RANGES, parameter_problem

    data = _read_json(path, "--initial-geometry")
    if not isinstance(data, dict) or not isinstance(data.get("set"), dict):
        raise InputError(f"--initial-geometry {path}: expected the initial_geometry.json of 'dv unload' (a 'set' object)")
    made_for = data.get("case")
    if made_for != case:  # cases of one Table 8.4 geometry (1-3 differ in PA_IVC alone) share it
        if not isinstance(made_for, int) or not 1 <= made_for <= 9:
            raise InputError(f"--initial-geometry {path}: case {made_for!r}, expected a Table 8.4 case (1-9)")
        differ = geometry_difference(made_for, case)
        if differ:
            raise InputError(f"--initial-geometry {path}: made for case {made_for}, this run is case {case}, "
                             f"whose Table 8.4 {differ}")
    if not data.get("converged"):
        raise InputError(f"--initial-geometry {path}: its fixed point did not converge")
    out = {}
    for k, v in data["set"].items():
        if k not in RANGES or parameter_problem(k, v):
            raise InputError(f"--initial-geometry {path}: set.{k} = {v!r} is not a valid geometry parameter")
        out[k] = float(v)
    return out


def initial_delta_l(path: str) -> dict[str, float] | None:
    """The end displacements (mm) a ``dv unload`` file was made with (its ``delta_L_mm``; None: the
    thesis'), checked (one-line InputError naming the file)."""
    from venosus.threed.wall_static import delta_l

    data = _read_json(path, "--initial-geometry")
    dL = data.get("delta_L_mm") if isinstance(data, dict) else None
    if dL is None:
        return None
    if not isinstance(dL, dict):
        raise InputError(f"--initial-geometry {path}: delta_L_mm = {dL!r}, expected an object IUV, DV, LPV (mm)")
    return delta_l(dL, f"--initial-geometry {path}: delta_L_mm")
