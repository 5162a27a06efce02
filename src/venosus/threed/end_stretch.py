"""The wall's end displacements ``Delta L`` calibrated by the thesis' criterion (Sec. 8.2.2, 8.3.2).

Sec. 8.2.2 stretches the IUV, DV and LPV by forced axial displacements ``Delta L`` of their end faces,
"chosen to prevent buckling of the veins and preserve the initial shape of the IUV, DV and LPV
bifurcation at physiological pressure", and Sec. 8.3.2 says how: "determined from initial static
tests on the solid model for reference case 2, so that after pressurization of the LPV, DV and IUV
bifurcation, the position of the insertion point of the DV onto the LPV/IUV (i.e. at the D_DV_isth)
is approximately the same as in initial geometry". Its values (IUV 1.6, DV 1.6, LPV 0.6 mm) belong to
its own initial geometry, which is lost (Fig. 8.2); on the unloaded geometry of ``dv unload`` they let
the insertion point move by 2.7 mm (measured: docs/coupling.md).

:func:`calibrate` makes that a named step. The residual is the insertion point's displacement ``r``
(mm, three components): the mean displacement of the isthmus section ``DVin_0``'s ring of lumen nodes
after the static analysis of :func:`venosus.threed.unloaded.static_analysis` (the wall stretched by
``Delta L``, then loaded to the design pressures). The unknowns are the three ``Delta L``. From the
start (the thesis' values by default):

* the Jacobian ``J = dr / d(Delta L)`` by forward differences (``h_mm`` per end, three analyses), then
  Broyden's rank-one update after every step;
* the step ``s = -J^+ r``: least squares, minimum norm, singular values below ``RCOND`` of the largest
  dropped (the out-of-plane component of ``r`` is zero by symmetry until the wall bends out of its
  plane, so ``J`` can be nearly singular), shortened to the trust radius on any end (``max_step_mm``
  at first) and kept in :data:`venosus.threed.wall_static.DELTA_L_RANGE_MM`;
* a step is taken when it lowers ``|r|`` (the radius then doubles, up to ``max_step_mm``); otherwise
  the calibration stays where it was, with ``J`` updated by what the step measured, and the radius
  halves (the analysis is marked ``rejected``);
* converged when ``|r| <= tol_mm``; after ``max_iter`` steps a :class:`ConvergenceError` with every
  analysis in ``partial``.

Each analysis is recorded (``Delta L``, ``r``, the loaded diameter ratios), and a resumed calibration
replays the recorded analyses instead of repeating them (the algorithm is deterministic). The
analyses cost minutes each on grid 1 (``dv unload``'s); ``evaluate`` stands in for them in the tests.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from venosus.errors import ComputationError, ConvergenceError, InputError

#: the end faces, in the order of the unknowns
ENDS = ("IUV", "DV", "LPV")
#: singular values of J below RCOND times the largest are dropped in the step (a choice)
RCOND = 1e-3
#: defaults (mm; choices): the tolerance on |r| (3 % of the DV inlet's 1.6 mm, a fourteenth of grid 1's
#: 0.69 mm wall cells), the forward-difference step and the largest step of an end
TOL_MM, H_MM, MAX_STEP_MM = 0.05, 0.25, 1.0


@dataclass
class StretchReport:
    """The calibrated ``Delta L`` (mm per end), whether ``|r| <= tol``, the steps taken, ``|r|`` (mm)
    at the result, and every analysis ``{"dL_mm", "shift_mm", "role", ...}`` in order."""

    dL_mm: dict
    converged: bool
    iterations: int
    residual_mm: float
    history: list = field(default_factory=list)


def step(J: np.ndarray, r: np.ndarray, max_step_mm: float) -> np.ndarray:
    """The minimum-norm least-squares step ``-J^+ r`` (singular values below :data:`RCOND` of the
    largest dropped), scaled down so that no end moves by more than ``max_step_mm``."""
    s = -np.linalg.lstsq(np.asarray(J, float), np.asarray(r, float), rcond=RCOND)[0]
    big = float(np.max(np.abs(s)))
    return s * (max_step_mm / big) if big > max_step_mm else s


def broyden(J: np.ndarray, s: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Broyden's ("good") rank-one update of ``J`` for the step ``s`` that changed ``r`` by ``y``."""
    s, y = np.asarray(s, float), np.asarray(y, float)
    return J + np.outer(y - J @ s, s) / float(s @ s)


def _clip(x: np.ndarray) -> np.ndarray:
    from venosus.threed.wall_static import DELTA_L_RANGE_MM

    return np.clip(x, *DELTA_L_RANGE_MM)


def _difference(x: float, h: float) -> float:
    """The forward-difference step of one end: ``+h``, or ``-h`` where ``x + h`` leaves the range."""
    from venosus.threed.wall_static import DELTA_L_RANGE_MM

    return h if x + h <= DELTA_L_RANGE_MM[1] else -h


