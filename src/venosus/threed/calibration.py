"""The reference-case calibration of the lumped ends (thesis Sec. 8.2.2, "Lumped models", last paragraph).

The thesis chose its lumped set so that the reference case 2 gives the measured flow split
``Q_DV / Q_IUV = 0.56`` (Haugen: 54.2 of 96.7 ml/min, :func:`venosus.thesis.measured_dv_shunt`'s
inputs); the split of case 2 is a calibration target there, cases 1 and 3-9 are predictions. Its free
choice was the Windkessels' ``Rc`` and ``C`` "adapted from" the literature. Here one quantity is
adjusted: the HeR Windkessel resistance ``Rc_HeR`` (:data:`QUANTITY`). It is the one lumped element
that moves the cycle-mean split alone: ``C`` does not enter the mean, ``Zc`` is fixed by the wall
(Eq. 8.16), and ``Rc_IVC`` (0.04 mmHg s/ml) can only lower the split.

The mean-flow balance (:func:`predict`) -- the cycle means of the WK3 ``P = P0 + (Zc + Rc) Q`` on each
path, and the 3D pressure drop of each path as measured in a CFD run, ``dP = R3D Q`` -- predicts
``Rc_HeR`` for the target split from one run; a CFD run with it confirms it. If the confirmed split misses
the target by more than ``tol``, the next value is the secant through the last two runs, for at most
``max_runs`` runs in all; otherwise :class:`~venosus.errors.ConvergenceError` (with the runs so far).

:func:`write` / :func:`load` keep a calibration as JSON (:data:`FORMAT`), which ``dv cfd --ends FILE`` loads;
the package ships the reference one (:data:`PACKAGED`). No DOLFINx here.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from venosus.errors import ConvergenceError, InputError
from venosus.thesis import INPUTS
from venosus.units import ML_PER_MIN, MMHG, MMHG_S_PER_ML

FORMAT = "venosus-dv-ends"
FORMAT_VERSION = 1
QUANTITY = "Rc_HeR_mmHg_s_ml"
#: the target: Haugen's measured Q_DV / Q0 of the reference case (54.2 / 96.7 ml/min, Sec. 8.2.2)
TARGET_SPLIT = INPUTS.Q_DV_measured_ml_min / INPUTS.Q0_ml_min
#: |split - target| accepted (a choice: the precision of the target, 0.56, given to two decimals)
TOLERANCE = 0.005
#: CFD runs in all, the first (uncalibrated) one included (a choice: the secant needs two after it)
MAX_RUNS = 5
#: the calibration shipped with the package, used by ``dv cfd`` by default
PACKAGED = "data/calibration/dv_ends_reference.json"


@dataclass(frozen=True)
class MeanState:
    """Cycle means of the last cycle of a run: face flows (m^3/s, positive along the flow) and
    pressures (Pa), and the split."""

    Q_IUV: float
    Q_DV: float
    Q_LPV: float
    P_IUV: float
    P_DV: float
    P_LPV: float

    @property
    def split(self) -> float:
        return self.Q_DV / self.Q_IUV

    @classmethod
    def from_history(cls, path, period: float) -> MeanState:
        """From a run's ``history.csv`` (columns Q_<FACE>_ml_min, P_<FACE>_mmHg; time t_s)."""
        import csv

        from venosus.clinical.indices import time_average
        from venosus.clinical.sites import last_cycle

        with open(path, newline="") as fh:
            rows = list(csv.DictReader(fh))
        if not rows:
            raise InputError(f"{path}: no rows")
        t = np.array([float(r["t_s"]) for r in rows])
        keep = last_cycle(t, period)

        def mean(key, scale):
            return abs(time_average(t[keep], np.array([float(r[key]) for r in rows])[keep])) * scale

        return cls(*(mean(f"Q_{f}_ml_min", ML_PER_MIN) for f in ("IUV", "DV", "LPV")),
                   *(mean(f"P_{f}_mmHg", MMHG) for f in ("IUV", "DV", "LPV")))


