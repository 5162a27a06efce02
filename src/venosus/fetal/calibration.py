"""The reference-case calibration of the 1D model's lumped ends (thesis Sec. 8.2.2, "Lumped models").

The thesis chose its lumped set so that the reference case (Table 8.4 case 2) gives the measured flow
split ``Q_DV / Q_IUV = 0.56`` (Haugen: 54.2 of 96.7 ml/min, :data:`TARGET_SPLIT`). As the 3D model
does (:mod:`venosus.threed.calibration`), one documented quantity is adjusted: the HeR Windkessel's
resistance ``Rc_HeR`` (Table 8.3: 0.16 mmHg s/ml), the one lumped element that moves the cycle-mean
split alone (``C`` does not enter the mean, Zc = rho c/A is fixed by the wall, Eq. 8.16, and Rc_IVC
can only lower the split).

The iteration (:func:`calibrate`): run 1 is the case with Table 8.3's Rc_HeR. Run 2 takes the value
the lumped circuit's mean-flow balance (:func:`venosus.fetal.network.mean_balance`, with its
pressure-dependent Zc) predicts for the target, shifted by what the circuit missed at run 1. Later
runs take the secant through the last two runs. It stops when a run's split is within
:data:`TOLERANCE` of the target (the same 0.005 as the 3D calibration: the target's two decimals),
after at most :data:`MAX_RUNS` runs; else :class:`~venosus.errors.ConvergenceError`, with the record
of the runs so far (``converged: false``) as its ``partial``. Every run is a full
:func:`venosus.fetal.run.run_case` (geometry calibration and periodic state) and is reported.

The record (:class:`EndsRecord`, JSON :data:`venosus.fetal.ends.FORMAT`) is what ``--ends FILE``
loads; the package ships the reference one (:data:`venosus.fetal.ends.PACKAGED`), made by
``venosus fetal calibrate --out src/venosus/data/calibration/fetal_ends_reference.json``.
The 1D ends' Zc is that of the 1D tube laws, not the 3D model's, so the calibrated Rc_HeR differs
from the 3D calibration's (4.769 mmHg s/ml, ``venosus/data/calibration/dv_ends_reference.json``).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

from venosus import __version__
from venosus.errors import ComputationError, ConvergenceError, InputError
from venosus.fetal.case import FetalCase
from venosus.fetal.ends import COMMAND, FORMAT, FORMAT_VERSION, QUANTITY, RC_HER_MAX
from venosus.fetal.network import mean_balance
from venosus.fetal.run import run_case
from venosus.io.results import write_json
from venosus.thesis import INPUTS

#: the target: Haugen's measured Q_DV / Q0 of the reference case (54.2 / 96.7 ml/min, Sec. 8.2.2)
TARGET_SPLIT = INPUTS.Q_DV_measured_ml_min / INPUTS.Q0_ml_min
#: |split - target| accepted (a choice, the 3D calibration's: the target 0.56 has two decimals)
TOLERANCE = 0.005
#: runs in all, the first (Table 8.3) one included (a choice: the prediction and three secant steps)
MAX_RUNS = 6
#: bisection steps of the circuit prediction on Rc_HeR in (0, RC_HER_MAX]
PREDICTION_STEPS = 40
#: the cycle means a run reports (FetalResult.outputs keys, clinical units)
RUN_OUTPUTS = ("Q_IUV_ml_min", "Q_DVin_ml_min", "Q_LPV_ml_min", "p_UV_mmHg", "p_IUV_mmHg", "p_DVin_mmHg",
               "p_DVout_mmHg", "p_LPV_mmHg", "p_IVC_mmHg", "Vmax_DVin_cm_s", "PIV_DVin")
ZC_NOTE = ("Rc_HeR of the 1D model: its matched ends have the 1D tube laws' Zc = rho c/A (Eq. 8.16), so it "
           "differs from the 3D calibration's (venosus/data/calibration/dv_ends_reference.json, "
           "4.769 mmHg s/ml), whose Zc and 3D pressure drops are its own")


def check_target(target, flag: str = "--target-split") -> float:
    """A flow split strictly between 0 and 1, or a one-line InputError naming ``flag``."""
    if isinstance(target, bool) or not isinstance(target, (int, float)) or not math.isfinite(target) \
            or not 0.0 < target < 1.0:
        raise InputError(f"{flag} {target!r}: expected a flow split Q_DV/Q_IUV strictly between 0 and 1 "
                         f"(default: Haugen's 54.2/96.7 = {TARGET_SPLIT:.4f})")
    return float(target)


@dataclass(frozen=True)
class EndsRecord:
    """A calibration: the target, the calibrated Rc_HeR and what every run measured (the JSON file)."""

    target_split: float
    tolerance: float
    Rc_HeR_mmHg_s_ml: float | None      # None when it did not converge
    table_8_3_Rc_HeR_mmHg_s_ml: float
    converged: bool
    split: float                        # of the last run
    iterations: int                     # runs, the first included
    residual: float                     # |split - target| of the last run
    runs: tuple = ()                    # ({"Rc_HeR_mmHg_s_ml", "split", "outputs", "prediction", ...}, ...)
    case: str = ""
    model: str = "1D network of venosus.fetal (the matched Windkessel ends' Zc from the 1D tube laws)"
    note: str = ZC_NOTE
    command: str = COMMAND
    quantity: str = QUANTITY
    venosus_version: str = __version__
    wall_time_s: float = 0.0
    format: str = FORMAT
    format_version: int = FORMAT_VERSION

    def as_dict(self) -> dict:
        d = asdict(self)
        d["runs"] = list(self.runs)
        return d


def _split_of_circuit(case: FetalCase, rc: float) -> float:
    b = mean_balance(case.replace(Rc_HeR_mmHg_s_ml=rc))
    return b.q_dv / (b.q_dv + b.q_lpv)


def predict(case: FetalCase, target: float, rc_run: float, split_run: float) -> dict:
    """The Rc_HeR (mmHg s/ml) whose lumped-circuit split (:func:`venosus.fetal.network.mean_balance`)
    is ``target`` shifted by the circuit's miss at a run (``split_run`` at ``rc_run``): bisection,
    the circuit's split rising with Rc_HeR."""
    offset = split_run - _split_of_circuit(case, rc_run)
    want = target - offset
    lo, hi = 0.0, RC_HER_MAX
    if not _split_of_circuit(case, 1e-6) < want < _split_of_circuit(case, hi):
        raise ConvergenceError(f"fetal calibration: the lumped circuit cannot reach the split {want:.4f} with "
                               f"Rc_HeR in (0, {RC_HER_MAX:g}] mmHg s/ml; {QUANTITY} cannot reach {target:.4f}",
                               iterations=1, residual=abs(split_run - target))
    for _ in range(PREDICTION_STEPS):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _split_of_circuit(case, mid) < want else (lo, mid)
    rc = 0.5 * (lo + hi)
    return {"method": "lumped-circuit mean-flow balance (venosus.fetal.network.mean_balance)",
            "Rc_HeR_mmHg_s_ml": rc, "circuit_offset": offset}


