"""Clinical indices of chapter 8 against closed-form cases."""

from __future__ import annotations

import numpy as np
import pytest

from venosus.errors import InputError
from venosus.clinical import indices as ix

T = 0.43  # cardiac period, Fig. 8.7


def periodic_samples(n, f):
    t = T * np.arange(n) / n  # one cycle, endpoint excluded
    return t, f(t)


def test_time_average_of_sinusoid_is_exact_with_period():
    t, y = periodic_samples(17, lambda t: 0.6 + 0.2 * np.sin(2 * np.pi * t / T + 0.3))
    assert ix.time_average(t, y, period=T) == pytest.approx(0.6, abs=1e-14)


def test_time_average_of_record_converges_without_period():
    """Non-periodic record [0, T] (endpoint included): not-a-knot spline quadrature, error -> 0 fast."""
    f = lambda t: 0.6 + 0.2 * np.sin(2 * np.pi * t / T + 0.3)
    errs = [abs(ix.time_average(np.linspace(0, T, n + 1), f(np.linspace(0, T, n + 1))) - 0.6) for n in (16, 32)]
    assert errs[1] < 1e-5 and errs[1] < errs[0] / 8


def test_closed_cycle_and_open_cycle_agree():
    f = lambda t: 0.5 + 0.1 * np.cos(2 * np.pi * t / T)
    t_open, y_open = periodic_samples(20, f)
    t_closed = np.append(t_open, T)
    y_closed = np.append(y_open, f(T))
    assert ix.time_average(t_closed, y_closed, T) == pytest.approx(ix.time_average(t_open, y_open, T), abs=1e-15)
    assert ix.piv(t_closed, y_closed, T) == pytest.approx(ix.piv(t_open, y_open, T), rel=1e-12)


def test_spline_extremum_of_sampled_cosine():
    """cos with its peak between samples: the spline finds peak time and value, raw samples do not."""
    phi = 0.37
    t, y = periodic_samples(16, lambda t: np.cos(2 * np.pi * t / T - phi))
    e = ix.spline_extrema(t, y, period=T)
    assert e.y_max == pytest.approx(1.0, abs=2e-4)
    assert e.y_min == pytest.approx(-1.0, abs=2e-4)
    assert e.t_max == pytest.approx(phi * T / (2 * np.pi), abs=1e-4 * T)
    assert e.t_min == pytest.approx((phi + np.pi) * T / (2 * np.pi), abs=1e-4 * T)
    assert 1.0 - y.max() > 10 * (1.0 - e.y_max)  # much better than the sample maximum


def test_spline_extrema_of_record_include_endpoints():
    t = np.linspace(0.0, 1.0, 11)
    e = ix.spline_extrema(t, 2.0 * t + 1.0)  # monotone: extrema at the ends
    assert (e.t_min, e.y_min, e.t_max, e.y_max) == pytest.approx((0.0, 1.0, 1.0, 3.0))


def test_piv_of_sinusoidal_vmax():
    """Vmax = V0 + Va sin: PIV = 2 Va / V0 (Eq. 8.8)."""
    v0, va = 0.65, 0.17
    t, v = periodic_samples(40, lambda t: v0 + va * np.sin(2 * np.pi * t / T + 1.1))
    assert ix.piv(t, v, period=T) == pytest.approx(2 * va / v0, rel=1e-5)


def test_dpi_of_sinusoidal_diameter():
    """D = D0 (1 + eps sin): DPI = (1 + eps)/(1 - eps) - 1 (Eq. 8.9)."""
    d0, eps = 1.6e-3, 0.035
    t, d = periodic_samples(40, lambda t: d0 * (1 + eps * np.sin(2 * np.pi * t / T + 0.4)))
    assert ix.dpi(t, d, period=T) == pytest.approx((1 + eps) / (1 - eps) - 1, rel=1e-5)