@dataclass(frozen=True)
class EndPath:
    """One outlet path's lumped end: reservoir ``P0`` (Pa, cycle mean), ``Rc`` (Pa s/m^3) and ``Zc(P)``."""

    P0: float
    Rc: float
    zc: object  # callable P -> Pa s/m^3


def predict(m: MeanState, target: float, dv: EndPath, lpv: EndPath, *, tol: float = 1e-10, max_it: int = 200) -> dict:
    """``Rc_HeR`` (mmHg s/ml) that gives ``target`` by the mean-flow balance, with the 3D drops of
    ``m`` as linear resistances; the balance's pressures and resistances as a dict."""
    check_target(target)
    Q0 = m.Q_IUV
    qd, ql = target * Q0, (1 - target) * Q0
    r3d_dv, r3d_lpv = (m.P_IUV - m.P_DV) / m.Q_DV, (m.P_IUV - m.P_LPV) / m.Q_LPV
    p_dv = m.P_DV
    for it in range(1, max_it + 1):  # P_DV = P0 + (Rc + Zc(P_DV)) Q_DV: a contraction (Zc Q << P)
        new = dv.P0 + (dv.Rc + dv.zc(p_dv)) * qd
        if abs(new - p_dv) <= tol * max(abs(new), 1.0):
            p_dv = new
            break
        p_dv = new
    else:
        raise ConvergenceError(f"calibration: the DV end's mean pressure did not settle in {max_it} iterations",
                               iterations=max_it, residual=abs(new - p_dv))
    p_j = p_dv + r3d_dv * qd
    p_lpv = p_j - r3d_lpv * ql
    rc = (p_lpv - lpv.P0) / ql - lpv.zc(p_lpv)
    out = {"Rc_HeR_mmHg_s_ml": rc / MMHG_S_PER_ML, "P_IUV_mmHg": p_j / MMHG, "P_DV_mmHg": p_dv / MMHG,
           "P_LPV_mmHg": p_lpv / MMHG, "R3D_DV_mmHg_s_ml": r3d_dv / MMHG_S_PER_ML,
           "R3D_LPV_mmHg_s_ml": r3d_lpv / MMHG_S_PER_ML, "Zc_DV_mmHg_s_ml": dv.zc(p_dv) / MMHG_S_PER_ML,
           "Zc_LPV_mmHg_s_ml": lpv.zc(p_lpv) / MMHG_S_PER_ML}
    if not rc > 0:
        raise ConvergenceError(f"calibration: the split {target:.3f} needs Rc_HeR = {rc / MMHG_S_PER_ML:.3g} "
                               f"mmHg s/ml (<= 0): the LPV path is too stiff already; {QUANTITY} cannot reach it")
    return out


def check_target(target: float, flag: str = "--target-split") -> float:
    if not (isinstance(target, (int, float)) and math.isfinite(target) and 0 < target < 1):
        raise InputError(f"{flag} {target!r}: expected a flow split Q_DV/Q_IUV strictly between 0 and 1")
    return float(target)


@dataclass
class Calibration:
    """A calibration: the case, the adjusted quantity's value, the target and what every run measured."""

    case: int
    grid: int
    target_split: float
    Rc_HeR_mmHg_s_ml: float
    table_8_3_Rc_HeR_mmHg_s_ml: float
    wave_speed_table: str
    converged: bool
    split: float
    runs: list = field(default_factory=list)   # [{"Rc_HeR_mmHg_s_ml", "split", "means", "prediction"}]
    quantity: str = QUANTITY
    format: str = FORMAT
    format_version: int = FORMAT_VERSION


