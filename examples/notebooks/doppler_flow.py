# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Volumetric flow from Doppler measurements (Eq. 8.7) with its uncertainty
#
# Clinically the DV flow is estimated from the time-averaged maximum velocity $\bar V_{max}$ that the
# Doppler spectrum gives, the vessel diameter $D$ and a velocity-profile coefficient $h$ (Eq. 8.4,
# $h = V_{mean}/V_{max}$), by Eq. 8.7:
#
# $$\bar Q = h\, \bar V_{max}\, \bar A, \qquad \bar A = \frac{1}{T}\int_0^T \frac{\pi D(t)^2}{4}\, dt .$$
#
# The pulsatility index of the velocity is $\mathrm{PIV} = (V_{max,max} - V_{max,min})/\bar V_{max}$
# (Eq. 8.8) and the diameter pulsatility $\mathrm{DPI} = D_{max}/D_{min} - 1$ (Eq. 8.9), with extrema
# from a cubic spline through the samples (Sec. 8.3.4). `venosus.clinical.doppler.flow` is the
# computation behind `venosus doppler flow`; its inputs are a `DopplerInputs` in clinical units.

# %%
import math
import tempfile
from pathlib import Path

import numpy as np

import venosus
from venosus.clinical.doppler import DopplerInputs, flow

out = Path(tempfile.mkdtemp(prefix="venosus-doppler-"))  # every file of this notebook goes here
row = venosus.thesis.table_8_4_row(2)  # the 36-week reference case
h, vmax_bar, d_bar = row.outputs["h_DVin"], row.outputs["Vmax_DVin_cm_s"], row.inputs["D_DVin_mm"]
print(f"Table 8.4 case 2 (FSI) at the DV inlet: h = {h}, Vmax = {vmax_bar} cm/s, D = {d_bar} mm, "
      f"PIV = {row.outputs['PIV_DVin']}, DPI = {row.outputs['DPI_DVin']}")

# %% [markdown]
# ## Time-averaged numbers
#
# With a single time-averaged $V_{max}$ and a single diameter, Eq. 8.7 is $h \bar V_{max} \pi D^2/4$.
# For the thesis' reference case this should give back the DV flow Haugen et al. measured at 36 weeks,
# $Q_{DV}$ = 54.2 ml/min (Sec. 8.2.2), from which the case was built. The uncertainty is the
# first-order propagation of independent errors in $h$ (0.02: the spread of $h$ over the nine
# geometries of Table 8.4), $V_{max}$ (0) and a diameter offset (0.1 mm, an assumption; docs/doppler.md).

# %%
res = flow(DopplerInputs(h=h, vmax_cm_s=vmax_bar, diameter_mm=d_bar))
q_closed = h * vmax_bar * 1e-2 * math.pi * (d_bar * 1e-3) ** 2 / 4 / venosus.units.ML_PER_MIN
print(f"Q = {res['Q_ml_min']:.2f} +/- {res['Q_sd_ml_min']:.2f} ml/min (closed form {q_closed:.2f}; "
      f"Haugen 54.2); from h {res['Q_sd_from_h_ml_min']:.2f}, from D {res['Q_sd_from_diameter_ml_min']:.2f}")

# %% [markdown]
# The diameter dominates: $Q \propto D^2$, so 0.1 mm on 1.6 mm is 12.5 % of $Q$.
#
# ## Traces
#
# A measured velocity envelope and a diameter history are CSV files (`t_s,vmax_cm_s` and `t_s,d_mm`).
# Here they are one synthetic cardiac cycle ($T$ = 0.43 s, 5 ms samples) with Table 8.4's case-2
# pulsatility: $V_{max}(t) = \bar V (1 + \tfrac{\mathrm{PIV}}{2} \sin\omega t)$ and
# $D(t) = D_0 (1 + \delta \sin(\omega t - 1))$ with $(1 + \delta)/(1 - \delta) = 1 + \mathrm{DPI}$. For these
# the indices have closed forms: the mean of $V_{max}$ is $\bar V$, its PIV is PIV, the DPI is DPI and
# $\bar A = \tfrac{\pi}{4} D_0^2 (1 + \delta^2/2)$ (not $\pi \bar D^2/4$).

