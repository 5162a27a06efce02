"""Lumped ends of the bifurcation, IVC waveform and Fig. 8.8 instants (no DOLFINx needed)."""

import dataclasses

import numpy as np
import pytest

from tests.fetal.circuit_estimate import bramwell_hill
from venosus import lumped
from venosus.errors import InputError
from venosus.lumped import presets
from venosus.lumped import forcing
from venosus.threed import ends, report
from venosus.units import ML_PER_MIN, ML_PER_MMHG, MMHG, MMHG_S_PER_ML
from venosus.threed.coupling import LumpedEnd


def test_3d_ivc_forcing_is_the_1d_forcing_with_the_scenario_options(tmp_path):
    """Eq. 8.22 in 3D honours a waveform file and a raised A wave exactly as the 1D case does."""
    from venosus.fetal.case import FetalCase

    table = tmp_path / "pw.csv"
    table.write_text("t_over_T,PW\n0.0,0.0\n0.25,1.0\n0.5,0.5\n0.75,0.25\n")
    radii = {"IUV": 3.05e-3, "LPV": 1.75e-3, "DV": 1.3e-3}
    areas = {k: np.pi * r**2 for k, r in radii.items()}
    cfg = ends.EndsConfig(PA_IVC_mmHg=2.0, t_ramp=0.2, ivc_waveform=str(table), A_wave_extra_mmHg=1.5)
    e = ends.bifurcation_ends(cfg, radii, areas)
    one_d = FetalCase(PA_IVC_mmHg=2.0, ivc_waveform=str(table), A_wave_extra_mmHg=1.5).ivc_forcing()
    for t in (0.05, 0.1075, 0.3, 0.42):  # t_blend 0: the pulsation is on from the first step after the ramp
        assert e["DV"].forcing(0.2 + t) == pytest.approx(float(one_d(t)), rel=1e-12)
    # hand value: t/T = 0.125 lies halfway between the nodes 0 and 0.25 (PW 0 and 1, A-wave shape
    # a(0) and a(0.25)) -> P0 + PA/2 + extra (a(0) + a(0.25))/2
    from venosus.lumped.forcing import a_wave

    want = (1.4 + 2.0 * 0.5 + 1.5 * 0.5 * float(a_wave(0.0) + a_wave(0.25))) * MMHG
    assert e["DV"].forcing(0.2 + 0.125 * 0.43) == pytest.approx(want, rel=1e-9)
    # during the ramp: the cycle mean, ramped. The four equally spaced nodes of the table, linearly
    # interpolated and periodic: the mean is the nodes' mean, PW (0 + 1 + 0.5 + 0.25) / 4 = 0.4375,
    # and the A-wave term likewise the mean of a(s) at s = 0, 0.25, 0.5, 0.75
    a_mean = float(np.mean([a_wave(s) for s in (0.0, 0.25, 0.5, 0.75)]))
    mean = (1.4 + 2.0 * 0.4375 + 1.5 * a_mean) * MMHG
    assert e["DV"].forcing(0.1) == pytest.approx(0.5 * mean, rel=1e-12)  # ramp(t_ramp / 2) = 1/2
    assert e["DV"].forcing(0.2) == pytest.approx(mean, rel=1e-12)


@pytest.mark.parametrize("block, state", [
    (lumped.Windkessel3(R1=1e8, R2=5e8, C=3e-9, p_out=500.0), None),
    (presets.uv_compartment(2e8), lumped.UVCompartmentState(p=600.0, q=1e-6, zc=2e8, q0=1.6e-6)),
])
def test_coefficients_are_exactly_the_lumped_step(block, state):
    state = state or block.steady_state(1e-6)
    end = LumpedEnd(block, state, zc=lambda P, A: 1e8 + 1e5 * P)
    a, b = end.coefficients(0.01, 5e-3, P3=600.0, A=1e-5)
    for q_out in (-2e-6, 0.0, 1.3e-6):
        assert a + b * q_out == pytest.approx(end.pressure(q_out, 0.01, 5e-3, 600.0, 1e-5), rel=1e-12)
    assert b > 0  # more outflow, higher face pressure, for the inlet compartment too