def calibrate(run, first: MeanState, rc_first: float, paths, target: float = TARGET_SPLIT, *,
              tol: float = TOLERANCE, max_runs: int = MAX_RUNS, log=print) -> tuple[float, list]:
    """Adjust ``Rc_HeR`` until ``run(Rc_HeR)`` (a CFD run returning its :class:`MeanState`) gives
    ``target`` within ``tol``. ``first`` is a run with ``rc_first`` (mmHg s/ml); ``paths(rc)`` gives the
    (DV, LPV) :class:`EndPath` of the ends with that ``Rc_HeR``. Returns (Rc_HeR, runs)."""
    check_target(target)
    runs = [{"Rc_HeR_mmHg_s_ml": rc_first, "split": first.split, "means": asdict(first)}]
    pred = predict(first, target, *paths(rc_first))
    rc = pred["Rc_HeR_mmHg_s_ml"]
    log(f"calibration: run 1 (Rc_HeR = {rc_first:.4g} mmHg s/ml) split {first.split:.4f}; the mean-flow "
        f"balance predicts Rc_HeR = {rc:.4g} mmHg s/ml for {target:.4f}")
    for k in range(2, max_runs + 1):
        m = run(rc)
        runs.append({"Rc_HeR_mmHg_s_ml": rc, "split": m.split, "means": asdict(m), "prediction": pred})
        log(f"calibration: run {k} (Rc_HeR = {rc:.4g} mmHg s/ml) split {m.split:.4f} (target {target:.4f})")
        if abs(m.split - target) <= tol:
            return rc, runs
        a, b = runs[-2], runs[-1]
        slope = (b["split"] - a["split"]) / (b["Rc_HeR_mmHg_s_ml"] - a["Rc_HeR_mmHg_s_ml"])
        pred = {"secant_slope_per_mmHg_s_ml": slope}
        rc = b["Rc_HeR_mmHg_s_ml"] + (target - b["split"]) / slope
        if not rc > 0:
            break
    err = ConvergenceError(f"calibration: split {runs[-1]['split']:.4f} after {len(runs)} runs, target "
                           f"{target:.4f} +/- {tol} (last Rc_HeR {runs[-1]['Rc_HeR_mmHg_s_ml']:.4g} mmHg s/ml)",
                           iterations=len(runs), residual=abs(runs[-1]["split"] - target))
    err.partial = runs
    raise err


def write(path, cal: Calibration) -> Path:
    path = Path(path)
    path.write_text(json.dumps(asdict(cal), indent=2))
    return path


def load(path: str | None = None, flag: str = "--ends") -> dict:
    """A calibration file (default: the packaged reference one); one-line errors naming the file."""
    if path:
        src = str(path)
        try:
            text = Path(path).read_text()
        except OSError as exc:
            raise InputError(f"{flag} {src}: cannot read it ({exc.strerror})") from None
    else:
        src = f"venosus/{PACKAGED}"
        text = resources.files("venosus").joinpath(PACKAGED).read_text()
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(f"{flag} {src}: line {exc.lineno}: not JSON ({exc.msg})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise InputError(f"{flag} {src}: not a venosus ends calibration (expected \"format\": \"{FORMAT}\")")
    rc = data.get(QUANTITY)
    if not (isinstance(rc, (int, float)) and math.isfinite(rc) and rc > 0):
        raise InputError(f"{flag} {src}: {QUANTITY} = {rc!r}: expected a number > 0 (mmHg s/ml)")
    if data.get("converged") is not True:
        raise InputError(f"{flag} {src}: this calibration did not converge (\"converged\": "
                         f"{data.get('converged')!r}); rerun 'venosus dv calibrate'")
    data["source"] = src
    return data


def end_paths(ecfg, radii_m: dict[str, float]):
    """``paths(rc)`` for :func:`calibrate`: the (DV, LPV) :class:`EndPath` of ``ecfg``'s ends (an
    :class:`venosus.threed.ends.EndsConfig`) with ``Rc_HeR = rc``; Zc at the faces' areas ``pi r^2``."""
    from venosus.threed import ends

    imp = ends.impedances(ecfg, {face: radii_m[face] for face in ("DV", "LPV")})
    zc = {face: (lambda P, z=z, A=math.pi * radii_m[face] ** 2: z(P, A)) for face, z in imp.items()}
    p0w = ends.cycle_mean(ecfg.ivc_forcing())
    rc_ivc = INPUTS.Rc_IVC_mmHg_s_ml * MMHG_S_PER_ML

    def paths(rc):
        return (EndPath(p0w, rc_ivc, zc["DV"]),
                EndPath(ecfg.P0_HeR_mmHg * MMHG, rc * MMHG_S_PER_ML, zc["LPV"]))

    return paths
