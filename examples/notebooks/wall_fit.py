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
# # Fitting a vein wall: Table 6.1, IUV sample 1 (thesis chapter 6)
#
# The isotropic exponential model of the fetal vein wall (Eq. 6.8),
#
# $$\psi = a_1 (I_1 - 3) + a_2 \left(e^{a_3 (I_1 - 3)^2} - 1\right),$$
#
# in an incompressible thick-walled tube under inflation (Eqs. 6.3-6.5), is fitted to pressure-radius
# data by minimising the pressure misfit of Eq. 6.17 on the exact equilibrium,
# $\varepsilon^2 = \sum_j (p_{\mathrm{exp},j} - p_{\mathrm{mod}}(r_{i,j}))^2$, with $a_1 \ge 100$ Pa (Sec. 6.3).
#
# The fetal-sheep measurements of the thesis are not published, so the data here are synthetic:
# the exact tube response of Table 6.1's IUV sample 1 ($a_1$ = 2423.3 Pa, $a_2$ = 460.8 Pa,
# $a_3$ = 5.90, $R_i$ = 2.14 mm, $R_i/H$ = 7.0) at 13 pressures from 12 mmHg down to 0 (the
# experiments' decreasing steps), with ultrasound-like radius noise of 0.005 mm
# (`venosus.fitting.synthetic.table61_case`). The fit should return Table 6.1's parameters within its
# own confidence intervals. Everything is SI inside; the CSV file carries its units in its column names.
#
# Run it as a script (`python examples/notebooks/wall_fit.py`) or open it as a notebook with jupytext.

# %%
import tempfile
from pathlib import Path

import numpy as np

import venosus
from venosus.fitting.data import write_inflation_csv
from venosus.fitting.synthetic import table61_case
from venosus.units import MMHG

out = Path(tempfile.mkdtemp(prefix="venosus-wall-fit-"))  # every file of this notebook goes here

# %% [markdown]
# ## The data
#
# `venosus.thesis` holds the thesis tables as typed records; one row of Table 6.1 gives the
# generating material and geometry. The data go through a CSV file, the way measured data would
# arrive (`venosus wall fit` reads the same format): pressure `p_mmHg`, inner radius `ri_mm`.

# %%
row = next(r for r in venosus.thesis.table_6_1() if (r.vessel, r.sample) == ("IUV", "1"))
material, geometry, synthetic = table61_case(row.as_dict())
csv_path = out / "iuv1.csv"
write_inflation_csv(csv_path, synthetic, comment="synthetic inflation of Table 6.1 IUV sample 1")
data = venosus.read_inflation_csv(csv_path)
print(f"{data.n} points from {csv_path.name}: p = {data.p.max() / MMHG:.0f} ... {data.p.min() / MMHG:.0f} mmHg, "
      f"ri = {data.ri.min() * 1e3:.3f} ... {data.ri.max() * 1e3:.3f} mm; Ri = {geometry.Ri * 1e3:.2f} mm, "
      f"H = {geometry.H * 1e3:.4f} mm")

# %% [markdown]
# ## A check of the tube model: the small-strain limit
#
# Near the unloaded state $I_1 - 3$ is of second order in the strain, so the exponential term of
# Eq. 6.8 adds nothing to the stress at first order and the wall behaves as a neo-Hookean solid with
# $c_1 = a_1$ (shear modulus $\mu = 2 a_1$). Its tube has a closed form (docs/wall.md), with
# $\lambda_i = r_i/R_i$, $\lambda_o = r_o/R_o$ and $r_o^2 = R_o^2 + (r_i^2 - R_i^2)/\lambda_z$:
#
# $$p = \frac{\mu}{\lambda_z}\left[\ln\frac{\lambda_i}{\lambda_o} + \frac{1}{2\lambda_z}\left(\frac{1}{\lambda_o^2} - \frac{1}{\lambda_i^2}\right)\right].$$
#
# At 0.05 mmHg the model's radius, put into this formula, must give back the pressure to well within
# 0.1 % (the neglected term is of relative size $8 (a_2 a_3 / a_1) \varepsilon^2 \approx 2 \cdot 10^{-4}$).

