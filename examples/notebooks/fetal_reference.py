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
# # The fetal venous return at 36 weeks: the reference case and its clinical numbers
#
# The fetal model (docs/fetal.md) is a 1D network of the intra-abdominal umbilical vein (IUV), the
# ductus venosus (DV, six tapered segments) and the left portal vein (LPV), with the lumped ends of
# chapter 8: the UV compartment feeding the IUV (Eq. 8.15) with $Q_0 = Q_{UV} - Q_{HeL}$ = 96.7 ml/min
# (Eq. 8.21), a three-element Windkessel to the IVC driven by the pulsating pressure $P_{0W}(t)$
# (Eqs. 8.14, 8.22) and one to the right liver lobe (HeR). Its inputs are `venosus.FetalCase`, whose
# defaults are thesis Tables 8.1-8.3 and the case-2 row of Table 8.4, except the HeR resistance
# Rc_HeR: the reference-case calibration of the lumped ends for the measured split (Sec. 8.2.2;
# `venosus fetal calibrate`, docs/fetal.md), 3.497 mmHg s/ml instead of Table 8.3's 0.16.
#
# `venosus.run_case` first calibrates the unloaded vessel areas so that the cycle-mean diameters are
# Table 8.4's (time-averaged, loaded) diameters, then runs to periodic state (cycle-to-cycle pressure
# change below 1e-3 mmHg), and reduces the last cycle to the clinical indices of Eqs. 8.4-8.9 at the
# DV inlet (mean over the 2 mm sample volume), the DV outlet, the IUV and the LPV. About 10 s on one core.

# %%
import json
import tempfile
from pathlib import Path

import venosus
from venosus.fetal.outputs import thesis_reference

out = Path(tempfile.mkdtemp(prefix="venosus-fetal-"))  # every file of this notebook goes here

case = venosus.load_scenario("reference")  # the built-in scenario: FetalCase() itself
assert case == venosus.FetalCase()
print(case.name, f"| Q_UV = {case.Q_UV_ml_min:g} ml/min, Q_HeL = {case.Q_HeL_ml_min:g} ml/min, "
      f"PA_IVC = {case.PA_IVC_mmHg:g} mmHg, T = {case.period_s:g} s")
print("built-in scenarios:", ", ".join(venosus.builtin_scenarios()))

# %%
res = venosus.run_case(case)
o = res.outputs
for entry in res.calibration:
    print(f"calibration pass {entry['iteration']}: {entry['cycles']} cycles, periodic {entry['periodic']}, "
          f"largest diameter error {entry['max_diameter_error']:.2%}")

# %% [markdown]
# ## Clinical outputs next to the thesis
#
# The thesis column is Table 8.4's case 2 (3D FSI) and, for $Q_{DV}/Q_{UV}$, Haugen's measured
# flows (Sec. 8.2.2). The split is the calibration's fit (Rc_HeR for Haugen's 54.2 of 96.7 ml/min),
# and the DV flow and velocities follow it; docs/fetal.md ("Where and why the 1D model differs")
# explains the lower PIV and the small DPI. The
# $h$ coefficients are inputs of the 1D model (its Vmax is $V_{mean}/h$, Eq. 8.4), not outputs.

# %%
reference = thesis_reference(case)
print(f"{'output':18} {'1D model':>9} {'thesis':>8}")
for key in ("Qsplit_DV_IUV", "Q_DV_over_Q_UV", "Vmax_DVin_cm_s", "Vmean_DVin_cm_s", "PIV_DVin", "DPI_DVin",
            "Vmax_DVout_cm_s", "PIV_DVout"):
    thesis = f"{reference[key]:8.3g}" if key in reference else f"{'':8}"
    print(f"{key:18} {o[key]:9.3g} {thesis}")
f = res.features
print(f"DV-inlet Vmax features (Fig. 2.3a): S {f['S_cm_s']:.0f}, D {f['D_cm_s']:.0f}, A {f['A_cm_s']:.0f} cm/s; "
      f"p_UV {o['p_UV_mmHg']:.2f} mmHg, portocaval gradient {o['portocaval_gradient_mmHg']:.2f} mmHg")

# %% [markdown]
# ## The files of a run
#
# `venosus.write_outputs` writes what `venosus fetal run` and `venosus demo` write: `summary.json`
# (flat outputs with the Table 8.4 column names, the case, calibration and run facts), `histories.csv`,
# the figures and a self-contained `report.html` (docs/fetal_report.md). Nothing is rerun.

# %%
files = venosus.write_outputs(res, out / "reference", scenario="reference")
for key, path in files.items():
    print(f"{key:18} {path.relative_to(out)} ({path.stat().st_size / 1024:.0f} kB)")
summary = json.loads(files["summary"].read_text())
assert summary["Qsplit_DV_IUV"] == o["Qsplit_DV_IUV"] and summary["periodic"] is True

# %% [markdown]
# ## Check
#
# Against references that do not come from the model:
#
# - mass (Eq. 8.21): the cycle-mean IUV flow equals the compartment's mean inflow
#   $Q_0 = Q_{UV} - Q_{HeL}$ = 205.2 - 108.5 = 96.7 ml/min (Sec. 8.2.2) within 0.5 %, and the DV and
#   LPV flows add up to it within 0.1 % (periodic state: the vessels store nothing over a cycle);
# - the calibrated DV-inlet diameter is Table 8.4's case-2 $D_{DVin}$ = 1.6 mm within the 0.5 % of the
#   calibration;
# - the split meets the calibration's target, Haugen's measured 54.2 / 96.7 ml/min (Sec. 8.2.2),
#   within the calibration's tolerance 0.005;
# - the UV pressure is within the 1-11 mmHg of cordocentesis (Sec. 2.1.2). It is 2.4 mmHg above the
#   6.5 mmHg measured at term: the calibrated Rc_HeR raises every pressure upstream of the HeR end
#   (docs/fetal.md; on Table 8.3's ends it is 6.6 mmHg).

# %%
inputs = venosus.thesis.table_8_4_row(2).inputs
q0 = venosus.thesis.INPUTS.Q_UV_ml_min - venosus.thesis.INPUTS.Q_HeL_ml_min
assert abs(q0 - 96.7) < 1e-9
assert o["periodic"] and abs(o["Q_IUV_ml_min"] / q0 - 1) < 5e-3, o["Q_IUV_ml_min"]
assert abs((o["Q_DVin_ml_min"] + o["Q_LPV_ml_min"]) / o["Q_IUV_ml_min"] - 1) < 1e-3
assert abs(o["D_DVin_mm"] / inputs["D_DVin_mm"] - 1) < 5e-3, o["D_DVin_mm"]
assert abs(o["Qsplit_DV_IUV"] - 54.2 / 96.7) <= 0.005, o["Qsplit_DV_IUV"]
assert 1.0 < o["p_UV_mmHg"] < 11.0, o["p_UV_mmHg"]
print(f"Q_IUV {o['Q_IUV_ml_min']:.2f} ml/min (Q0 {q0:.1f}), D_DVin {o['D_DVin_mm']:.3f} mm (1.6), "
      f"split {o['Qsplit_DV_IUV']:.3f} (54.2/96.7 = {54.2 / 96.7:.3f}), p_UV {o['p_UV_mmHg']:.2f} mmHg "
      f"(1-11 measured, 6.5 at term)")