def test_bifurcation_ends_presets_impedance_and_ramp():
    radii = {"IUV": 3.05e-3, "LPV": 1.75e-3, "DV": 1.3e-3}
    areas = {k: np.pi * r**2 for k, r in radii.items()}
    e = ends.bifurcation_ends(ends.EndsConfig(PA_IVC_mmHg=1.5, t_ramp=0.2), radii, areas)
    # Table 8.3 compliances are scaled down during the quasi-static ramp, restored by release()
    assert e["LPV"].block.C == pytest.approx(3.0 * ML_PER_MMHG * ends.RAMP_COMPLIANCE_FACTOR)
    ends.release(e)
    assert e["LPV"].block.C == pytest.approx(3.0 * ML_PER_MMHG)
    assert e["DV"].block.R2 == pytest.approx(0.04 * MMHG_S_PER_ML)
    # Zc = rho c(P) / A with the Table 8.2 tube model: positive and stiffening with pressure
    z = e["DV"].zc
    assert 0 < z(1 * MMHG, areas["DV"]) < z(6 * MMHG, areas["DV"])
    # c(P) against Bramwell-Hill by hand: sqrt(A / (rho dA/dp)), dA/dp by central differences of the
    # inflated Table 8.2 DV tube (c1 374.4 Pa, k1 1128.9 Pa, k2 6.2; D/H = 18 of the outlet, Sec. 8.2.2,
    # lambda_z = 1). 4 mmHg is a node of the 0.25 mmHg table: agreement to the O(dp^2) of the difference.
    for p_mmHg in (1.0, 4.0, 8.0):
        c_bh = bramwell_hill(374.4, 1128.9, 6.2, 9.0, 1.0, p_mmHg * MMHG, 1060.0)
        assert z.wave_speed(p_mmHg * MMHG) == pytest.approx(c_bh, rel=1e-4), p_mmHg
        assert z(p_mmHg * MMHG, areas["DV"]) == pytest.approx(1060.0 * c_bh / areas["DV"], rel=1e-4)
    # and between nodes the linear interpolation of a smooth c(P): second-order small (4.125 mmHg)
    c_mid = bramwell_hill(374.4, 1128.9, 6.2, 9.0, 1.0, 4.125 * MMHG, 1060.0)
    assert z.wave_speed(4.125 * MMHG) == pytest.approx(c_mid, rel=2e-3)
    # forcing: Q0 and the IVC pulsation after the ramp (Eq. 8.22, PA = 1.5 mmHg)
    assert e["IUV"].forcing(1.0) == pytest.approx(96.7 * ML_PER_MIN)
    ts = 0.2 + np.linspace(0, 0.43, 400, endpoint=False)
    p = np.array([e["DV"].forcing(t) for t in ts]) / MMHG
    # PW in [0, 1]: P0 = 1.4 mmHg is the minimum, PA = 1.5 mmHg the peak-to-peak amplitude
    assert p.min() == pytest.approx(1.4, abs=1e-2) and p.max() - p.min() == pytest.approx(1.5, abs=0.01)
    const = ends.bifurcation_ends(dataclasses.replace(ends.EndsConfig(), wave_speed_m_s=2.0), radii, areas)
    assert const["IUV"].zc(0.0, areas["IUV"]) == pytest.approx(1060 * 2.0 / areas["IUV"])


def test_instants_of_a_double_humped_trace():
    t = np.linspace(0, 0.43, 87)
    ph = t / 0.43
    v = 0.6 + 0.2 * np.exp(-((ph - 0.3) / 0.08) ** 2) + 0.12 * np.exp(-((ph - 0.62) / 0.08) ** 2) \
        - 0.3 * np.exp(-((ph - 0.9) / 0.05) ** 2)
    inst = report.instants(t, v)
    assert inst["t1"] / 0.43 == pytest.approx(0.9, abs=0.02)   # A nadir
    assert inst["t2"] / 0.43 == pytest.approx(0.3, abs=0.02)   # S peak
    assert inst["t4"] / 0.43 == pytest.approx(0.62, abs=0.02)  # D peak
    assert 0.3 < inst["t3"] / 0.43 < 0.62                      # ES nadir between


RADII = {"IUV": 3.05e-3, "LPV": 1.75e-3, "DV": 1.3e-3}
AREAS = {k: np.pi * r**2 for k, r in RADII.items()}


