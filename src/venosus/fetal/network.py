"""The 1D network of the fetal venous return, built from a :class:`~venosus.fetal.case.FetalCase`.

Topology (SI units inside)::

    UV compartment (Eq. 8.15) --> IUV --+--> DV1 -> ... -> DV6 --> IVC 3WK (Eq. 8.14, P0W(t) Eq. 8.22)
    [or: cord (1D, UV&WJ wall) + HeL sink]  +--> LPV --------------> HeR 3WK (Eq. 8.14)

- The vessels (lengths, target diameters, wall-law keys, h) are :func:`venosus.fetal.vessels.vessel_specs`:
  the Table 8.2 materials (isotropic exponential, Eq. 8.12), the D/H ratios of Sec. 8.2.2 and the
  axial pre-stretch 1 + dL/L of the initialisation (Sec. 8.2.2). The DV is an isthmus cylinder of
  D_DVin over the 2 mm Doppler sample volume (Table 8.4's D_DVin is that volume's mean diameter),
  then a cone of five segments to D_DVout whose D/H runs from the isthmus value (6) to the outlet
  value (18) at the segment midpoints (a tube law depends on D/H only, not on size).
- Wall laws come from the tube mechanics of :mod:`venosus.wall` (:mod:`venosus.fetal.tube_laws`).
  Unloaded reference areas are *calibrated*: the Table 8.4 diameters are time-averaged loaded
  diameters, so A0 of each vessel is chosen so that the law gives the target diameter at the vessel's
  mean transmural pressure (:func:`first_estimate`: the lumped circuit's mean-flow balance,
  :func:`mean_balance`; then corrected from a run by :func:`venosus.fetal.run.run_case`). A run starts
  from a uniform pressure near the slow HeR Windkessel's mean (:func:`initial_pressure`).
- The series resistance of each 3WK and the compartment's Zc are the end's characteristic
  impedance rho c(p)/A at every step (Eq. 8.16).
- Velocity profile per vessel: the power law (Eq. 9.4) whose h = gamma/(gamma+2) equals the vessel's
  velocity-profile coefficient (IUV h_IUV, LPV h_LPV, the whole DV h_DVin; :func:`profile_exponent`),
  so that friction, momentum flux and Vmax = Vmean/h agree there. At the DV outlet the thesis'
  h = 0.34 describes a skewed 3D jet that no axisymmetric profile represents: h_DVout only converts
  the outlet's mean velocity to Vmax.
- ``uv_model: cord`` replaces the compartment by a 1D umbilical-cord vein with the chapter 7 UV&WJ
  fiber-dispersion wall (:data:`venosus.fetal.tube_laws.CORD_WALL`) fed with the full placental flow
  Q_UV, and the left-lobe flow Q_HeL leaves through a sink branch at the umbilicus (the minor veins
  along the IUV, lumped at its inlet).

The names of :mod:`venosus.fetal.vessels` and :mod:`venosus.fetal.tube_laws` used by callers
(``vessel_specs``, ``DV_SEGMENTS``, ``tube_law``...) are importable from here as before.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from venosus.errors import ConvergenceError
from venosus.fetal.case import FetalCase
from venosus.fetal.tube_laws import (AREA_RATIO_POINTS, AREA_RATIO_RANGE, P_TABLE_MAX, cord_geometry,
                                     cord_material, reference_area, tube_law)
from venosus.fetal.vessels import DV_SEGMENTS, SAMPLE_VOLUME, VesselSpec, vessel_specs
from venosus.lumped import UVCompartment, Windkessel3
from venosus.units import CP, ML_PER_MIN, ML_PER_MMHG, MM, MMHG, MMHG_S_PER_ML
from venosus.oned import boundaries as bc
from venosus.oned.network import Blood, End, Network, Probe, SolverOptions, Vessel
from venosus.oned.signals import Constant, PeriodicTable

__all__ = ["CFL", "CORD_NODES_PER_MM", "DV_SEGMENTS", "MIN_NODES", "P_TABLE_MAX", "SAMPLE_VOLUME", "VesselSpec",
           "MeanBalance", "build_network", "cord_geometry", "cord_material", "end_impedance", "first_estimate",
           "initial_pressure", "mean_balance", "profile_exponent",
           "reference_area", "tube_law", "vessel_specs"]


#: the blood's default profile, Poiseuille (gamma = 2 in Eq. 9.4); unused, every vessel sets its own
POISEUILLE_GAMMA = 2.0
#: grid of the 500 mm cord (nodes per mm; the other vessels use ``case.nodes_per_mm``); a choice
CORD_NODES_PER_MM = 0.5
#: fewest nodes of a vessel, however short; a choice
MIN_NODES = 9
#: a prescribed inflow fully reflects (Gamma = 1 in Eqs. 9.54-9.56): the net flow is exactly Q
INFLOW_REFLECTION = 1.0
#: Courant number of the adaptive step; a choice (the SolverOptions default)
CFL = 0.9
#: probe positions along a vessel (0 inlet, 1 outlet): the midpoint, and the three DV-inlet sections
#: over the sample volume (the isthmus segment, Sec. 8.2.2)
MIDPOINT = 0.5
SAMPLE_SECTIONS = (0.0, 0.5, 1.0)
#: the uniform initial pressure of a run weighs the UV compartment's mean pressure by this share of its
#: compliance against the HeR Windkessel's (see :func:`initial_pressure`)
UV_WEIGHT = 2.0
#: bisection steps of the mean-flow balance (:func:`mean_balance`) and the fixed-point iterations of an
#: end's mean pressure; tolerances (Pa): far below the 1e-3 mmHg of a periodic state
BALANCE_STEPS = 60
END_ITERATIONS = 100
END_TOL_PA = 1e-6


def profile_exponent(h: float) -> float | None:
    """The power-law exponent gamma of Eq. 9.4 whose profile has Vmean/Vmax = h.

    Eq. 9.4, phi(r) = (gamma + 2)/gamma [1 - (r/R)^gamma], peaks at (gamma + 2)/gamma, so
    h = gamma / (gamma + 2) and gamma = 2 h / (1 - h); h = 1 is the flat profile (None).
    """
    return 2.0 * h / (1.0 - h) if h < 1.0 else None


def build_network(case: FetalCase, p_mean: dict[str, float], p_init: float | None = None
                  ) -> tuple[Network, SolverOptions]:
    """The network for given mean transmural pressures per vessel (Pa) used for calibration, and its
    solver options; ``p_init``: the uniform initial pressure (Pa; default: the mean of ``p_mean``)."""
    blood = Blood(case.density_kg_m3, case.viscosity_cP * CP, POISEUILLE_GAMMA)
    vessels = tuple(_vessel(case, s, p_mean) for s in vessel_specs(case))
    net = Network(blood, vessels, _junctions(case), _boundaries(case), _probes(case, vessels),
                  f"fetal case '{case.name}'").validate()
    return net, _solver_options(case, p_mean, p_init)


def _nodes(case: FetalCase, spec: VesselSpec) -> int:
    per_mm = case.nodes_per_mm if spec.name != "cord" else CORD_NODES_PER_MM
    return max(MIN_NODES, int(round(spec.length / MM * per_mm)) + 1)


def _vessel(case: FetalCase, spec: VesselSpec, p_mean: dict[str, float]) -> Vessel:
    """A vessel whose unloaded areas give the target diameters at its mean transmural pressure."""
    law = tube_law(spec.law_key)
    pm = p_mean.get(spec.name, case.P0_HeR_mmHg * MMHG)
    a_in = reference_area(law, spec.d_in, pm)
    a_out = reference_area(law, spec.d_out, pm)
    return Vessel(spec.name, spec.length, _nodes(case, spec), a_in, a_out, law, 0.0, profile_exponent(spec.h), True)


def _boundaries(case: FetalCase) -> tuple:
    """IVC and HeR 3WK (Eq. 8.14; R1 = 0: matched to rho c/A, Eq. 8.16), and the UV compartment
    (Eq. 8.15) or, for the cord, Q_UV in and Q_HeL out (Eq. 8.21)."""
    forcing = case.ivc_forcing()
    p_ivc = PeriodicTable(*(tuple(float(x) for x in a) for a in forcing.samples()), forcing.period)
    ivc = Windkessel3(R1=0.0, R2=case.Rc_IVC_mmHg_s_ml * MMHG_S_PER_ML, C=case.C_IVC_ml_mmHg * ML_PER_MMHG)
    her = Windkessel3(R1=0.0, R2=case.Rc_HeR_mmHg_s_ml * MMHG_S_PER_ML, C=case.C_HeR_ml_mmHg * ML_PER_MMHG)
    boundaries = [(End(f"DV{DV_SEGMENTS}", "outlet"), bc.WindkesselEnd(ivc, p_ivc, matched=True)),
                  (End("LPV", "outlet"), bc.WindkesselEnd(her, Constant(case.P0_HeR_mmHg * MMHG), matched=True))]
    if case.uv_model == "cord":
        boundaries.append((End("cord", "inlet"),
                           bc.Inflow(Constant(case.Q_UV_ml_min * ML_PER_MIN), INFLOW_REFLECTION)))
        boundaries.append((End("HeL", "outlet"),
                           bc.Inflow(Constant(-case.Q_HeL_ml_min * ML_PER_MIN), INFLOW_REFLECTION)))
    else:
        q0 = case.Q0_ml_min * ML_PER_MIN
        uv = UVCompartment(C=case.C_UV_ml_mmHg * ML_PER_MMHG, Zc=0.0, Q0=q0)  # Zc matched (Eq. 8.16)
        boundaries.append((End("IUV", "inlet"), bc.CompartmentEnd(uv, Constant(q0), matched=True)))
    return tuple(boundaries)


def _junctions(case: FetalCase) -> tuple:
    """IUV -> DV1 + LPV, the DV chain, and (cord) cord -> IUV + HeL."""
    junctions = [(End("IUV", "outlet"), End("DV1", "inlet"), End("LPV", "inlet"))]
    junctions += [(End(f"DV{k}", "outlet"), End(f"DV{k + 1}", "inlet")) for k in range(1, DV_SEGMENTS)]
    if case.uv_model == "cord":
        junctions.append((End("cord", "outlet"), End("IUV", "inlet"), End("HeL", "inlet")))
    return tuple(junctions)


def _probes(case: FetalCase, vessels) -> tuple:
    """The clinical sites (IUV, LPV, DV outlet, three DV-inlet sections) and every vessel's midpoint
    (for the calibration)."""
    probes = [Probe("IUV_in", "IUV", 0.0), Probe("IUV", "IUV", MIDPOINT), Probe("LPV", "LPV", MIDPOINT),
              Probe("DVout", f"DV{DV_SEGMENTS}", 1.0)]
    for k, frac in enumerate(SAMPLE_SECTIONS):
        probes.append(Probe(f"DVin{k + 1}", "DV1", frac))
    if case.uv_model == "cord":
        probes.append(Probe("cord_in", "cord", 0.0))
    probes += [Probe(f"mid_{v.name}", v.name, MIDPOINT) for v in vessels]
    return tuple(probes)


def _solver_options(case: FetalCase, p_mean: dict[str, float], p_init: float | None = None) -> SolverOptions:
    """Periodic run to ``tolerance_mmHg``, starting from ``p_init`` (default: the mean of the estimated
    pressures)."""
    if p_init is None:
        p_init = float(np.mean(list(p_mean.values()))) if p_mean else case.P0_HeR_mmHg * MMHG
    return SolverOptions(cfl=CFL, period=case.period_s, cycles=case.max_cycles,
                         tolerance=case.tolerance_mmHg * MMHG, initial_pressure=float(p_init))


@dataclass(frozen=True)
class MeanBalance:
    """The cycle-mean state of the network's lumped circuit (SI): the mean transmural pressure at each
    vessel's midpoint (``p``), the DV and LPV flows, the UV pressure at the IUV inlet and the HeR
    Windkessel's capacitor pressure."""

    p: dict
    q_dv: float
    q_lpv: float
    p_uv: float
    p_her_c: float


