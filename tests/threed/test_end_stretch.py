"""The Delta L calibration (venosus.threed.end_stretch) on stand-ins for the static analysis, whose
roots are known in closed form; the real analysis (minutes per call on grid 1) is in docs/coupling.md."""

import numpy as np
import pytest

from venosus.errors import ComputationError, ConvergenceError, InputError
from venosus.threed import end_stretch as es
from venosus.threed.wall_static import DELTA_L_MM, DELTA_L_RANGE_MM, delta_l

#: a stand-in sensitivity (mm of insertion-point motion per mm of Delta L), full rank
A = np.array([[0.6, -0.3, 0.8], [0.2, 0.9, -0.1], [0.05, 0.1, 0.4]])
ROOT = np.array([2.1, 0.9, 1.3])


def linear(A_, root, calls=None):
    def evaluate(dL):
        if calls is not None:
            calls.append(dict(dL))
        x = np.array([dL[k] for k in es.ENDS])
        return {"shift_mm": list(A_ @ (x - root)), "ratio": {"D_DVin": 1.5}}
    return evaluate


def test_a_linear_response_is_solved_by_the_first_step():
    """Forward differences are exact for a linear r, so the first step lands on the root: the start,
    three differences and one step, five analyses in all."""
    calls = []
    rep = es.calibrate(linear(A, ROOT, calls), tol_mm=1e-9)
    assert rep.converged and rep.iterations == 1 and len(calls) == 5 == len(rep.history)
    assert [rep.dL_mm[k] for k in es.ENDS] == pytest.approx(list(ROOT), abs=1e-9)
    assert calls[0] == DELTA_L_MM  # from the thesis' values
    assert [h["role"] for h in rep.history] == ["start", "difference in IUV", "difference in DV",
                                                "difference in LPV", "step 1"]
    assert rep.residual_mm <= 1e-9


def test_an_unknown_direction_of_the_shift_takes_the_smallest_change():
    """With the out-of-plane row zero (symmetry), two equations for three unknowns: the step is the
    minimum-norm one, so the change of Delta L lies in the row space of the sensitivity (orthogonal to
    its null vector) and the insertion point lands in place."""
    B = A.copy()
    B[2] = 0.0
    rep = es.calibrate(linear(B, ROOT), tol_mm=1e-9)
    x0 = np.array([DELTA_L_MM[k] for k in es.ENDS])
    x = np.array([rep.dL_mm[k] for k in es.ENDS])
    assert rep.converged and rep.iterations == 1
    assert np.linalg.norm(B @ (x - ROOT)) <= 1e-9
    null = np.cross(B[0], B[1])
    assert abs(np.dot(x - x0, null)) <= 1e-9 * np.linalg.norm(null)
    # the minimum-norm change, by hand: B^T (B B^T)^-1 (B (ROOT - x0)) over the two rows
    b = B[:2]
    expected = b.T @ np.linalg.solve(b @ b.T, b @ (ROOT - x0))
    assert x - x0 == pytest.approx(expected, abs=1e-9)


def _nonlinear(calls=None, fail_at=None):
    def evaluate(dL):
        if calls is not None:
            calls.append(dict(dL))
            if fail_at is not None and len(calls) == fail_at:
                raise ComputationError("stand-in: the wall's Newton failed")
        e = np.array([dL[k] for k in es.ENDS]) - ROOT
        return {"shift_mm": list(A @ e + 0.3 * e ** 2), "ratio": {}}
    return evaluate


def test_a_nonlinear_response_converges_by_broyden_steps():
    """r = A e + 0.3 e^2 (e = Delta L - ROOT): Broyden's updates converge to the root within the
    tolerance, with one analysis per step after the differences."""
    calls = []
    rep = es.calibrate(_nonlinear(calls), tol_mm=1e-6, max_iter=15)
    assert rep.converged and rep.residual_mm <= 1e-6
    assert [rep.dL_mm[k] for k in es.ENDS] == pytest.approx(list(ROOT), abs=1e-5)
    assert len(calls) == 4 + rep.iterations


def test_a_long_step_is_shortened_and_a_calibration_short_of_steps_raises():
    far = np.array([4.5, 0.1, 4.0])
    with pytest.raises(ConvergenceError, match=r"still moves by .* after 1 steps") as exc:
        es.calibrate(linear(A, far), tol_mm=1e-6, max_step_mm=0.5, max_iter=1)
    hist = exc.value.partial
    assert len(hist) == 5
    moved = np.array([hist[-1]["dL_mm"][k] - hist[0]["dL_mm"][k] for k in es.ENDS])
    assert np.max(np.abs(moved)) == pytest.approx(0.5, rel=1e-12)


def test_a_resumed_calibration_replays_its_analyses_and_ends_where_an_uninterrupted_one_does():
    """Interrupted at its 7th analysis (a stand-in failure), the calibration raises with the six done;
    resumed from them it computes only the analyses after them and ends on the uninterrupted result."""
    whole = es.calibrate(_nonlinear(), tol_mm=1e-6, max_iter=15)
    calls = []
    with pytest.raises(ConvergenceError, match="analysis 7") as exc:
        es.calibrate(_nonlinear(calls, fail_at=7), tol_mm=1e-6, max_iter=15)
    done = exc.value.partial
    assert len(done) == 6
    again = []
    rep = es.calibrate(_nonlinear(again), tol_mm=1e-6, max_iter=15, resume=done)
    assert rep.dL_mm == whole.dL_mm and rep.iterations == whole.iterations
    assert len(again) == len(whole.history) - 6
    with pytest.raises(InputError, match="does not follow this start"):
        es.calibrate(_nonlinear(), {"DV": 1.0}, resume=done)


def test_bad_settings_and_end_displacements_are_one_line_errors():
    with pytest.raises(InputError, match="tol_mm = -1"):
        es.calibrate(linear(A, ROOT), tol_mm=-1.0)
    with pytest.raises(InputError, match="unknown end 'IVC'"):
        es.calibrate(linear(A, ROOT), {"IVC": 1.0})
    hi = DELTA_L_RANGE_MM[1]
    with pytest.raises(InputError, match=f"DV = 9.0 mm, expected 0 ... {hi:g} mm"):
        delta_l({"DV": 9.0}, "--delta-l-mm")
    assert delta_l({"LPV": 0.2}) == {**DELTA_L_MM, "LPV": 0.2}


def test_end_frames_carry_the_given_end_displacements():
    pytest.importorskip("dolfinx")
    from venosus.threed.geometry import Bifurcation
    from venosus.threed.wall_static import end_frames
    from venosus.units import MM

    frames = {f.name: f.dL for f in end_frames(Bifurcation.from_case(2), {"DV": 0.8})}
    assert frames == pytest.approx({"IUV": 1.6 * MM, "DV": 0.8 * MM, "LPV": 0.6 * MM}, rel=1e-12)