# %%
T, piv, dpi = 0.43, row.outputs["PIV_DVin"], row.outputs["DPI_DVin"]
delta = dpi / (2 + dpi)
t = np.arange(0.0, T, 0.005)
w = 2 * math.pi / T
vmax_trace = vmax_bar * (1 + piv / 2 * np.sin(w * t))
d_trace = d_bar * (1 + delta * np.sin(w * t - 1.0))
np.savetxt(out / "vmax.csv", np.column_stack([t, vmax_trace]), delimiter=",", header="t_s,vmax_cm_s", comments="")
np.savetxt(out / "diameter.csv", np.column_stack([t, d_trace]), delimiter=",", header="t_s,d_mm", comments="")
traced = flow(DopplerInputs(h=h, vmax_trace=str(out / "vmax.csv"), diameter_trace=str(out / "diameter.csv"),
                            period_s=T, monte_carlo=200_000, seed=1))
a_closed = math.pi / 4 * (d_bar * 1e-3) ** 2 * (1 + delta ** 2 / 2)
q_trace_closed = h * vmax_bar * 1e-2 * a_closed / venosus.units.ML_PER_MIN
for key, closed in (("vmax_mean_cm_s", vmax_bar), ("PIV", piv), ("DPI", dpi), ("A_mean_mm2", a_closed * 1e6),
                    ("Q_ml_min", q_trace_closed)):
    print(f"{key:15} {traced[key]:.6g}   closed form {closed:.6g}")

# %% [markdown]
# ## Monte Carlo
#
# `monte_carlo=N` samples the same three errors. It is an independent check of the first-order
# standard deviation, and of the one nonlinear term: a diameter offset $\epsilon$ changes $\bar A$ by
# exactly $\tfrac{\pi}{4}(2\epsilon \bar D + \epsilon^2)$, so the mean flow rises by
# $h \bar V \tfrac{\pi}{4} \sigma_D^2$.

# %%
mc = traced["monte_carlo"]
sd_d = traced["diameter_sd_mm"] * 1e-3
mean_closed = h * vmax_bar * 1e-2 * (a_closed + math.pi / 4 * sd_d ** 2) / venosus.units.ML_PER_MIN
standard_error = mc["Q_sd_ml_min"] / math.sqrt(mc["n"])
print(f"Monte Carlo (n = {mc['n']}): {mc['Q_mean_ml_min']:.3f} +/- {mc['Q_sd_ml_min']:.3f} ml/min, 95 % "
      f"{mc['Q_p2_5_ml_min']:.1f} ... {mc['Q_p97_5_ml_min']:.1f}; first order {traced['Q_ml_min']:.3f} +/- "
      f"{traced['Q_sd_ml_min']:.3f}; expected mean {mean_closed:.3f}")

# %% [markdown]
# ## Check
#
# - Eq. 8.7 with Table 8.4's case 2 gives Haugen's 54.2 ml/min (Sec. 8.2.2) within 0.5 %, and Table 8.4's
#   own $V_{mean} = h V_{max}$ (Eq. 8.4): 0.69 x 65 = 44.85 against the printed 45 cm/s (rounding, 0.5 cm/s);
# - the trace indices equal their closed forms (spline error of a sampled sinusoid: below 1e-5);
# - the Monte Carlo mean is the exact expectation within 4 standard errors, and its standard
#   deviation the first-order one within 2 %.

# %%
assert abs(res["Q_ml_min"] / q_closed - 1) < 1e-12
assert abs(res["Q_ml_min"] / venosus.thesis.INPUTS.Q_DV_measured_ml_min - 1) < 5e-3, res["Q_ml_min"]
assert abs(h * vmax_bar - row.outputs["Vmean_DVin_cm_s"]) <= 0.5
assert abs(traced["vmax_mean_cm_s"] / vmax_bar - 1) < 1e-5
assert abs(traced["PIV"] / piv - 1) < 1e-5 and abs(traced["DPI"] / dpi - 1) < 1e-5, (traced["PIV"], traced["DPI"])
assert abs(traced["A_mean_mm2"] / (a_closed * 1e6) - 1) < 1e-5
assert abs(traced["Q_ml_min"] / q_trace_closed - 1) < 1e-5
assert abs(mc["Q_mean_ml_min"] - mean_closed) < 4 * standard_error, (mc["Q_mean_ml_min"], mean_closed)
assert abs(mc["Q_sd_ml_min"] / traced["Q_sd_ml_min"] - 1) < 0.02
print("Doppler flow, PIV, DPI and the uncertainty agree with their closed forms and the thesis")