def builtin_pw_mean():
    """Cycle mean of the built-in PW by hand from its definition (lumped/forcing.py): PW = (w - w_min) /
    (w_max - w_min), w a sum of periodic Gaussians h exp(-d^2 / 2 wd^2), each of mean wd sqrt(2 pi) over
    the unit period (the tails past +-0.5 are below 1e-9 for wd <= 0.085); the extremes are those of the
    200 table phases, where the table is normalised."""
    feats = ((-0.40, 0.30, 0.085), (0.12, 0.50, 0.045), (-0.22, 0.66, 0.065), (0.70, 0.93, 0.055))
    s = np.arange(200) / 200
    w = sum(h * np.exp(-0.5 * (((s - s0 + 0.5) % 1.0 - 0.5) / wd) ** 2) for h, s0, wd in feats)
    w_mean = np.sqrt(2 * np.pi) * sum(h * wd for h, _, wd in feats)
    return (w_mean - w.min()) / (w.max() - w.min())


def test_ivc_forcing_ramps_to_the_cycle_mean_then_pulsates_in_cycle_phase():
    """Gamma_DV: ramp(t) * mean of P0W during the ramp, P0W(t - t_ramp) after it (Eq. 8.22, case 2)."""
    e = ends.bifurcation_ends(ends.EndsConfig(PA_IVC_mmHg=3.0, t_ramp=0.2, t_blend=0.0), RADII, AREAS)
    pw_mean = builtin_pw_mean()
    assert pw_mean == pytest.approx(0.3536, abs=1e-4)  # the built-in PW spends most of the cycle low
    mean = (1.4 + 3.0 * pw_mean) * MMHG  # P0_IVC 1.4 mmHg, PA 3 mmHg (Table 8.4 case 2)
    # the smooth ramp (1 - cos(pi t / t_ramp)) / 2 by hand
    for t, r in ((0.0, 0.0), (0.05, (1 - np.sqrt(0.5)) / 2), (0.1, 0.5), (0.15, (1 + np.sqrt(0.5)) / 2),
                 (0.2, 1.0)):
        assert e["DV"].forcing(t) == pytest.approx(r * mean, rel=1e-5, abs=1e-9), t
    assert ends.cycle_mean(ends.EndsConfig(PA_IVC_mmHg=3.0).ivc_forcing()) == pytest.approx(mean, rel=1e-5)
    # the solver's time is a sum of steps: 40 x 5 ms is 0.2 + 1e-16 s, still the last step of the ramp
    t_end = 0.0
    for _ in range(40):
        t_end += 0.005
    assert t_end > 0.2 and e["DV"].forcing(t_end) == pytest.approx(mean, rel=1e-5)
    # after the ramp: the 1D model's P0W in the phase of the cycles (t - t_ramp), hard switch
    p0w = forcing.IVCForcing(1.4 * MMHG, 3.0 * MMHG, 0.43)
    for tau in (0.005, 0.1, 0.2, 0.3, 0.425, 0.43 + 0.1):
        assert e["DV"].forcing(0.2 + tau) == pytest.approx(float(p0w(tau)), rel=1e-12), tau
    # the pulsation starts at PW(0) = 0.646, well above the mean: the jump the cycle-mean ramp leaves
    assert float(p0w(0.0)) / MMHG - mean / MMHG == pytest.approx(3.0 * (0.646073 - pw_mean), abs=1e-3)


def test_ivc_pulsation_blend():
    """With t_blend, the pulsating part P0W - mean is weighted by the smooth ramp over t_blend."""
    e = ends.bifurcation_ends(ends.EndsConfig(PA_IVC_mmHg=3.0, t_ramp=0.2, t_blend=0.1), RADII, AREAS)
    p0w = forcing.IVCForcing(1.4 * MMHG, 3.0 * MMHG, 0.43)
    mean = (1.4 + 3.0 * builtin_pw_mean()) * MMHG
    assert e["DV"].forcing(0.2) == pytest.approx(mean, rel=1e-5)
    want = mean + 0.5 * (float(p0w(0.05)) - mean)  # half way through the blend: weight 1/2
    assert e["DV"].forcing(0.25) == pytest.approx(want, rel=1e-5)
    for tau in (0.1, 0.2, 0.33):
        assert e["DV"].forcing(0.2 + tau) == pytest.approx(float(p0w(tau)), rel=1e-12)
    with pytest.raises(InputError, match="t_blend"):
        ends.EndsConfig(t_blend=-0.1)