def calibrate(evaluate, dL0: dict | None = None, *, tol_mm: float = TOL_MM, h_mm: float = H_MM,
              max_step_mm: float = MAX_STEP_MM, max_iter: int = 6, resume: list | None = None,
              on_analysis=None, log=None) -> StretchReport:
    """``Delta L`` (mm) with the insertion point in place (module docstring). ``evaluate(dL_mm)`` is one
    static analysis: ``{"shift_mm": [x, y, z], "ratio": {...}}`` for ``dL_mm`` (a dict over
    :data:`ENDS`); ``dL0``: the start (default: the thesis' values); ``resume``: the ``history`` of an
    earlier run from the same start (its analyses are replayed); ``on_analysis(history)`` after each
    new analysis. Raises :class:`ConvergenceError` with the analyses in ``partial``."""
    from venosus.threed.wall_static import delta_l

    for name, v, lo in (("tol_mm", tol_mm, 0.0), ("h_mm", h_mm, 0.0), ("max_step_mm", max_step_mm, 0.0)):
        if not (np.isfinite(v) and v > lo):
            raise InputError(f"Delta L calibration: {name} = {v!r}, expected a positive number (mm)")
    x = np.array([delta_l(dL0, "Delta L calibration start")[k] for k in ENDS])
    replay = list(resume or [])
    history: list = []
    say = log or (lambda m: None)

    def analyse(xv: np.ndarray, role: str) -> np.ndarray:
        dL = {k: float(v) for k, v in zip(ENDS, xv)}
        if replay:
            rec = replay.pop(0)
            if not (isinstance(rec, dict) and isinstance(rec.get("dL_mm"), dict)
                    and all(abs(float(rec["dL_mm"].get(k, np.nan)) - dL[k]) <= 1e-9 for k in ENDS)):
                raise InputError(f"Delta L calibration: the history to resume from does not follow this start "
                                 f"(analysis {len(history) + 1}: {rec.get('dL_mm') if isinstance(rec, dict) else rec} "
                                 f"there, {dL} here)")
            history.append(rec)
        else:
            try:
                res = evaluate(dL)
            except ComputationError as err:
                failed = ConvergenceError(f"Delta L calibration, analysis {len(history) + 1} (" + ", ".join(
                    f"{k} {v:.3f}" for k, v in dL.items()) + f" mm): {err}", iterations=len(history))
                failed.partial = history
                raise failed from None
            shift = [float(v) for v in res["shift_mm"]]
            history.append({"role": role, "dL_mm": dL, "shift_mm": shift,
                            "shift_norm_mm": float(np.linalg.norm(shift)), "ratio": res.get("ratio", {})})
            if on_analysis is not None:
                on_analysis(history)
        r = np.asarray(history[-1]["shift_mm"], float)
        say(f"Delta L calibration, {role}: " + ", ".join(f"{k} {v:.3f}" for k, v in dL.items())
            + " mm -> insertion point moved by (" + ", ".join(f"{v:+.3f}" for v in r) + f") mm, |r| {np.linalg.norm(r):.3f} mm")
        return r

    r = analyse(x, "start")
    J, radius = None, max_step_mm
    for it in range(max_iter + 1):
        res = float(np.linalg.norm(r))
        if res <= tol_mm:
            return StretchReport({k: float(v) for k, v in zip(ENDS, x)}, True, it, res, history)
        if it == max_iter:
            break
        if J is None:
            J = np.empty((r.size, len(ENDS)))
            for j, k in enumerate(ENDS):
                e = np.zeros(len(ENDS))
                e[j] = _difference(x[j], h_mm)
                J[:, j] = (analyse(x + e, f"difference in {k}") - r) / e[j]
        x_new = _clip(x + step(J, r, radius))
        r_new = analyse(x_new, f"step {it + 1}")
        J = broyden(J, x_new - x, r_new - r)  # what the step taught, taken or not
        if np.linalg.norm(r_new) < res:
            x, r = x_new, r_new
            radius = min(max_step_mm, 2.0 * radius)
        else:  # no decrease: stay, and try a shorter step with the updated model
            radius = 0.5 * float(np.max(np.abs(x_new - x)))
            history[-1]["rejected"] = True
    err = ConvergenceError(f"Delta L calibration: the insertion point still moves by {res:.3f} mm (tol {tol_mm:g} "
                           f"mm) after {max_iter} steps", iterations=max_iter, residual=res)
    err.partial = history
    raise err


def static_evaluation(comm, geom, grid, pressures, log=None):
    """``evaluate`` for :func:`calibrate`: the static analysis of the wall of ``geom`` (isthmus
    calibrated) on ``grid`` at the design ``pressures`` (:func:`venosus.threed.unloaded.static_analysis`)."""
    from venosus.threed import unloaded

    def evaluate(dL_mm: dict) -> dict:
        return unloaded.static_analysis(comm, geom, grid, pressures, log=log, dL_mm=dL_mm)

    return evaluate