def _cone_resistance(spec: VesselSpec, viscosity: float) -> float:
    """Viscous resistance of a vessel (Pa s/m^3): Eq. 9.12b's friction 2 pi (gamma + 2) mu / A^2
    integrated over a cone of diameters d_in -> d_out (closed form)."""
    gamma = profile_exponent(spec.h) or 0.0  # h < 1 for every vessel (check_case)
    d0, d1, L = spec.d_in, spec.d_out, spec.length
    if abs(d1 - d0) < 1e-12 * d0:
        integral = L / (np.pi * d0 ** 2 / 4.0) ** 2
    else:
        integral = 16.0 / np.pi ** 2 * L * (d0 ** -3 - d1 ** -3) / (3.0 * (d1 - d0))
    return 2.0 * np.pi * (gamma + 2.0) * viscosity * integral


@lru_cache(maxsize=64)
def _law_table(law_key: tuple) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A/A0, p, dp/d(A/A0)) of a tube law over the range :func:`reference_area` inverts."""
    law = tube_law(law_key)
    x = np.linspace(*AREA_RATIO_RANGE, AREA_RATIO_POINTS)
    return x, law.pressure(x, 1.0), law.dp_dA(x, 1.0)


def end_impedance(spec: VesselSpec, p: float, density: float) -> float:
    """rho c / A at the outlet of ``spec`` at its target diameter and transmural pressure ``p`` (Pa),
    Eq. 8.16, with Bramwell-Hill's c^2 = (A / rho) dp/dA of the vessel's own tube law."""
    x, pt, dp = _law_table(spec.law_key)
    ratio = float(np.interp(p, pt, x))  # A/A0 at p
    c = float(np.sqrt(ratio * np.interp(ratio, x, dp) / density))
    return density * c / (np.pi * spec.d_out ** 2 / 4.0)


def _end_pressure(spec: VesselSpec, p_res: float, rc: float, q: float, density: float) -> float:
    """The mean pressure at a matched Windkessel end: the fixed point of p = p_res + q (Rc + Zc(p))."""
    p = p_res
    for _ in range(END_ITERATIONS):
        new = p_res + q * (rc + end_impedance(spec, p, density))
        if abs(new - p) < END_TOL_PA:
            return new
        p = new
    raise ConvergenceError(f"fetal mean-flow balance: the end pressure of {spec.name} did not settle in "
                           f"{END_ITERATIONS} iterations (change {abs(new - p):.3g} Pa)",
                           iterations=END_ITERATIONS, residual=abs(new - p))


def mean_balance(case: FetalCase) -> MeanBalance:
    """The network's cycle-mean state from its lumped circuit, before any run (the first estimate).

    Each outlet path is its vessels' viscous resistance in series with the matched Windkessel end
    (p_end = P0 + (Rc + Zc(p_end)) Q, Eqs. 8.14, 8.16) to its reservoir (the cycle mean of P0W(t),
    Eq. 8.22, for the DV; P0_HeR for the LPV); the split of Q0 (Eq. 8.21) is the one that gives both
    paths the same junction pressure (bisection). Convective and kinetic terms are left out (the
    run corrects them). The HeR capacitor's mean pressure is P0_HeR + Rc_HeR Q_LPV.
    """
    specs = {s.name: s for s in vessel_specs(case)}
    rho, mu = case.density_kg_m3, case.viscosity_cP * CP
    dv = [specs[f"DV{k + 1}"] for k in range(DV_SEGMENTS)]
    r_dv = [_cone_resistance(s, mu) for s in dv]
    r_lpv = _cone_resistance(specs["LPV"], mu)
    r_iuv = _cone_resistance(specs["IUV"], mu)
    forcing = case.ivc_forcing()
    p_ivc = float(np.mean(forcing(np.linspace(0.0, case.period_s, 400, endpoint=False))))
    p_her = case.P0_HeR_mmHg * MMHG
    rc_ivc, rc_her = case.Rc_IVC_mmHg_s_ml * MMHG_S_PER_ML, case.Rc_HeR_mmHg_s_ml * MMHG_S_PER_ML
    q0 = case.Q0_ml_min * ML_PER_MIN

    def junction(q_dv):
        """(junction pressure along the DV path, along the LPV path) for a DV flow q_dv."""
        p_dv = _end_pressure(dv[-1], p_ivc, rc_ivc, q_dv, rho) + sum(r_dv) * q_dv
        p_lpv = _end_pressure(specs["LPV"], p_her, rc_her, q0 - q_dv, rho) + r_lpv * (q0 - q_dv)
        return p_dv, p_lpv

    lo, hi = 0.0, q0  # the DV path's junction pressure rises with q_dv, the LPV path's falls
    for _ in range(BALANCE_STEPS):
        mid = 0.5 * (lo + hi)
        p_dv, p_lpv = junction(mid)
        lo, hi = (mid, hi) if p_dv < p_lpv else (lo, mid)
    q_dv = 0.5 * (lo + hi)
    q_lpv = q0 - q_dv
    p_j = junction(q_dv)[0]
    p = {"IUV": p_j + 0.5 * r_iuv * q0, "LPV": p_j - 0.5 * r_lpv * q_lpv}
    upstream = 0.0
    for s, r in zip(dv, r_dv):
        p[s.name] = p_j - (upstream + 0.5 * r) * q_dv  # each segment's midpoint
        upstream += r
    p_uv = p_j + r_iuv * q0
    if case.uv_model == "cord":  # the cord carries Q_UV to the umbilicus, the HeL branch takes Q_HeL off
        p["cord"] = p_uv + 0.5 * _cone_resistance(specs["cord"], mu) * case.Q_UV_ml_min * ML_PER_MIN
        p["HeL"] = p_uv - 0.5 * _cone_resistance(specs["HeL"], mu) * case.Q_HeL_ml_min * ML_PER_MIN
    return MeanBalance(p, q_dv, q_lpv, p_uv, p_her + rc_her * q_lpv)


def first_estimate(case: FetalCase) -> dict[str, float]:
    """Mean transmural pressures before any run (Pa, at each vessel's midpoint): :func:`mean_balance`."""
    return mean_balance(case).p


def initial_pressure(case: FetalCase, q_lpv: float, p_uv: float) -> float:
    """The uniform initial pressure of a run (Pa), which every vessel and lumped store starts from.

    The slowest part of the network is the HeR Windkessel: its capacitor (C_HeR, 3 ml/mmHg) discharges
    through Rc_HeR in parallel with the rest of the circuit, time constant several seconds once Rc_HeR
    is calibrated (about 17 periods at 3.5 mmHg s/ml), so a run reaches its periodic state soonest when
    that capacitor starts at its cycle-mean pressure P0_HeR + Rc_HeR Q_LPV (its mean inflow leaves
    through Rc_HeR). The UV compartment, charged from the same start, sends part of its excess into it:
    its mean pressure ``p_uv`` enters with the weight :data:`UV_WEIGHT` x C_UV (a choice, measured on
    the reference case with Rc_HeR 3.5 mmHg s/ml: 56, 37 and 17 cycles to the periodic state for the
    weights 0, 1 and 2, 56 for 4). The periodic state does not depend on it, up to what the periodicity
    tolerance leaves of the slow decay: 1e-3 mmHg per cycle leaves about 0.02 mmHg (split +/- 0.001
    there, against a 1e-5 mmHg run).
    """
    c_her = case.C_HeR_ml_mmHg
    p_her_c = case.P0_HeR_mmHg * MMHG + case.Rc_HeR_mmHg_s_ml * MMHG_S_PER_ML * q_lpv
    w = UV_WEIGHT * case.C_UV_ml_mmHg  # the same weight for the cord (measured: 38 + 42 cycles, 0: 50 + 48)
    return (c_her * p_her_c + w * p_uv) / (c_her + w)
