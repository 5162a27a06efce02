"""Thesis Sec. 9.3, Table 9.1: wave speed, incident wave, arrival time, reflection and transmission."""

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from tests.oned.helpers import RHO, V1, V23, bifurcation, build
from venosus.oned.analysis import characteristic_impedance, junction_reflection
from venosus.oned.wall_laws import Laplace

C0, U0, L = 1.2, 5e-3, 0.2
P_INCIDENT = RHO * C0 * U0  # 6.0 Pa


def peak(t, y, t_lo, t_hi, sign=1.0):
    """Extremum of a sampled wave in a window, refined by a cubic spline."""
    m = (t >= t_lo) & (t <= t_hi)
    s = CubicSpline(t[m], sign * y[m])
    tt = np.linspace(t[m][0], t[m][-1], 20001)
    k = np.argmax(s(tt))
    return tt[k], sign * s(tt[k])


def test_wave_speed_is_1_2_m_per_s():
    for v in (V1, V23):
        A0 = np.array([v["area"]])
        law = Laplace(beta=v["wall"]["laplace"]["beta"])
        assert law.wave_speed(A0, A0, RHO)[0] == pytest.approx(C0, rel=2e-3)


def test_linear_coefficients_of_the_junction():
    zc = [characteristic_impedance(np.array([v["area"]]), Laplace(beta=v["wall"]["laplace"]["beta"])
                                   .dp_dA(np.array([v["area"]]), v["area"]), RHO)[0]
          for v in (V1, V23, V23)]
    g1, t1 = junction_reflection(zc, 0)
    g2, t2 = junction_reflection(zc, 1)
    assert (g1, t1) == pytest.approx((0.5, 1.5), abs=0.01)
    assert (g2, t2) == pytest.approx((-0.75, 0.25), abs=0.01)


def test_incident_wave_and_arrival(bifurcation_run):
    r = bifurcation_run
    t1, p1 = peak(r.t, r.probes["S1"]["p"], 0.08, 0.2)
    assert t1 == pytest.approx(0.05 + (L / 2) / C0, abs=1.5e-3)  # 0.133 s (NOTES.md item 1)
    assert p1 == pytest.approx(P_INCIDENT, rel=0.01)


def test_reflected_and_transmitted_peaks(bifurcation_run):
    """Fig. 9.7: amplitudes relative to the incident wave at S1 within 2 %."""
    r = bifurcation_run
    _, p1 = peak(r.t, r.probes["S1"]["p"], 0.08, 0.2)
    t3 = 0.05 + 1.5 * L / C0
    t5 = 0.05 + 2.5 * L / C0
    t7 = 0.05 + 3.5 * L / C0
    w = 0.04
    cases = [
        ("S1", t3, +1, 0.5),            # reflected at the junction, Gamma = 0.5
        ("S2", t3, +1, 1.5),            # transmitted, T = 1.5
        ("S3", t3, +1, 1.5),
        ("S3", t5, +1, 1.5),            # back from the closed end, Gamma = 1
        ("S3", t7, -1, -0.75 * 1.5),    # re-reflected at the junction from vessel 3, Gamma = -0.75
        ("S2", t7, +1, 0.25 * 1.5),     # transmitted into vessel 2, T = 0.25
        ("S1", t7, +1, 0.25 * 1.5),     # transmitted into vessel 1
    ]
    for probe, tc, sign, ratio in cases:
        tp, pp = peak(r.t, r.probes[probe]["p"], tc - w, tc + w, sign)
        assert tp == pytest.approx(tc, abs=0.01), (probe, tc)
        assert pp / p1 == pytest.approx(ratio, rel=0.02), (probe, tc, pp / p1)


def test_grid_convergence_of_the_incident_wave():
    """Fig. 9.9: N = 51..801 at CFL 0.95; the peak converges to 6.0 Pa with a measured order."""
    ns = [51, 101, 201, 401, 801]
    peaks, times = [], []
    for n in ns:
        doc = bifurcation(n)
        r = build(doc, output_interval=2e-4).run(t_end=0.25)
        tp, pp = peak(r.t, r.probes["S1"]["p"], 0.08, 0.25)
        peaks.append(pp)
        times.append(tp)
    peaks = np.array(peaks)
    diffs = np.abs(np.diff(peaks))
    orders = np.log2(diffs[:-1] / diffs[1:])
    print("N", ns, "peak", peaks, "t", times, "orders", orders)
    assert np.all(np.diff(peaks) > 0)  # amplitude rises with resolution (Fig. 9.9)
    assert np.allclose(times, 0.05 + (L / 2) / C0, atol=1e-3)
    assert orders[-1] > 1.5            # MacCormack is second order
    # Richardson extrapolation of the two finest grids
    p_inf = peaks[-1] + (peaks[-1] - peaks[-2]) / (2 ** orders[-1] - 1)
    assert p_inf == pytest.approx(P_INCIDENT, rel=5e-3)
    assert abs(peaks[-1] - P_INCIDENT) < abs(peaks[0] - P_INCIDENT)


def test_wave_separation_at_s1(bifurcation_run):
    """Eqs. 9.27-9.30 at S1: forward part = incident pulse, backward part = the reflection (0.5)."""
    from venosus.oned.analysis import separate_waves

    r = bifurcation_run
    d = r.probes["S1"]
    beta, A0 = V1["wall"]["laplace"]["beta"], V1["area"]
    dpdA = Laplace(beta=beta).dp_dA(d["A"], A0)
    w = separate_waves(d["p"], d["q"], d["A"], dpdA, RHO)
    assert np.allclose(w.p_forward + w.p_backward, d["p"] - d["p"][0], atol=1e-9)
    assert np.allclose(w.q_forward + w.q_backward, d["q"] - d["q"][0], atol=1e-15)
    early = r.t < 0.22                       # only the incident wave has passed S1
    late = (r.t > 0.22) & (r.t < 0.4)        # only the reflected wave passes S1
    inc = w.p_forward[early].max()
    assert inc == pytest.approx(P_INCIDENT, rel=0.01)
    assert np.abs(w.p_backward[early]).max() < 0.01 * inc
    assert w.p_backward[late].max() - w.p_backward[early][-1] == pytest.approx(0.5 * inc, rel=0.02)
    assert np.abs(w.p_forward[late] - w.p_forward[early][-1]).max() < 0.01 * inc
