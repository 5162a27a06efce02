"""The pulse's arrival times and speed (venosus.coupling.pulse) on pressure histories whose arrivals are
known in closed form: a linear ramp's half-maximum crossing, and a parabola's vertex between samples."""

import numpy as np
import pytest

from venosus.coupling.pulse import front_speed, front_time, peak_speed, peak_time


def test_front_time_is_the_half_maximum_crossing_of_a_ramp():
    t = np.linspace(0.0, 10e-3, 101)
    # a ramp from t = 2 ms at 1e5 Pa/s capped at 300 Pa: half of the maximum (150 Pa) at t = 3.5 ms
    p = np.clip((t - 2e-3) * 1e5, 0.0, 300.0)
    assert front_time(t, p) == pytest.approx(3.5e-3, rel=1e-12)
    q = np.clip((t - 6e-3) * 1e5, 0.0, 300.0)  # the same front 4 ms later, 20 mm further: 5 m/s
    s = front_speed(t, p, q, 0.02)
    assert s["c"] == pytest.approx(5.0, rel=1e-9) and s["t2"] == pytest.approx(7.5e-3, rel=1e-12)
    assert front_time(t, np.zeros_like(t)) is None  # no pulse
    assert front_speed(t, q, p, 0.02)["c"] is None  # the second probe's front before the first's


def test_peak_time_is_the_vertex_of_a_sampled_parabola():
    """p = 100 - 1e8 (t - t0)^2 (Pa), clipped at zero, sampled every 0.1 ms with t0 = 2.537 ms between
    samples: the parabola through the three samples at the top is p itself, so its vertex is t0 exactly."""
    t = np.arange(0.0, 5e-3, 1e-4)

    def pulse(t0):
        return np.clip(100.0 - 1e8 * (t - t0) ** 2, 0.0, None)

    assert peak_time(t, pulse(2.537e-3), floor=1.0) == pytest.approx(2.537e-3, rel=1e-12)
    s = peak_speed(t, pulse(1.237e-3), pulse(3.237e-3), 0.01, dt=1e-4, floor=1.0)  # 10 mm in 2 ms
    assert s["c"] == pytest.approx(5.0, rel=1e-9)


def test_a_peak_that_has_not_passed_or_is_round_off_is_not_an_arrival():
    t = np.arange(0.0, 5e-3, 1e-4)
    rising = 1e4 * t  # the largest sample is the last: the peak is still to come
    assert peak_time(t, rising, floor=1.0) is None
    bump = np.clip(100.0 - 1e8 * (t - 2.5e-3) ** 2, 0.0, None)
    assert peak_time(t, 1e-9 * bump, floor=1.0) is None  # below the floor: round-off ahead of the pulse
    held = np.where(t < 2.5e-3, bump, 100.0)  # rises to 100 Pa and stays: never falls below half of it
    assert peak_time(t, held, floor=1.0) is None
    assert peak_speed(t, bump, bump, 0.01, dt=1e-4, floor=1.0)["c"] is None  # no time between the peaks