def test_volumetric_flow_haugen_dv_example():
    """65 cm/s, 1.6 mm, h = 0.69 gives about 54 ml/min (Haugen: 54.2 ml/min, Sec. 8.2.2)."""
    q = ix.volumetric_flow(0.65, 1.6e-3, 0.69)
    assert q * 6e7 == pytest.approx(0.69 * 65 * np.pi * 0.16 ** 2 / 4 * 60, rel=1e-12)
    assert 53.5 < q * 6e7 < 54.7


def test_velocity_coefficients_and_eq_8_7_consistency():
    """Eq. 8.5 makes Eq. 8.7 exact: Q_bar = h_bar Vmax_bar A_bar for pulsatile h(t), Vmax(t), A(t)."""
    t, vmax = periodic_samples(64, lambda t: 0.6 + 0.15 * np.sin(2 * np.pi * t / T))
    h_t = 0.69 + 0.02 * np.cos(2 * np.pi * t / T)
    d = 1.6e-3 * (1 + 0.03 * np.sin(2 * np.pi * t / T + 0.5))
    area = ix.area_from_diameter(d)
    q = h_t * vmax * area
    assert ix.velocity_coefficient(h_t * vmax, vmax) == pytest.approx(h_t)
    qb, vb, ab = (ix.time_average(t, y, T) for y in (q, vmax, area))
    hb = ix.averaged_velocity_coefficient(qb, vb, ab)
    assert ix.volumetric_flow(vb, ix.diameter_from_area(ab), hb) == pytest.approx(qb, rel=1e-12)
    assert ix.diameter_from_area(ix.area_from_diameter(1.6e-3)) == pytest.approx(1.6e-3)


def test_flow_sd_matches_numerical_derivatives():
    h, v, d = 0.69, 0.65, 1.6e-3
    a = ix.area_from_diameter(d)
    u = ix.flow_sd(h, v, a, d, h_sd=0.02, vmax_sd=0.03, diameter_sd=1e-4)
    eps = 1e-7
    dq_dh = (ix.volumetric_flow(v, d, h + eps) - ix.volumetric_flow(v, d, h - eps)) / (2 * eps)
    dq_dv = (ix.volumetric_flow(v + eps, d, h) - ix.volumetric_flow(v - eps, d, h)) / (2 * eps)
    dq_dd = (ix.volumetric_flow(v, d + 1e-9, h) - ix.volumetric_flow(v, d - 1e-9, h)) / 2e-9
    assert u.from_h == pytest.approx(abs(dq_dh) * 0.02, rel=1e-6)
    assert u.from_vmax == pytest.approx(abs(dq_dv) * 0.03, rel=1e-6)
    assert u.from_diameter == pytest.approx(abs(dq_dd) * 1e-4, rel=1e-6)
    assert u.sd == pytest.approx(np.sqrt(u.from_h ** 2 + u.from_vmax ** 2 + u.from_diameter ** 2))


@pytest.mark.parametrize("t,y,period,match", [
    ([0, 0.1, 0.1, 0.2, 0.3], [1, 2, 3, 4, 5], None, "strictly increasing"),
    ([0, 0.1, 0.2], [1, 2, 3], None, "at least 4"),
    ([0, 0.1, 0.2, 0.3], [1, 2, 3], None, "3 values"),
    ([0, 0.1, 0.2, 0.3, 0.5], [1, 2, 3, 4, 1], 0.43, "longer than the period"),
    ([0, 0.1, 0.2, 0.3, 0.43], [1, 2, 3, 4, 5], 0.43, "closes the period"),
    ([0, 0.1, 0.2, float("nan")], [1, 2, 3, 4], None, "finite"),
])
def test_bad_histories_raise(t, y, period, match):
    with pytest.raises(InputError, match=match):
        ix.time_average(t, y, period)


def test_undefined_indices_raise():
    t = np.linspace(0, T, 10, endpoint=False)
    with pytest.raises(InputError, match="PIV"):
        ix.piv(t, np.sin(2 * np.pi * t / T), T)  # zero mean velocity
    with pytest.raises(InputError):
        ix.volumetric_flow(0.65, -1.6e-3, 0.69)
    with pytest.raises(InputError):
        ix.flow_sd(0.69, 0.65, 2e-6, 1.6e-3, h_sd=-0.1)
