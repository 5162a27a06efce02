"""Strain energies: stresses and tangents against finite differences, fiber distribution decisions."""

import math

import numpy as np
import pytest

from venosus.wall.fibers import dispersion_weights, family_angles
from venosus.wall.materials import FiberDispersion, IsoExp, NeoHooke, hgo

MODELS = [
    NeoHooke(c1=2.0),
    IsoExp(a1=2.0, a2=1.0, a3=3.0),
    FiberDispersion(c1=1.0, k1=3.0, k2=2.0, alpha=0.3),
    hgo(1.0, 2.0, 3.0, 0.5),
    NeoHooke(c1=2.0, kappa=30.0),
    IsoExp(a1=2.0, a2=1.0, a3=3.0, kappa=50.0),
    FiberDispersion(c1=1.0, k1=3.0, k2=2.0, alpha=0.3, kappa=40.0),
]


def _C(seed):
    F = np.eye(3) + 0.2 * np.random.default_rng(seed).standard_normal((3, 3))
    return F.T @ F


def _sym(i, j, h):
    E = np.zeros((3, 3))
    E[i, j] += h / 2
    E[j, i] += h / 2
    return E


@pytest.mark.parametrize("m", MODELS, ids=lambda m: f"{type(m).__name__}-{m.kappa}")
def test_stress_is_derivative_of_energy(m):
    C = _C(1)
    h = 1e-6
    fd = np.array([[2 * (m.energy(C + _sym(i, j, h)) - m.energy(C - _sym(i, j, h))) / (2 * h)
                    for j in range(3)] for i in range(3)])
    S = m.stress(C)
    assert np.allclose(S, S.T, atol=1e-12)
    assert np.max(np.abs(S - fd)) < 1e-7 * np.max(np.abs(S))


@pytest.mark.parametrize("m", MODELS[1:], ids=lambda m: f"{type(m).__name__}-{m.kappa}")
def test_tangent_is_derivative_of_stress(m):
    C = _C(2)
    h = 1e-6
    T = m.tangent(C)
    for i in range(3):
        for j in range(3):
            fd = 2 * (m.stress(C + _sym(i, j, h)) - m.stress(C - _sym(i, j, h))) / (2 * h)
            assert np.max(np.abs(T[:, :, i, j] - fd)) < 1e-6 * np.max(np.abs(T))
    assert np.allclose(T, np.transpose(T, (2, 3, 0, 1)), atol=1e-8 * np.max(np.abs(T)))  # major symmetry


@pytest.mark.parametrize("m", MODELS, ids=lambda m: f"{type(m).__name__}-{m.kappa}")
def test_principal_path_matches_tensor_path(m):
    c = np.array([1.3, 0.8, 1.1])
    assert np.isclose(m.energy_principal(c), m.energy(np.diag(c)), rtol=1e-13)
    S = m.stress(np.diag(c))
    assert np.allclose(2 * m.dW_principal(c), np.diag(S), rtol=1e-12, atol=1e-12)
    d2 = m.d2W_principal(c)
    fd = np.stack([(m.dW_principal(c + 1e-6 * e) - m.dW_principal(c - 1e-6 * e)) / 2e-6 for e in np.eye(3)], -1)
    assert np.allclose(d2, fd, rtol=1e-6, atol=1e-6 * np.max(np.abs(d2)))


def test_eq_6_15_cauchy_stress_of_iso_exp():
    """sigma = [2 a1 + 4 a2 a3 (I1-3) exp(a3 (I1-3)^2)] b - q I for incompressible F (Eq. 6.15)."""
    m = IsoExp(a1=1320.5, a2=702.1, a3=5.55)
    lam = np.array([1 / (1.2 * 1.05), 1.2, 1.05])
    I1 = np.sum(lam ** 2)
    coef = 2 * 1320.5 + 4 * 702.1 * 5.55 * (I1 - 3) * np.exp(5.55 * (I1 - 3) ** 2)
    assert np.allclose(m.cauchy_principal(lam ** 2), coef * lam ** 2, rtol=1e-13)
    S = m.stress(np.diag(lam ** 2), q=100.0)  # Eq. 6.13 with the multiplier
    assert np.allclose(np.diag(S), coef / 2 * 2 - 100.0 / lam ** 2, rtol=1e-12)


def test_eq_8_12_naming_is_the_same_energy():
    a = IsoExp.from_ck(c1=500.0, k1=3000.0, k2=4.0)
    b = IsoExp(a1=500.0, a2=3000.0 / 8.0, a3=4.0)
    C = _C(3)
    assert a.energy(C) == pytest.approx(b.energy(C), rel=1e-14)


def test_hgo_is_two_family_dispersion():
    """HGO (weight 1 per family) equals two families of weight 1/2 with doubled k1."""
    from venosus.wall.materials import FiberFamilies

    C = _C(4)
    h = hgo(1.0, 2.0, 3.0, 0.4)
    g = FiberFamilies(c1=1.0, k1=4.0, k2=3.0, angles=(0.4, -0.4), weights=(0.5, 0.5))
    assert h.energy(C) == pytest.approx(g.energy(C), rel=1e-14)
    assert np.allclose(h.stress(C), g.stress(C), rtol=1e-13)
    # and the dispersion model concentrated (small beta) on +/- alpha, alpha on the 1-deg grid, is HGO
    f2 = FiberDispersion(c1=1.0, k1=4.0, k2=3.0, alpha=np.radians(23.0), beta=1e-5, N=180)
    h2 = hgo(1.0, 2.0, 3.0, np.radians(23.0))
    assert f2.energy(C) == pytest.approx(h2.energy(C), rel=1e-10)


def test_fiber_weights_decisions_notes_item_2():
    gamma = family_angles(180)
    assert np.allclose(np.rad2deg(gamma[[0, 89, 179]]), [-89, 0, 90])
    _, w = dispersion_weights(math.radians(20), math.radians(10))
    assert w.sum() == pytest.approx(1.0)
    deg = np.rad2deg(gamma)
    i30, im30 = int(np.argmin(np.abs(deg - 30))), int(np.argmin(np.abs(deg + 30)))
    assert abs(deg[i30] - 30) < 1e-9 and abs(deg[im30] + 30) < 1e-9
    assert w[i30] == pytest.approx(w[im30], rel=1e-12) and w[i30] > 1e-3  # mirrored: symmetric about theta and z axes
    assert w[np.abs(np.abs(deg) - 20) <= 20].sum() > 0.9  # concentrated around +/- alpha
    _, w_deg = dispersion_weights(math.radians(20), 10.0)  # beta = 10 taken literally
    assert w_deg.max() / w_deg.min() < math.exp(0.2 + 1e-12)  # nearly uniform: alpha has no effect
    _, w_single = dispersion_weights(math.radians(20), math.radians(10), mirrored=False)
    assert w_single[i30] > 100 * w_single[im30]
