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
    """0.5 + 0.1 cos: mean 0.5, extrema 0.6 and 0.4 (both on samples), PIV = 0.2 / 0.5 = 0.4 (Eq. 8.8),
    whether the last sample closes the period or not."""
    f = lambda t: 0.5 + 0.1 * np.cos(2 * np.pi * t / T)
    t_open, y_open = periodic_samples(20, f)
    t_closed = np.append(t_open, T)
    y_closed = np.append(y_open, f(T))
    for t, y in ((t_open, y_open), (t_closed, y_closed)):
        assert ix.time_average(t, y, T) == pytest.approx(0.5, abs=1e-14)
        assert ix.piv(t, y, T) == pytest.approx(0.4, rel=1e-4)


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
    """65 cm/s, 1.6 mm, h = 0.69 gives about 54 ml/min (Haugen: 54.2 ml/min, Sec. 8.2.2).

    By hand: A = pi 0.16^2 / 4 = 0.0201062 cm^2; 0.69 x 65 cm/s x 0.0201062 cm^2 = 0.901763 ml/s
    = 54.106 ml/min. Haugen's 54.2 ml/min within the rounding of its inputs (65 cm/s to +/- 0.5:
    +/- 0.42 ml/min)."""
    q = ix.volumetric_flow(0.65, 1.6e-3, 0.69)
    assert q * 6e7 == pytest.approx(54.106, abs=5e-4)
    assert q * 6e7 == pytest.approx(54.2, abs=0.42)


def _profile_mean(shape, n=20001):
    """Cross-sectional mean of u(r) / u_max over a unit disc, 2 int_0^1 u r dr, by the trapezoid rule."""
    r = np.linspace(0.0, 1.0, n)
    return 2.0 * np.trapezoid(shape(r) * r, r)


@pytest.mark.parametrize("shape, h", [(lambda r: 1.0 - r ** 2, 0.5), (lambda r: 1.0 - r ** 9, 9.0 / 11.0),
                                      (np.ones_like, 1.0)], ids=["parabolic", "power-9", "flat"])
def test_velocity_coefficient_of_known_profiles(shape, h):
    """Eq. 8.4 on profiles integrated here: u = Vmax (1 - r^gamma) has Vmean / Vmax = gamma / (gamma + 2)
    (Eq. 9.4): 0.5 for Poiseuille; 1 for a flat (plug) profile."""
    vmax = 0.65
    vmean = vmax * _profile_mean(shape)
    assert ix.velocity_coefficient(vmean, vmax) == pytest.approx(h, abs=1e-6)
    assert ix.velocity_coefficient(np.array([vmean, 2 * vmean]), np.array([vmax, 2 * vmax])) == \
        pytest.approx([h, h], abs=1e-6)


def test_averaged_velocity_coefficient_of_a_pulsating_vessel():
    """Eq. 8.5 in closed form: h(t) = h0, Vmax = V0 (1 + a sin wt), A = A0 (1 + b sin wt) give
    Q_bar = h0 V0 A0 (1 + a b / 2), hence h_bar = Q_bar / (Vmax_bar A_bar) = h0 (1 + a b / 2), not h0."""
    h0, v0, a0, a, b = 0.69, 0.6, 2.0e-6, 0.25, 0.06
    w = 2 * np.pi / T
    t, vmax = periodic_samples(64, lambda t: v0 * (1 + a * np.sin(w * t)))
    area = a0 * (1 + b * np.sin(w * t))
    q = h0 * vmax * area
    qb, vb, ab = (ix.time_average(t, y, T) for y in (q, vmax, area))
    assert (qb, vb, ab) == pytest.approx((h0 * v0 * a0 * (1 + a * b / 2), v0, a0), rel=1e-12)
    assert ix.averaged_velocity_coefficient(qb, vb, ab) == pytest.approx(h0 * (1 + a * b / 2), rel=1e-12)
    with pytest.raises(InputError):
        ix.averaged_velocity_coefficient(qb, 0.0, ab)


def test_area_and_diameter_closed_forms():
    """A = pi D^2 / 4: D = 1.6 mm -> 2.0106193e-6 m^2; D = 2 sqrt(A / pi): A = pi m^2 -> 2 m."""
    assert ix.area_from_diameter(1.6e-3) == pytest.approx(2.0106193e-6, rel=1e-7)
    assert ix.diameter_from_area(np.pi) == pytest.approx(2.0, rel=1e-15)
    assert ix.diameter_from_area(np.array([np.pi / 4, 4 * np.pi])) == pytest.approx([1.0, 4.0], rel=1e-15)


def test_flow_sd_is_the_relative_error_sum_of_eq_8_7():
    """Q = h Vmax pi D^2 / 4: relative errors add in quadrature, that of D twice,
    sd_Q / Q = sqrt((sd_h / h)^2 + (sd_V / V)^2 + (2 sd_D / D)^2). Haugen's DV example by hand:
    Q = 0.901763 ml/s; parts 0.02/0.69 = 2.899 %, 0.03/0.65 = 4.615 %, 2 x 0.1/1.6 = 12.5 %."""
    h, v, d = 0.69, 0.65, 1.6e-3
    q = 0.901763e-6  # m^3/s, test_volumetric_flow_haugen_dv_example
    u = ix.flow_sd(h, v, np.pi * d * d / 4, d, h_sd=0.02, vmax_sd=0.03, diameter_sd=1e-4)
    assert u.from_h == pytest.approx(q * 0.02 / 0.69, rel=1e-6)
    assert u.from_vmax == pytest.approx(q * 0.03 / 0.65, rel=1e-6)
    assert u.from_diameter == pytest.approx(q * 0.125, rel=1e-6)
    assert u.sd == pytest.approx(q * np.sqrt((0.02 / 0.69) ** 2 + (0.03 / 0.65) ** 2 + 0.125 ** 2), rel=1e-6)
    assert u.sd * 6e7 == pytest.approx(7.378, abs=0.001)  # ml/min: 0.901763 x 0.136365 x 60
    # a diameter error is systematic: with a pulsating D (A_bar != pi D_mean^2 / 4) dQ/dD = h V pi D_mean / 2
    assert ix.flow_sd(h, v, 2.1e-6, d, diameter_sd=1e-4).from_diameter == pytest.approx(h * v * np.pi * d / 2 * 1e-4)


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
