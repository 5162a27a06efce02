"""venosus.clinical.sites: closed forms, and one trace through the 1D and the 3D reductions."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from venosus.clinical.sites import sample_volume, site_indices, velocity_indices

T = 0.43
N_CYCLE = 86  # 5 ms steps


def _cycle(n=N_CYCLE):
    """Samples (0, T] of one cycle, open at its start as a model's last cycle is."""
    return np.arange(1, n + 1) * T / n


def test_sinusoid_mean_extrema_and_piv_are_the_closed_forms():
    t = _cycle()
    v0, a = 0.45, 0.3
    v = velocity_indices(t, v0 * (1 + a * np.cos(2 * np.pi * t / T + 0.4)), T)
    # mean V0, extrema V0 (1 +- a), PIV = 2a (Eq. 8.8); the periodic spline of 86 samples is exact to ~1e-6
    assert v.Vmax == pytest.approx(v0, rel=1e-9)
    assert v.Vmax_peak == pytest.approx(v0 * (1 + a), rel=1e-5)
    assert v.Vmax_nadir == pytest.approx(v0 * (1 - a), rel=1e-5)
    assert v.PIV == pytest.approx(2 * a, rel=1e-5)
    # the peak of cos(2 pi t/T + 0.4) lies at t = T (1 - 0.4 / (2 pi))
    assert v.t_peak == pytest.approx(T * (1 - 0.4 / (2 * np.pi)), abs=1e-4)


def test_h_of_parabolic_and_flat_profiles_and_dpi():
    t = _cycle()
    R = 0.8e-3 * (1 + 0.05 * np.sin(2 * np.pi * t / T))
    A = np.pi * R**2
    vmax = 0.5 * np.ones_like(t)
    # Poiseuille: Vmean = Vmax / 2, so Q = A Vmax / 2 and h = Q_bar/(Vmax_bar A_bar) = 1/2 exactly
    s = site_indices(t, 0.5 * A * vmax, A, vmax, T)
    assert s.h == pytest.approx(0.5, rel=1e-12)
    # DPI = max D / min D - 1 = 1.05 / 0.95 - 1 (Eq. 8.9)
    assert s.DPI == pytest.approx(1.05 / 0.95 - 1, rel=1e-5)
    flat = site_indices(t, A * vmax, A, vmax, T)
    assert flat.h == pytest.approx(1.0, rel=1e-12) and flat.Vmean == pytest.approx(0.5, rel=1e-12)
    # reversed mean velocity: PIV undefined, NaN rather than a sign-flipped number
    assert np.isnan(velocity_indices(t, -vmax, T).PIV)


def test_sample_volume_is_the_mean_of_its_sections():
    t = _cycle()
    A = np.full_like(t, 2e-6)
    secs = [site_indices(t, A * v, A, v / h, T) for v, h in
            ((0.3 + 0.1 * np.cos(2 * np.pi * t / T), 0.7), (0.4 + 0.1 * np.cos(2 * np.pi * t / T), 0.6))]
    sv = sample_volume(secs)
    assert sv.h == pytest.approx((0.7 + 0.6) / 2, rel=1e-9)
    assert sv.PIV == pytest.approx((0.2 / 0.3 + 0.2 / 0.4) / 2, rel=1e-5)  # PIV of v/h is that of v


def _traces():
    """Synthetic site histories over two cycles (t = k dt, k = 0..172): Q, A and the h of each site."""
    t = np.arange(0, 2 * N_CYCLE + 1) * T / N_CYCLE
    ph = 2 * np.pi * t / T
    sites = {
        "DVin_0": (40e-6 / 60 * (1 + 0.3 * np.cos(ph)), 2.0e-6 * (1 + 0.01 * np.sin(ph)), 0.70),
        "DVin_1": (40e-6 / 60 * (1 + 0.3 * np.cos(ph)), 2.2e-6 * (1 + 0.01 * np.sin(ph)), 0.68),
        "DVin_2": (40e-6 / 60 * (1 + 0.3 * np.cos(ph)), 2.6e-6 * (1 + 0.01 * np.sin(ph)), 0.66),
        "DVout": (40e-6 / 60 * (1 + 0.25 * np.cos(ph - 0.3)), 5.3e-6 * np.ones_like(t), 0.34),
        "IUV": (96.7e-6 / 60 * (1 + 0.05 * np.cos(ph)), 29e-6 * np.ones_like(t), 0.51),
        "LPV": (56.7e-6 / 60 * (1 - 0.1 * np.cos(ph)), 9.6e-6 * np.ones_like(t), 0.63),
    }
    return t, sites


