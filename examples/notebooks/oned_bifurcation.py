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
# # A 1D network: the bifurcation test of Sec. 9.3 (Table 9.1)
#
# Three elastic vessels meet at a bifurcation (thesis Fig. 9.6, after Xiu and Sherwin). Vessel 1
# receives a Gaussian flow pulse (Eq. 9.69, $u_0$ = 5 mm/s, $\sigma$ = 0.01 s, $t_0$ = 0.05 s), vessel 2
# ends without reflection ($\Gamma$ = 0), vessel 3 is closed ($\Gamma$ = 1). The walls follow Laplace's
# law $p = \beta(\sqrt{A} - \sqrt{A_0})$ (Eq. 9.9) with the $\beta$ and $A_0$ of Table 9.1; the blood is
# inviscid with a flat profile. The network file is `examples/oned/bifurcation.yaml`, the same one
# `venosus oned run` takes.
#
# Linear wave theory gives every number of the run in closed form, and the notebook ends by checking
# the solver against it.

# %%
import dataclasses
import tempfile
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

import venosus

out = Path(tempfile.mkdtemp(prefix="venosus-oned-"))  # every file of this notebook goes here


def example_file(rel: str) -> Path:
    """A file of the repository's examples/ folder, found from this script or the notebook's folder."""
    here = Path(__file__).resolve().parent if "__file__" in globals() else Path.cwd()
    for folder in (here, *here.parents):
        if (folder / "examples" / rel).is_file():
            return folder / "examples" / rel
    raise FileNotFoundError(f"examples/{rel} not found above {here}")


# %% [markdown]
# ## Load and run
#
# `venosus.load_network` reads and validates the file into a network and its solver options (here:
# CFL 0.95, to $t$ = 0.8 s). The probes S1-S3 sit at the vessel midpoints; they are sampled every 0.2 ms
# here instead of the default 1 ms, so that the peaks below are well resolved.

# %%
net, options = venosus.load_network(example_file("oned/bifurcation.yaml"))
sim = venosus.Simulation(net, dataclasses.replace(options, output_interval=2e-4))
result = sim.run()
s = result.summary
print(f"{s['vessels']} vessels, {s['nodes']} nodes, {s['steps']} steps to t = {s['t_end']:.2f} s in "
      f"{s['wall_time_s']:.2f} s; relative volume error {s['mass_error_relative']:.1e}")

# %%
from venosus.oned.plots import probe_waveforms  # noqa: E402

probe_waveforms(result, out / "probes.png", title="Table 9.1 bifurcation")
np.savetxt(out / "probes.csv", np.column_stack([result.t] + [result.probes[k]["p"] for k in ("S1", "S2", "S3")]),
           delimiter=",", header="t_s,p_S1_Pa,p_S2_Pa,p_S3_Pa", comments="")
print(f"figure and probe pressures in {out}")

# %% [markdown]
# ## Linear theory
#
# With Laplace's law the compliance is $dA/dp = 2\sqrt{A}/\beta$, so the Bramwell-Hill wave speed at
# rest is $c_0 = \sqrt{A_0/(\rho\, dA/dp)} = \sqrt{\beta\sqrt{A_0}/(2\rho)}$: 1.2 m/s in every vessel
# (Sec. 9.3). The characteristic impedance is $Z_c = \rho c_0 / A_0$ (Eq. 9.19). A wave coming down
# vessel 1 is reflected at the junction with (Eq. 9.67)
#
# $$\Gamma = \frac{1/Z_{c,1} - 1/Z_{c,2} - 1/Z_{c,3}}{1/Z_{c,1} + 1/Z_{c,2} + 1/Z_{c,3}}$$
#
# and transmitted with $T = 1 + \Gamma$ (Eq. 9.35); a wave coming back from vessel 3 meets the junction
# with $\Gamma_3 = (1/Z_{c,3} - 1/Z_{c,1} - 1/Z_{c,2}) / (\ldots)$. The incident pressure is
# $\rho c_0 u_0$ and reaches S1 at $t_0 + (L/2)/c_0$.

