"""Predictors: each is exact on polynomials in time of its order (and not of the next)."""

from __future__ import annotations

import numpy as np
import pytest

from venosus.coupling import Constant, Interface, Linear, Quadratic
from venosus.errors import InputError

PREDICTORS = {Constant: 0, Linear: 1, Quadratic: 2}
DT = 0.01
COEF = np.random.default_rng(5).normal(size=(4, 2, 3))  # polynomial coefficients of a (2, 3) block


def poly(t, degree):
    return sum(COEF[k] * t ** k for k in range(degree + 1))


def interface(t, degree):
    return Interface({"displacement": poly(t, degree), "scalar": [poly(t, degree)[0, 0]]})


def history(predictor, degree, levels):
    predictor.initialise(interface(0.0, degree))
    for n in range(1, levels):
        predictor.update(interface(n * DT, degree))
    return predictor.predict()


@pytest.mark.parametrize("cls,order", PREDICTORS.items())
def test_exact_on_polynomials_of_its_order(cls, order):
    for degree in range(order + 1):
        pred = history(cls(), degree, levels=5)
        exact = interface(5 * DT, degree)
        np.testing.assert_allclose(pred.flatten(), exact.flatten(), rtol=1e-12, atol=1e-13)


@pytest.mark.parametrize("cls,order", PREDICTORS.items())
def test_not_exact_on_the_next_order(cls, order):
    """Extrapolating a degree ``p + 1`` polynomial through the last ``p + 1`` levels misses it by
    ``exact - predicted = a_{p+1} (p + 1)! dt^{p+1}`` (the Lagrange remainder
    ``f^(p+1) / (p + 1)! * prod_j (t_{n+1} - t_{n-j})`` at equal spacing)."""
    degree = order + 1
    err = history(cls(), degree, levels=5)["displacement"] - poly(5 * DT, degree)
    expected = COEF[degree] * DT ** degree * np.prod(np.arange(1, degree + 1))
    np.testing.assert_allclose(err, -expected, rtol=1e-6)


@pytest.mark.parametrize("cls", PREDICTORS)
def test_the_first_steps_use_the_order_the_known_levels_allow(cls):
    """After one level: the constant; after two: the line, whatever the order."""
    p = cls()
    p.initialise(interface(0.0, 1))
    np.testing.assert_array_equal(p.predict().flatten(), interface(0.0, 1).flatten())
    p.update(interface(DT, 1))
    expected = interface(DT, 1).flatten() if cls is Constant else interface(2 * DT, 1).flatten()
    np.testing.assert_allclose(p.predict().flatten(), expected, rtol=1e-13)


def test_checkpoint_and_layout_errors():
    p = Quadratic()
    with pytest.raises(InputError, match="initialise"):
        p.predict()
    history(p, 2, 3)
    q = Quadratic()
    q.restore_checkpoint(p.save_checkpoint())
    assert q.predict() == p.predict()
    with pytest.raises(InputError, match="x has blocks"):
        p.update(Interface({"displacement": np.zeros((2, 3))}))