def _run(case: FetalCase, rc: float, progress=None) -> tuple[dict, object]:
    t0 = time.perf_counter()
    res = run_case(case.replace(Rc_HeR_mmHg_s_ml=rc), progress=progress)
    o = res.outputs
    return ({"Rc_HeR_mmHg_s_ml": rc, "split": o["Qsplit_DV_IUV"], "cycles": o["cycles"],
             "geometry_passes": o["calibration_iterations"], "periodic": o["periodic"],
             "wall_time_s": time.perf_counter() - t0, "outputs": {k: o[k] for k in RUN_OUTPUTS}}, res)


def calibrate(case: FetalCase | None = None, target: float = TARGET_SPLIT, *, tol: float = TOLERANCE,
              max_runs: int = MAX_RUNS, start: float | None = None, log=None, progress=None) -> EndsRecord:
    """Adjust ``Rc_HeR_mmHg_s_ml`` of ``case`` (default: the reference case, ``FetalCase()``) until its 1D
    run gives ``Qsplit_DV_IUV`` within ``tol`` of ``target``; ``start`` is run 1's Rc_HeR (default:
    Table 8.3's). ``log(line)`` gets one line per run; ``progress`` is run_case's. Returns the record;
    raises :class:`~venosus.errors.ConvergenceError` (``partial``: the record of the runs so far,
    ``converged`` false) when no run meets the target within ``max_runs`` runs, and re-raises a run's
    own failure with that ``partial``."""
    target = check_target(target)
    if not (isinstance(max_runs, int) and max_runs >= 2):
        raise InputError(f"max_runs {max_runs!r}: expected an integer >= 2 (the first run and one more)")
    if not (isinstance(tol, (int, float)) and 0.0 < tol < 1.0):
        raise InputError(f"tol {tol!r}: expected a split tolerance between 0 and 1")
    case = case or FetalCase()
    table = INPUTS.Rc_HeR_mmHg_s_ml
    rc = table if start is None else float(start)
    say = log or (lambda line: None)
    t0 = time.perf_counter()
    runs: list[dict] = []
    prediction: dict = {"method": "Table 8.3" if start is None else "start"}

    def record(converged: bool) -> EndsRecord:
        last = runs[-1] if runs else {"split": float("nan"), "Rc_HeR_mmHg_s_ml": None}
        return EndsRecord(target, tol, last["Rc_HeR_mmHg_s_ml"] if converged else None, table, converged,
                          last["split"], len(runs), abs(last["split"] - target), tuple(runs), case.name,
                          wall_time_s=time.perf_counter() - t0)

    for k in range(1, max_runs + 1):
        try:
            entry, _ = _run(case, rc, progress)
        except ComputationError as err:
            msg = f"fetal calibration: run {k} (Rc_HeR = {rc:.4g} mmHg s/ml) failed: {err}"
            new = (ConvergenceError(msg, iterations=err.iterations, residual=err.residual)
                   if isinstance(err, ConvergenceError) else type(err)(msg))
            new.partial = record(False)
            raise new from None
        entry["prediction"] = prediction
        runs.append(entry)
        miss = entry["split"] - target
        say(f"fetal calibration: run {k}: Rc_HeR = {rc:.4g} mmHg s/ml -> split {entry['split']:.4f} "
            f"(target {target:.4f}, miss {miss:+.4f}; {entry['cycles']} cycles, {entry['wall_time_s']:.1f} s)")
        if abs(miss) <= tol:
            return record(True)
        if k == max_runs:
            break
        if k == 1:
            prediction = predict(case, target, rc, entry["split"])
        else:
            a, b = runs[-2], runs[-1]
            slope = (b["split"] - a["split"]) / (b["Rc_HeR_mmHg_s_ml"] - a["Rc_HeR_mmHg_s_ml"])
            if not slope > 0:
                break  # the split must rise with Rc_HeR; anything else ends the iteration
            prediction = {"method": "secant through the last two runs", "slope_per_mmHg_s_ml": slope,
                          "Rc_HeR_mmHg_s_ml": b["Rc_HeR_mmHg_s_ml"] + (target - b["split"]) / slope}
        rc = prediction["Rc_HeR_mmHg_s_ml"]
        if not 0.0 < rc <= RC_HER_MAX:
            break
    rec = record(False)
    err = ConvergenceError(f"fetal calibration: split {rec.split:.4f} after {rec.iterations} runs, target "
                           f"{target:.4f} +/- {tol:g} (last Rc_HeR {runs[-1]['Rc_HeR_mmHg_s_ml']:.4g} mmHg s/ml"
                           + (f", next {rc:.4g} outside (0, {RC_HER_MAX:g}]" if not 0.0 < rc <= RC_HER_MAX else "")
                           + ")", iterations=rec.iterations, residual=rec.residual)
    err.partial = rec
    raise err


def write(path, rec: EndsRecord):
    """Write ``rec`` as JSON (``--ends FILE`` loads it when it converged)."""
    return write_json(path, rec.as_dict())