# %%
rho = net.blood.density
vessels = {v.name: v for v in net.vessels}
beta = {name: v.wall.beta for name, v in vessels.items()}
area = {name: v.area_inlet for name, v in vessels.items()}
c0 = {n: np.sqrt(beta[n] * np.sqrt(area[n]) / (2 * rho)) for n in vessels}
y = {n: area[n] / (rho * c0[n]) for n in vessels}  # admittances 1/Zc
gamma_1 = (y["v1"] - y["v2"] - y["v3"]) / (y["v1"] + y["v2"] + y["v3"])
gamma_3 = (y["v3"] - y["v1"] - y["v2"]) / (y["v1"] + y["v2"] + y["v3"])
L = vessels["v1"].length
u0 = 3.925e-7 / area["v1"]  # the pulse's peak flow over A0 of vessel 1 (the file's inflow)
p_incident = rho * c0["v1"] * u0
print("c0 (m/s):", {n: round(c, 4) for n, c in c0.items()})
print(f"Gamma = {gamma_1:.3f}, T = {1 + gamma_1:.3f}; from vessel 3: Gamma = {gamma_3:.3f}, T = {1 + gamma_3:.3f}")
print(f"incident pressure rho c0 u0 = {p_incident:.3f} Pa, at S1 at t = {0.05 + L / 2 / c0['v1']:.4f} s")

# %% [markdown]
# ## The run against the theory
#
# Peaks are read from a cubic spline through the probe samples, in a window around the arrival time
# of each wave: $t_1$ (incident, at S1), $t_3$ (reflected at S1, transmitted at S2 and S3),
# $t_5$ (back from the closed end at S3) and $t_7$ (re-reflected at the junction from vessel 3).


# %%
def peak(probe: str, t_centre: float, sign: float = 1.0, half_width: float = 0.04) -> tuple[float, float]:
    t, p = result.t, result.probes[probe]["p"]
    m = (t > t_centre - half_width) & (t < t_centre + half_width)
    spline = CubicSpline(t[m], sign * p[m])
    tt = np.linspace(t[m][0], t[m][-1], 20001)
    k = int(np.argmax(spline(tt)))
    return float(tt[k]), float(sign * spline(tt[k]))


c = c0["v1"]
t1, p1 = peak("S1", 0.05 + 0.5 * L / c)
t3, t5, t7 = (0.05 + k * L / c for k in (1.5, 2.5, 3.5))
expected = [  # (probe, time, sign, amplitude relative to the incident wave)
    ("S1", t3, +1, gamma_1), ("S2", t3, +1, 1 + gamma_1), ("S3", t3, +1, 1 + gamma_1),
    ("S3", t5, +1, 1 + gamma_1), ("S3", t7, -1, gamma_3 * (1 + gamma_1)),
    ("S2", t7, +1, (1 + gamma_3) * (1 + gamma_1)), ("S1", t7, +1, (1 + gamma_3) * (1 + gamma_1))]
print(f"incident at S1: {p1:.4f} Pa at t = {t1:.4f} s (theory {p_incident:.4f} Pa)")
measured = []
for probe, tc, sign, ratio in expected:
    tp, pp = peak(probe, tc, sign)
    measured.append((probe, tc, tp, pp / p1, ratio))
    print(f"{probe} at t = {tp:.4f} s (theory {tc:.4f}): {pp / p1:+.4f} of the incident wave (theory {ratio:+.4f})")

# %% [markdown]
# ## Check
#
# The incident peak is within 1 % of $\rho c_0 u_0$ (the nonlinear wave is 0.4 % lower, docs/oned.md) and
# arrives within 1.5 ms of $t_0 + (L/2)/c_0$; every reflected and transmitted peak is within 2 % of
# its linear amplitude and 10 ms of its linear arrival time; the wave speed is Sec. 9.3's 1.2 m/s.

# %%
assert all(abs(v / 1.2 - 1) < 2e-3 for v in c0.values()), c0
assert abs(p1 / p_incident - 1) < 0.01, (p1, p_incident)
assert abs(t1 - (0.05 + 0.5 * L / c)) < 1.5e-3, t1
for probe, tc, tp, got, ratio in measured:
    assert abs(tp - tc) < 0.01 and abs(got / ratio - 1) < 0.02, (probe, tc, tp, got, ratio)
assert abs(s["mass_error_relative"]) < 1e-9
print("the 1D run agrees with linear wave theory (Eqs. 9.35, 9.67)")