def test_uv_and_her_forcings_ramp_their_constants():
    """Gamma_IUV: ramp(t) Q0 (Eq. 8.21, 96.7 ml/min); Gamma_LPV: ramp(t) P0,HeR (4.3 mmHg), then constant."""
    e = ends.bifurcation_ends(ends.EndsConfig(PA_IVC_mmHg=3.0, t_ramp=0.2), RADII, AREAS)
    q0 = 96.7e-6 / 60.0            # m^3/s
    p_her = 4.3 * 133.322387415    # Pa
    for t, r in ((0.0, 0.0), (0.05, (1 - np.sqrt(0.5)) / 2), (0.1, 0.5), (0.2, 1.0), (0.3, 1.0), (1.5, 1.0)):
        assert e["IUV"].forcing(t) == pytest.approx(r * q0, rel=1e-12, abs=1e-15), t
        assert e["LPV"].forcing(t) == pytest.approx(r * p_her, rel=1e-12, abs=1e-9), t
    # no ramp: everything on at once, the pulsation from t = 0
    e0 = ends.bifurcation_ends(ends.EndsConfig(PA_IVC_mmHg=3.0, t_ramp=0.0), RADII, AREAS)
    assert e0["IUV"].forcing(0.01) == pytest.approx(q0) and e0["LPV"].block.C == pytest.approx(3.0 * ML_PER_MMHG)
    p0w = forcing.IVCForcing(1.4 * MMHG, 3.0 * MMHG, 0.43)
    assert e0["DV"].forcing(0.1) == pytest.approx(float(p0w(0.1)), rel=1e-12)


def synthetic_history(cycles, n_ramp=40, n_cycle=86, dt=0.005):
    """Face flows with a known linear drift under a pulsation: Q(t) = m + s t + a sin(2 pi t / T), whose
    mean over [t0, t0 + T] is m + s (t0 + T / 2) exactly; the DV-inlet sections carry the DV flow at a
    constant area and a pulsating Vmax of constant mean, so h_DVin changes like their mean flow."""
    T = n_cycle * dt
    t = dt * np.arange(1, n_ramp + cycles * n_cycle + 1)
    wave = np.sin(2 * np.pi * t / T)
    drift = {"IUV": (-96.0, -2.0), "DV": (40.0, 1.5), "LPV": (56.0, 0.5)}  # (m ml/min, s ml/min/s)
    hist = {"t_s": list(t)}
    for k, (m, s) in drift.items():
        hist[f"Q_{k}_ml_min"] = list(m + s * t + 3.0 * wave)
    for name in report.DVIN:
        hist[f"{name}_Q"] = list((40.0 + 1.5 * t + 3.0 * wave) * ML_PER_MIN)
        hist[f"{name}_A"] = [2.0e-6] * len(t)
        hist[f"{name}_Vmax"] = list(0.5 + 0.1 * wave)
    return hist, n_ramp + (cycles - 1) * n_cycle, n_cycle, T, drift


