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
  mean transmural pressure (:func:`first_estimate`, then corrected from a run by
  :func:`venosus.fetal.run.run_case`).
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

import numpy as np

from venosus.fetal.case import FetalCase
from venosus.fetal.tube_laws import P_TABLE_MAX, cord_geometry, cord_material, reference_area, tube_law
from venosus.fetal.vessels import DV_SEGMENTS, SAMPLE_VOLUME, VesselSpec, vessel_specs
from venosus.lumped import UVCompartment, Windkessel3
from venosus.units import CP, ML_PER_MIN, ML_PER_MMHG, MM, MMHG, MMHG_S_PER_ML
from venosus.oned import boundaries as bc
from venosus.oned.network import Blood, End, Network, Probe, SolverOptions, Vessel
from venosus.oned.signals import Constant, PeriodicTable

__all__ = ["CFL", "CORD_NODES_PER_MM", "DV_SEGMENTS", "MIN_NODES", "P_TABLE_MAX", "SAMPLE_VOLUME", "VesselSpec",
           "build_network", "cord_geometry", "cord_material", "first_estimate", "profile_exponent",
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
#: first estimate of the mean transmural pressures: the liver side this far above P0_HeR (mmHg), the
#: DV outlet at P0_IVC plus this fraction of PA_IVC; rough guesses (choices) that the calibration
#: of :func:`venosus.fetal.run.run_case` corrects
IUV_ABOVE_HER_MMHG = 0.2
IVC_FRACTION_OF_PA = 0.35


def profile_exponent(h: float) -> float | None:
    """The power-law exponent gamma of Eq. 9.4 whose profile has Vmean/Vmax = h.

    Eq. 9.4, phi(r) = (gamma + 2)/gamma [1 - (r/R)^gamma], peaks at (gamma + 2)/gamma, so
    h = gamma / (gamma + 2) and gamma = 2 h / (1 - h); h = 1 is the flat profile (None).
    """
    return 2.0 * h / (1.0 - h) if h < 1.0 else None


def build_network(case: FetalCase, p_mean: dict[str, float]) -> tuple[Network, SolverOptions]:
    """The network for given mean transmural pressures per vessel (Pa) used for calibration."""
    blood = Blood(case.density_kg_m3, case.viscosity_cP * CP, POISEUILLE_GAMMA)
    vessels = tuple(_vessel(case, s, p_mean) for s in vessel_specs(case))
    net = Network(blood, vessels, _junctions(case), _boundaries(case), _probes(case, vessels),
                  f"fetal case '{case.name}'").validate()
    return net, _solver_options(case, p_mean)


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


def _solver_options(case: FetalCase, p_mean: dict[str, float]) -> SolverOptions:
    """Periodic run to ``tolerance_mmHg``, starting from the mean of the estimated pressures."""
    return SolverOptions(cfl=CFL, period=case.period_s, cycles=case.max_cycles,
                         tolerance=case.tolerance_mmHg * MMHG,
                         initial_pressure=float(np.mean(list(p_mean.values()))) if p_mean else
                         case.P0_HeR_mmHg * MMHG)


def first_estimate(case: FetalCase) -> dict[str, float]:
    """Mean transmural pressures before any run: the liver side at P0_HeR, the DV from there to IVC."""
    p_iuv = (case.P0_HeR_mmHg + IUV_ABOVE_HER_MMHG) * MMHG
    p_ivc = (case.P0_IVC_mmHg + IVC_FRACTION_OF_PA * case.PA_IVC_mmHg) * MMHG
    est = {"IUV": p_iuv, "LPV": p_iuv, "cord": p_iuv, "HeL": p_iuv}
    for k in range(DV_SEGMENTS):
        f = (k + 0.5) / DV_SEGMENTS  # segment midpoints
        est[f"DV{k + 1}"] = p_iuv + (p_ivc - p_iuv) * f  # a rough guess: the calibration corrects it
    return est