def test_the_1d_outputs_and_the_3d_summary_reduce_one_trace_alike():
    """The same site histories through venosus.fetal.outputs and venosus.threed.report: same indices."""
    from venosus.fetal.case import FetalCase
    from venosus.fetal.outputs import clinical_outputs
    from venosus.threed import report

    t, sites = _traces()
    h = {"DVin": 0.68, "DVout": 0.34, "IUV": 0.51, "LPV": 0.63}
    # 1D: Vmax = Vmean / h per instant (Eq. 8.4), so give each 3D section the h of its 1D site
    sites = {k: (q, a, h["DVin" if k.startswith("DVin") else k]) for k, (q, a, _) in sites.items()}
    one_d = {"DVin1": "DVin_0", "DVin2": "DVin_1", "DVin3": "DVin_2", "DVout": "DVout", "IUV": "IUV", "LPV": "LPV"}
    probes = {p: {"q": sites[s][0], "A": sites[s][1], "p": np.full_like(t, 600.0)} for p, s in one_d.items()}
    probes["IUV_in"] = {"q": sites["IUV"][0], "A": sites["IUV"][1], "p": np.full_like(t, 800.0)}
    case = FetalCase(h_DVin=h["DVin"], h_DVout=h["DVout"], h_IUV=h["IUV"], h_LPV=h["LPV"])
    o1 = clinical_outputs(SimpleNamespace(t=t, probes=probes), case)

    hist = {"t_s": list(t), "iterations": [3] * t.size}
    for name, (q, a, hh) in sites.items():
        hist[f"{name}_Q"], hist[f"{name}_A"], hist[f"{name}_Vmax"] = q, a, q / a / hh
    hist["Q_DV_ml_min"] = sites["DVout"][0] * 6e7
    hist["Q_IUV_ml_min"] = -sites["IUV"][0] * 6e7
    hist["Q_LPV_ml_min"] = sites["LPV"][0] * 6e7
    for k in ("IUV", "DV", "LPV"):
        hist[f"P_{k}_mmHg"] = np.full_like(t, 4.0)
    geom = SimpleNamespace(D_LPV=3.5, D_DVin=1.6, D_DVout=2.6, D_IUV=6.1)
    last_start = N_CYCLE + 1  # the 3D run's last cycle starts after sample N_CYCLE: [T, 2T], as the 1D one
    o3 = report.summary(2, geom, hist, last_start, T)

    for key in ("h_DVin", "PIV_DVin", "Vmax_DVin_cm_s", "Vmean_DVin_cm_s", "h_DVout", "PIV_DVout",
                "Vmax_DVout_cm_s", "Vmean_DVout_cm_s", "h_IUV", "h_LPV"):
        assert o1[key] == pytest.approx(o3[key], rel=1e-12), key
    # and both are the closed forms up to the 1 % area pulsation (Vmax = Q/(A h)): PIV of (1 + 0.3 cos)
    # is 0.6, h_bar = h
    assert o1["PIV_DVin"] == pytest.approx(0.6, rel=2e-3)
    assert o1["h_DVin"] == pytest.approx(0.68, rel=2e-4)
    # the 3D split is the face flows' ratio; with these traces it is Q_DVout / Q_IUV (the cosines average
    # out exactly; the not-a-knot spline of 86 samples per cycle integrates them to ~1e-8)
    assert o3["Qsplit_DV_IUV"] == pytest.approx(40 / 96.7, rel=1e-7)