def test_periodicity_of_a_synthetic_history():
    hist, last_start, n_cycle, T, drift = synthetic_history(3)
    per = report.periodicity(hist, last_start, n_cycle, 3)
    t_prev, t_last = 0.2 + T, 0.2 + 2 * T   # cycle starts: t_ramp + (cycles - 2) T and + (cycles - 1) T
    for k, (m, s) in drift.items():
        sign = -1 if k == "IUV" else 1   # the record counts the IUV flow into the domain
        last, prev = sign * (m + s * (t_last + T / 2)), sign * (m + s * (t_prev + T / 2))
        assert per["relative_change"][f"Q_{k}"] == pytest.approx((last - prev) / abs(last), abs=1e-6), k
        assert per["last"][f"Q_{k}"] == pytest.approx(last, rel=1e-6)
    # h = Q / (Vmax A) with constant mean Vmax and A: h changes as the DV flow, (s T) / last
    q_last, q_prev = 40.0 + 1.5 * (t_last + T / 2), 40.0 + 1.5 * (t_prev + T / 2)
    assert per["relative_change"]["h_DVin"] == pytest.approx((q_last - q_prev) / q_last, abs=1e-6)
    assert per["last"]["h_DVin"] == pytest.approx(q_last * ML_PER_MIN / (0.5 * 2.0e-6), rel=1e-6)
    assert per["cycles"] == [2, 3]
    assert per["max_abs_relative_change"] == pytest.approx(1.5 * T / q_last, abs=1e-6)  # the DV flow's
    conv = report.convergence(hist, last_start, n_cycle, 3, 96.7)
    q_iuv = 96.0 + 2.0 * (t_last + T / 2)   # counted into the domain
    assert conv["Q_IUV_mean_ml_min"] == pytest.approx(q_iuv, rel=1e-6)
    assert conv["Q_IUV_vs_Q0_relative"] == pytest.approx((q_iuv - 96.7) / 96.7, rel=1e-5)
    assert "cycle 2 -> 3" in report.convergence_line(conv)
    # one cycle: no periodicity, the mean flow still reported
    hist1, last_start1, _, _, _ = synthetic_history(1)
    conv1 = report.convergence(hist1, last_start1, n_cycle, 1, 96.7)
    assert conv1["periodicity"] is None and conv1["Q_IUV_mean_ml_min"] == pytest.approx(96.0 + 2.0 * (0.2 + T / 2),
                                                                                        rel=1e-6)
    assert "one cycle only" in report.convergence_line(conv1)


def test_step_oscillation_measures_a_step_to_step_alternation_on_a_smooth_waveform():
    """A cycle of 86 steps of Vmax = 0.5 + 0.1 sin(w t) (w dt = 2 pi / 86) plus a (-1)^n: the measure
    returns a / 0.5 up to the smooth part's second differences, std = 0.1 (w dt)^2 / sqrt(2) = 3.8e-4,
    i.e. 1.9e-4 after the division by 4 x 0.5."""
    n = np.arange(87)
    smooth = 0.5 + 0.1 * np.sin(2 * np.pi * n / 86)
    wdt = 2 * np.pi / 86
    assert report.step_oscillation(smooth) == pytest.approx(0.1 * wdt**2 / np.sqrt(2) / 2.0, rel=0.05)
    for a in (0.005, 0.05):
        alt = smooth + a * (-1.0) ** n
        assert report.step_oscillation(alt) == pytest.approx(a / 0.5, rel=0.02)
    assert report.step_oscillation([1.0, 2.0]) == 0.0  # too short to have second differences


def test_the_run_report_names_the_sections_whose_vmax_alternates():
    hist, last_start, n_cycle, _, _ = synthetic_history(1)
    clean = report.convergence(hist, last_start, n_cycle, 1, 96.7)
    assert set(clean["step_oscillation"]) == set(report.DVIN)
    assert max(clean["step_oscillation"].values()) < 1e-3 and clean["oscillating"] == []
    assert "WARNING" not in report.convergence_line(clean)
    vmax = np.asarray(hist["DVin_0_Vmax"])
    hist["DVin_0_Vmax"] = list(vmax + 0.04 * (-1.0) ** np.arange(len(vmax)))  # 8 % of the mean 0.5
    noisy = report.convergence(hist, last_start, n_cycle, 1, 96.7)
    assert noisy["oscillating"] == ["DVin_0"]
    assert noisy["step_oscillation"]["DVin_0"] == pytest.approx(0.08, rel=0.02)
    line = report.convergence_line(noisy)
    assert "WARNING" in line and "DVin_0 0.080" in line and "--convection linearised" in line
    cut = report.convergence(hist, last_start, n_cycle, 1, 96.7, truncated=True)  # no closed cycle
    assert cut["step_oscillation"] is None and cut["oscillating"] == []
    assert "WARNING" not in report.convergence_line(cut)


