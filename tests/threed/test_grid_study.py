"""The grid-convergence index (venosus.threed.grid_study) on closed forms: f(h) = f0 + C h^p sampled on
three grids with unequal ratios gives back p and f0 exactly, and the index of the fine grid is the
Roache formula worked out by hand."""

import math

import pytest

from venosus.errors import InputError
from venosus.threed.grid_study import gci


@pytest.mark.parametrize("p, r21, r32", [(2.0, 4 / 3, 3 / 2), (1.0, 2.0, 2.0), (1.6, 1.25, 1.8)])
def test_a_power_law_gives_its_order_and_limit(p, r21, r32):
    f0, C, h1 = 0.70, -0.4, 0.25
    h2, h3 = h1 * r21, h1 * r21 * r32
    f = [f0 + C * h ** p for h in (h1, h2, h3)]
    g = gci(*f, r21, r32)
    assert g.p == pytest.approx(p, rel=1e-8) and g.f_extrapolated == pytest.approx(f0, abs=1e-10)
    assert g.monotonic
    # the fine-grid index by hand: 1.25 |(f1 - f2) / f1| / (r21^p - 1)
    assert g.gci_fine == pytest.approx(1.25 * abs((f[0] - f[1]) / f[0]) / (r21 ** p - 1), rel=1e-8)


def test_oscillating_and_equal_values():
    g = gci(0.70, 0.68, 0.71, 1.5, 1.5)
    assert not g.monotonic and g.kind == "oscillatory" and math.isfinite(g.p)
    with pytest.raises(InputError, match="same value"):
        gci(0.7, 0.7, 0.6, 1.5, 1.5)
    with pytest.raises(InputError, match="exceed 1"):
        gci(0.7, 0.6, 0.5, 1.0, 1.5)


def test_a_diverging_triple_is_flagged_even_with_a_finite_order():
    # h_IUV of the stored grids 3 / 2 / 1 (fine ... coarse): the fine pair differs ten times more than
    # the coarse pair, R = e21 / e32 = (0.5039 - 0.5273) / (0.5016 - 0.5039) = 10.2 > 1
    g = gci(0.5273, 0.5039, 0.5016, 1.26, 1.31)
    assert g.ratio == pytest.approx((0.5039 - 0.5273) / (0.5016 - 0.5039), rel=1e-12)
    assert g.kind == "divergent" and not g.monotonic
    # and a converging triple of the same values in the other order is monotonic, R = 0.098
    g = gci(0.5016, 0.5039, 0.5273, 1.26, 1.31)
    assert g.kind == "monotonic" and g.ratio == pytest.approx(0.0023 / 0.0234, rel=1e-9)
