"""Interface data: named blocks, the flat vector and back, arithmetic against plain numpy, layouts."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from venosus.coupling import Interface
from venosus.errors import InputError

RNG = np.random.default_rng(3)
D = RNG.normal(size=(4, 3))
P = RNG.normal(size=4)


def make(d=D, p=P) -> Interface:
    return Interface({"displacement": d, "pressure": p})


def test_flatten_is_the_blocks_in_order_and_unflatten_inverts_it():
    x = make()
    flat = x.flatten()
    assert flat.shape == (16,) and x.size == 16
    np.testing.assert_array_equal(flat, np.concatenate([D.ravel(), P]))
    y = x.unflatten(flat)
    assert y == x and y.names == ("displacement", "pressure") and y.shapes == {"displacement": (4, 3), "pressure": (4,)}
    np.testing.assert_array_equal(y["displacement"], D)


def test_arithmetic_and_norms_match_numpy_on_the_flat_vectors():
    x, y = make(), make(2 * D + 1, P ** 2)
    np.testing.assert_allclose((x + y).flatten(), x.flatten() + y.flatten(), rtol=0, atol=0)
    np.testing.assert_allclose((x - y).flatten(), x.flatten() - y.flatten(), rtol=0, atol=0)
    np.testing.assert_allclose((0.5 * x).flatten(), 0.5 * x.flatten(), rtol=0, atol=0)
    np.testing.assert_allclose((x * 3).flatten(), 3 * x.flatten(), rtol=0, atol=0)
    np.testing.assert_allclose((x / 4).flatten(), x.flatten() / 4, rtol=0, atol=0)
    np.testing.assert_allclose((-x).flatten(), -x.flatten(), rtol=0, atol=0)
    assert x.norm() == pytest.approx(np.sqrt(np.sum(D ** 2) + np.sum(P ** 2)), rel=1e-15)
    assert x.norm(np.inf) == pytest.approx(max(np.abs(D).max(), np.abs(P).max()), rel=0)
    assert x.dot(y) == pytest.approx(float(np.sum(D * (2 * D + 1)) + np.sum(P ** 3)), rel=1e-14)


def test_an_interface_is_immutable_and_copies_its_input():
    d = D.copy()
    x = make(d)
    d[0, 0] = 99.0
    assert x["displacement"][0, 0] == D[0, 0]
    with pytest.raises(ValueError):
        x["displacement"][0, 0] = 1.0
    z = x.zeros_like()
    assert z.layout() == x.layout() and z.norm() == 0.0
    r = x.replace(pressure=np.zeros(4))
    assert r["pressure"].sum() == 0.0 and x["pressure"][0] == P[0]


def test_pickle_round_trip_keeps_values_and_immutability():
    x = pickle.loads(pickle.dumps(make()))
    assert x == make()
    with pytest.raises(ValueError):
        x["pressure"][0] = 0.0


@pytest.mark.parametrize("other,match", [
    (Interface({"pressure": P, "displacement": D}), "blocks"),            # same names, other order
    (Interface({"displacement": D, "traction": P}), "traction"),           # another name
    (Interface({"displacement": D[:3], "pressure": P}), r"\(3, 3\)"),      # another size
])
def test_block_name_or_size_mismatch_is_an_input_error(other, match):
    with pytest.raises(InputError, match=match) as info:
        make() + other
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("vector", [np.zeros(15), np.zeros((16, 1)), np.zeros(17)])
def test_unflatten_of_the_wrong_size_is_an_input_error(vector):
    with pytest.raises(InputError, match="length 16"):
        make().unflatten(vector)


@pytest.mark.parametrize("blocks", [{}, {"": [1.0]}, {"x": "abc"}, [("x", [1.0])]])
def test_bad_blocks_are_input_errors(blocks):
    with pytest.raises(InputError):
        Interface(blocks)


def test_unknown_block_is_an_input_error_naming_the_blocks():
    with pytest.raises(InputError, match="'traction'.*displacement"):
        make()["traction"]