def test_the_jet_offset_of_a_shifted_profile_is_its_shift():
    """A Poiseuille profile whose axis is moved by a along e1 on a disc of radius R: the momentum-flux
    centroid of u^2 = (1 - r'^2/R^2)^2 over the disc lies at a (by symmetry about the moved axis, the
    part of the profile inside the disc); the offset is a / R along e1, 0 along e2, -a / R against e1."""
    from venosus.threed.post import jet_offset

    R, a = 1e-3, 0.2e-3
    s = (np.arange(400) + 0.5) / 400 * 2 - 1
    x, y = np.meshgrid(s * R, s * R)
    inside = x ** 2 + y ** 2 <= R ** 2
    coords = np.column_stack([x[inside], y[inside]])
    # the moved profile vanishes on the circle of radius R - a about (a, 0): wholly inside the disc
    r2 = ((coords[:, 0] - a) ** 2 + coords[:, 1] ** 2) / (R - a) ** 2
    un = np.where(r2 < 1, 1 - r2, -0.1)  # backflow outside the jet does not count
    assert jet_offset(coords, un, (1.0, 0.0), R) == pytest.approx(a / R, rel=1e-3)
    assert jet_offset(coords, un, (0.0, 2.0), R) == pytest.approx(0.0, abs=1e-6)
    assert jet_offset(coords, un, (-1.0, 0.0), R) == pytest.approx(-a / R, rel=1e-3)


def test_hold_gives_constant_fractions_of_the_loads_and_end_hold_restores_the_run():
    """The quasi-static start's load (ends.hold): Q0 (Eq. 8.21), P0,HeR and the cycle mean of Eq. 8.22
    times the fraction at every t; Windkessel compliances x RAMP_COMPLIANCE_FACTOR, the UV compartment's
    x the factor given; end_hold gives the run's forcing back."""
    radii = {"IUV": 3.05e-3, "LPV": 1.75e-3, "DV": 1.3e-3}
    areas = {k: np.pi * r**2 for k, r in radii.items()}
    e = ends.bifurcation_ends(ends.EndsConfig(PA_IVC_mmHg=3.0, t_ramp=0.0), radii, areas)
    run_forcing = {k: v.forcing for k, v in e.items()}
    ends.hold(e, 0.25, uv_compliance_factor=0.1)
    # the IVC reservoir's cycle mean by hand: P0 + PA * mean(PW), mean(PW) by the trapezoidal rule on a
    # fine periodic grid of the run's own forcing (pulsating from t = 0 with t_ramp 0)
    t = np.linspace(0.0, 0.43, 4301)
    p = np.array([run_forcing["DV"](ti) for ti in t])
    mean_ivc = float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(t)) / 0.43)
    for ti in (0.0, 0.1, 7.3):
        assert e["IUV"].forcing(ti) == pytest.approx(0.25 * 96.7 * ML_PER_MIN, rel=1e-12)
        assert e["LPV"].forcing(ti) == pytest.approx(0.25 * 4.3 * MMHG, rel=1e-12)
        assert e["DV"].forcing(ti) == pytest.approx(0.25 * mean_ivc, rel=1e-4)
    assert e["LPV"].block.C == pytest.approx(3.0 * ML_PER_MMHG * ends.RAMP_COMPLIANCE_FACTOR)
    assert e["DV"].block.C == pytest.approx(0.4 * ML_PER_MMHG * ends.RAMP_COMPLIANCE_FACTOR)
    assert e["IUV"].block.C == pytest.approx(0.3 * ML_PER_MMHG * 0.1)
    ends.hold(e, 1.0, uv_compliance_factor=0.1)  # a second hold keeps the run's forcing to restore
    ends.end_hold(e)
    assert all(e[k].forcing is run_forcing[k] for k in e)
    ends.release(e)
    assert e["IUV"].block.C == pytest.approx(0.3 * ML_PER_MMHG)


def test_a_run_cut_short_has_no_periodicity_but_its_mean_flow():
    """dv cfd --steps 20 with a 10-step ramp and 86-step cycles: the "last cycle" is every row run
    (last_start 0), no earlier cycle exists, so periodicity is None instead of a mean over one sample."""
    hist, _, n_cycle, T, drift = synthetic_history(1, n_ramp=10)
    hist = {k: v[:20] for k, v in hist.items()}
    assert report.periodicity(hist, 0, n_cycle, 3) is None
    conv = report.convergence(hist, 0, n_cycle, 3, 96.7)
    t = np.asarray(hist["t_s"])
    q = -np.asarray(hist["Q_IUV_ml_min"])
    trapezoid = float(np.sum(0.5 * (q[1:] + q[:-1]) * np.diff(t)) / (t[-1] - t[0]))
    assert conv["periodicity"] is None
    assert conv["Q_IUV_mean_ml_min"] == pytest.approx(trapezoid, rel=2e-3)   # spline mean vs trapezoid
