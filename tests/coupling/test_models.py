"""The IQN-ILS least-squares model: QR filtering, the least-squares prediction, reuse of q steps."""

from __future__ import annotations

import numpy as np
import pytest

from venosus.coupling import LeastSquaresModel, filtered_qr
from venosus.coupling.models import EPSILON
from venosus.errors import InputError

RNG = np.random.default_rng(11)


def test_duplicate_and_dependent_columns_are_dropped():
    a, b, c = RNG.normal(size=(3, 8))
    v = np.column_stack([a, b, 2.0 * a, c, b - 3.0 * c, np.zeros(8), c])
    q, r, kept = filtered_qr(v)
    assert kept == [0, 1, 3]  # the newer of each dependent set stays
    np.testing.assert_allclose(q @ r, v[:, kept], atol=1e-14)
    np.testing.assert_allclose(q.T @ q, np.eye(3), atol=1e-14)
    assert np.all(np.diag(r) > 0) and np.allclose(r, np.triu(r))


def test_the_filter_criterion_is_relative_to_the_column_length():
    """A column whose part outside the newer columns is ``delta`` times its length is dropped iff
    ``delta < epsilon`` (independent of the scale of the data)."""
    e = np.eye(5)
    for scale in (1e-9, 1.0, 1e9):
        for delta, dropped in ((0.1 * EPSILON, True), (10 * EPSILON, False)):
            col = scale * (e[:, 0] + delta * e[:, 1])
            _, _, kept = filtered_qr(np.column_stack([scale * e[:, 0], col]))
            assert kept == ([0] if dropped else [0, 1]), (scale, delta)


def test_more_columns_than_rows_keep_at_most_n():
    v = RNG.normal(size=(4, 9))
    q, _, kept = filtered_qr(v)
    assert kept == [0, 1, 2, 3] and q.shape == (4, 4)


def feed(model, rs, xts):
    model.initialise_step()
    for r, xt in zip(rs, xts):
        model.add(r, xt)


def test_the_prediction_is_the_least_squares_combination_and_survives_duplicates():
    """Iterations that repeat a residual difference give duplicate columns: the model drops them and
    predicts W c with c the least-squares solution on the kept columns (numpy.linalg.lstsq)."""
    n = 7
    r = [RNG.normal(size=n) for _ in range(4)]
    rs = [r[0], r[1], r[2], r[2] + (r[1] - r[0]), r[3]]  # the 3rd difference repeats the 1st
    xts = [RNG.normal(size=n) for _ in rs]
    model = LeastSquaresModel(q=0)
    feed(model, rs, xts)
    assert model.columns == 3
    v, w = model.matrices()
    dv = np.column_stack([rs[k + 1] - rs[k] for k in range(4)][::-1])  # newest first
    dw = np.column_stack([xts[k + 1] - xts[k] for k in range(4)][::-1])
    np.testing.assert_array_equal(v, dv[:, [0, 1, 2]])
    np.testing.assert_array_equal(w, dw[:, [0, 1, 2]])
    target = RNG.normal(size=n)
    c, *_ = np.linalg.lstsq(dv[:, :3], target, rcond=None)
    pred = model.predict(target)
    assert np.all(np.isfinite(pred))
    np.testing.assert_allclose(pred, dw[:, :3] @ c, rtol=1e-12, atol=1e-12)


def test_q_zero_resets_every_step_and_q_keeps_q_steps():
    n = 6
    fresh = LeastSquaresModel(q=0)
    reuse = LeastSquaresModel(q=2)
    per_step = []
    for step in range(4):
        rs = [RNG.normal(size=n) for _ in range(3)]  # 2 columns per step
        xts = [RNG.normal(size=n) for _ in range(3)]
        for model in (fresh, reuse):
            model.initialise_step()
            assert model.is_ready() == (model is reuse and step > 0)
            feed(model, rs, xts)
            model.finalise_step()
        per_step.append(reuse.columns)
    assert fresh.columns == 0
    assert per_step == [2, 4, 4, 4]  # 2 columns a step, the last q = 2 steps kept


def test_checkpoint_restores_the_reused_columns():
    model = LeastSquaresModel(q=3)
    feed(model, [RNG.normal(size=5) for _ in range(3)], [RNG.normal(size=5) for _ in range(3)])
    model.finalise_step()
    other = LeastSquaresModel(q=3)
    other.restore_checkpoint(model.save_checkpoint())
    target = RNG.normal(size=5)
    np.testing.assert_array_equal(other.predict(target), model.predict(target))


def test_predict_without_columns_is_an_input_error():
    model = LeastSquaresModel()
    model.initialise_step()
    model.add(np.ones(3), np.ones(3))
    assert not model.is_ready()
    with pytest.raises(InputError, match="no columns"):
        model.predict(np.ones(3))
    model.add(np.zeros(3), np.ones(3))
    with pytest.raises(InputError, match="length 4: expected 3"):
        model.predict(np.ones(4))