# %%
p_small = 0.05 * MMHG
ri_small = float(venosus.inflate(material, geometry, 1.0, np.array([p_small])).ri[0])
lam_z, mu = 1.0, 2.0 * row.a1_Pa
ro_small = np.sqrt(geometry.Ro ** 2 + (ri_small ** 2 - geometry.Ri ** 2) / lam_z)
lam_i, lam_o = ri_small / geometry.Ri, ro_small / geometry.Ro
p_neo_hooke = mu / lam_z * (np.log(lam_i / lam_o) + (1 / lam_o ** 2 - 1 / lam_i ** 2) / (2 * lam_z))
print(f"at {p_small:.3f} Pa: neo-Hookean closed form {p_neo_hooke:.4f} Pa (relative difference "
      f"{p_neo_hooke / p_small - 1:.1e})")
assert abs(p_neo_hooke / p_small - 1) < 1e-3

# %% [markdown]
# ## The fit
#
# `venosus.fit_isotropic` is `venosus.fitting.chapter6.fit_direct`: a variable projection over
# $a_3$ (for fixed $a_3$ the model pressure is linear in $a_1, a_2$), then a joint polish, with
# linearised 95 % confidence intervals of each parameter.

# %%
fit = venosus.fit_isotropic(data, geometry)
table = {"a1": row.a1_Pa, "a2": row.a2_Pa, "a3": row.a3}
print(f"RMS pressure residual {fit.rms_pressure_Pa / MMHG:.3f} mmHg, {fit.iterations} evaluations")
print(f"{'':4} {'Table 6.1':>10} {'fit':>10} {'95 % interval':>22}")
for u in fit.uncertainty.params:
    print(f"{u.name:4} {table[u.name]:10.4g} {u.value:10.4g}   [{u.ci_low:8.4g}, {u.ci_high:8.4g}]")

# %% [markdown]
# The RMS residual is what the radius noise alone gives: 0.005 mm of radius maps to about 0.05 mmHg on
# the steep (compliant) part of the curve. The figure shows the data, the fitted curve and Table 6.1's.

# %%
import matplotlib.pyplot as plt  # noqa: E402

p_curve = np.linspace(0.0, 12.0, 61) * MMHG
fig, ax = plt.subplots(figsize=(5, 3.5))
ax.plot(data.ri * 1e3, data.p / MMHG, "o", label="synthetic data")
ax.plot(venosus.inflate(fit.material, geometry, 1.0, p_curve).ri * 1e3, p_curve / MMHG, label="fit")
ax.plot(venosus.inflate(material, geometry, 1.0, p_curve).ri * 1e3, p_curve / MMHG, "--", label="Table 6.1")
ax.set(xlabel="inner radius (mm)", ylabel="pressure (mmHg)", title="IUV sample 1, Eq. 6.8")
ax.legend()
fig.tight_layout()
fig.savefig(out / "iuv1_fit.png", dpi=100)
print(f"figure: {out / 'iuv1_fit.png'}")

# %% [markdown]
# ## Check against the thesis
#
# Against an independent reference, Table 6.1 itself: each printed parameter lies inside the fit's
# 95 % interval, and the fitted wall gives Table 6.1's pressure within 0.1 mmHg at every radius the
# Table 6.1 wall reaches between 0 and 12 mmHg.

# %%
from venosus.wall.tube import tube_state  # noqa: E402

for u in fit.uncertainty.params:
    assert u.determined and u.ci_low <= table[u.name] <= u.ci_high, (u.name, table[u.name], u)
ri_true = venosus.inflate(material, geometry, 1.0, p_curve).ri
dp = tube_state(fit.material, geometry, 1.0, ri_true).p - p_curve
assert np.max(np.abs(dp)) < 0.1 * MMHG, np.max(np.abs(dp)) / MMHG
print(f"Table 6.1 parameters inside the 95 % intervals; curve within {np.max(np.abs(dp)) / MMHG:.3f} mmHg")
