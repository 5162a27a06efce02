"""The 1D network of the fetal venous return, built from a :class:`~venosus.fetal.case.FetalCase`.

Topology (SI units inside)::

    UV compartment (Eq. 8.15) --> IUV --+--> DV1 -> ... -> DV6 --> IVC 3WK (Eq. 8.14, P0W(t) Eq. 8.22)
    [or: cord (1D, UV&WJ wall) + HeL sink]  +--> LPV --------------> HeR 3WK (Eq. 8.14)

- Wall laws come from the tube mechanics of :mod:`venosus.wall` with the Table 8.2 materials
  (isotropic exponential, Eq. 8.12), the D/H ratios of Sec. 8.2.2 and the axial pre-stretch
  1 + dL/L of the initialisation (Sec. 8.2.2). The DV is an isthmus cylinder of D_DVin over the
  2 mm Doppler sample volume (Table 8.4's D_DVin is that volume's mean diameter), then a cone of
  five segments to D_DVout whose D/H runs from the isthmus value (6) to the outlet value (18) at the
  segment midpoints (a tube law depends on D/H only, not on size).
- Unloaded reference areas are *calibrated*: the Table 8.4 diameters are time-averaged loaded
  diameters, so A0 of each vessel is chosen so that the law gives the target diameter at the vessel's
  mean transmural pressure (estimated, then corrected from a run; :func:`calibrated_network`).
- The series resistance of each 3WK and the compartment's Zc are the end's characteristic
  impedance rho c(p)/A at every step (Eq. 8.16).
- Velocity profile per vessel: the power law (Eq. 9.4) whose h = gamma/(gamma+2) equals the vessel's
  velocity-profile coefficient (IUV h_IUV, LPV h_LPV, the whole DV h_DVin), so that friction,
  momentum flux and Vmax = Vmean/h agree there. At the DV outlet the thesis' h = 0.34 describes a
  skewed 3D jet that no axisymmetric profile represents: h_DVout only converts the outlet's mean
  velocity to Vmax.
- ``uv_model: cord`` replaces the compartment by a 1D umbilical-cord vein with the chapter 7 UV&WJ
  fiber-dispersion wall (Table 7.1 mean parameters) fed with the full placental flow Q_UV, and the
  left-lobe flow Q_HeL leaves through a sink branch at the umbilicus (the minor veins along the IUV,
  lumped at its inlet).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from venosus.fetal.case import FetalCase
from venosus.lumped import UVCompartment, Windkessel3
from venosus.units import ML_PER_MIN, ML_PER_MMHG, MMHG, MMHG_S_PER_ML
from venosus.oned import boundaries as bc
from venosus.oned.network import Blood, End, Network, Probe, SolverOptions, Vessel
from venosus.oned.signals import Constant, PeriodicTable

P_TABLE_MAX = 30.0 * MMHG   #: tabulated wall laws cover 0..30 mmHg transmural (linear beyond)
SAMPLE_VOLUME = 2e-3        #: DV-inlet sample volume, three sections over 2 mm (Sec. 8.2.2)
DV_SEGMENTS = 6


@dataclass(frozen=True)
class VesselSpec:
    name: str
    length: float          # m
    d_in: float            # target loaded diameter at the inlet (m)
    d_out: float
    law_key: tuple         # (material, c1, k1, k2, D/H, lambda_z) of the tube law
    h: float               # velocity-profile coefficient


@lru_cache(maxsize=64)
def tube_law(law_key: tuple):
    """Tabulated p(A/A0) law of a thick-walled tube (chapter 6/7 mechanics), cached by parameters."""
    from venosus.wall.materials import IsoExp
    from venosus.wall.pressure_area import tabulated_law
    from venosus.wall.tube import TubeGeometry

    kind, c1, k1, k2, dh, lam = law_key
    if kind == "iso-exp":
        material = IsoExp.from_ck(c1, k1, k2)
        geom = TubeGeometry.from_ratio(1e-3, dh / 2.0)  # unit inner radius; Ri/H = (D/H)/2
    else:
        material = cord_material()
        geom = cord_geometry()
    return tabulated_law(material, geom, lam, (0.0, P_TABLE_MAX), n=81,
                         source=f"venosus.wall {kind} D/H={dh:g} lambda_z={lam:.3f}").tabulated


def cord_material():
    """UV&WJ fiber-dispersion wall: mean of the Table 7.1 specimens (beta = 10 deg, N = 180)."""
    from venosus.wall.models import make_material

    return make_material("fiber", {"c1": 0.4614e3, "k1": 2.715e3, "k2": 6.93, "alpha_deg": 4.79,
                                   "beta_deg": 10.0}, source="Table 7.1 mean")


def cord_geometry():
    from venosus.wall.tube import TubeGeometry

    return TubeGeometry.from_wall_area(1.41e-3, 38.2e-6)  # Table 7.1 means of Ri and A0


def vessel_specs(case: FetalCase) -> list[VesselSpec]:
    mm = 1e-3
    iuv_law = ("iso-exp", case.c1_IUV_Pa, case.k1_IUV_Pa, case.k2_IUV)
    dv_law = ("iso-exp", case.c1_DV_Pa, case.k1_DV_Pa, case.k2_DV)
    lam_iuv = 1.0 + case.dL_IUV_mm / case.L_IUV_mm
    lam_dv = 1.0 + case.dL_DV_mm / case.L_DV_mm
    lam_lpv = 1.0 + case.dL_LPV_mm / case.L_LPV_mm
    specs = [VesselSpec("IUV", case.L_IUV_mm * mm, case.D_IUV_mm * mm, case.D_IUV_mm * mm,
                        iuv_law + (case.DH_IUV, round(lam_iuv, 6)), case.h_IUV),
             VesselSpec("LPV", case.L_LPV_mm * mm, case.D_LPV_mm * mm, case.D_LPV_mm * mm,
                        iuv_law + (case.DH_LPV, round(lam_lpv, 6)), case.h_LPV)]
    # D_DVin is the mean over the 2 mm Doppler sample volume at the DV inlet (Sec. 8.2.2): the first
    # segment is the isthmus, a cylinder of D_DVin over the sample volume (at most 40 % of the DV);
    # the remaining segments make a cone from D_DVin to D_DVout (after Mavrides et al.: narrow
    # isthmus, then a gradual widening), with D/H running from the isthmus to the outlet value.
    L_dv = case.L_DV_mm * mm
    L_isth = min(SAMPLE_VOLUME, 0.4 * L_dv)
    specs.append(VesselSpec("DV1", L_isth, case.D_DVin_mm * mm, case.D_DVin_mm * mm,
                            dv_law + (case.DH_DVin, round(lam_dv, 6)), case.h_DVin))
    n_cone = DV_SEGMENTS - 1
    for k in range(n_cone):
        f0, f1 = k / n_cone, (k + 1) / n_cone
        d0 = case.D_DVin_mm + (case.D_DVout_mm - case.D_DVin_mm) * f0
        d1 = case.D_DVin_mm + (case.D_DVout_mm - case.D_DVin_mm) * f1
        dh = case.DH_DVin + (case.DH_DVout - case.DH_DVin) * 0.5 * (f0 + f1)
        specs.append(VesselSpec(f"DV{k + 2}", (L_dv - L_isth) / n_cone, d0 * mm, d1 * mm,
                                dv_law + (round(dh, 6), round(lam_dv, 6)), case.h_DVin))
    if case.uv_model == "cord":
        specs.append(VesselSpec("cord", case.cord_length_mm * mm, case.D_IUV_mm * mm, case.D_IUV_mm * mm,
                                ("cord", 0, 0, 0, 0, 1.0), 0.5))
        # the minor veins to the left lobe, lumped into one short branch as wide as the IUV
        specs.append(VesselSpec("HeL", 10 * mm, case.D_IUV_mm * mm, case.D_IUV_mm * mm,
                                iuv_law + (case.DH_IUV, 1.0), 0.5))
    return specs


def reference_area(law, d_loaded: float, p_mean: float) -> float:
    """Unloaded (zero transmural pressure) area whose loaded area at p_mean has diameter d_loaded."""
    from venosus.errors import InputError

    A_target = np.pi * d_loaded ** 2 / 4.0
    x = np.linspace(0.3, 12.0, 4000)
    p = law.pressure(x, 1.0)
    if not p[0] <= p_mean <= p[-1]:
        raise InputError(f"wall law {law.source}: mean transmural pressure {p_mean / MMHG:.3g} mmHg is "
                         f"outside the range {p[0] / MMHG:.3g}..{p[-1] / MMHG:.3g} mmHg of the table "
                         f"(A/A0 = 0.3..12) used to calibrate the unloaded diameter")
    ratio = float(np.interp(p_mean, p, x))
    return A_target / ratio


def build_network(case: FetalCase, p_mean: dict[str, float]) -> tuple[Network, SolverOptions]:
    """The network for given mean transmural pressures per vessel (Pa) used for calibration."""
    specs = vessel_specs(case)
    rho = case.density_kg_m3
    blood = Blood(rho, case.viscosity_cP * 1e-3, 2.0)
    vessels = []
    for s in specs:
        law = tube_law(s.law_key)
        pm = p_mean.get(s.name, case.P0_HeR_mmHg * MMHG)
        a_in = reference_area(law, s.d_in, pm)
        a_out = reference_area(law, s.d_out, pm)
        per_mm = case.nodes_per_mm if s.name != "cord" else 0.5
        nodes = max(9, int(round(s.length * 1e3 * per_mm)) + 1)
        gamma = 2.0 * s.h / (1.0 - s.h) if s.h < 1.0 else None
        vessels.append(Vessel(s.name, s.length, nodes, a_in, a_out, law, 0.0, gamma, True))
    forcing = case.ivc_forcing()
    p_ivc = PeriodicTable(*(tuple(float(x) for x in a) for a in forcing.samples()), forcing.period)
    ivc = Windkessel3(R1=0.0, R2=case.Rc_IVC_mmHg_s_ml * MMHG_S_PER_ML, C=case.C_IVC_ml_mmHg * ML_PER_MMHG)
    her = Windkessel3(R1=0.0, R2=case.Rc_HeR_mmHg_s_ml * MMHG_S_PER_ML, C=case.C_HeR_ml_mmHg * ML_PER_MMHG)
    last_dv = f"DV{DV_SEGMENTS}"
    boundaries = [(End(last_dv, "outlet"), bc.WindkesselEnd(ivc, p_ivc, matched=True)),
                  (End("LPV", "outlet"), bc.WindkesselEnd(her, Constant(case.P0_HeR_mmHg * MMHG), matched=True))]
    junctions = [(End("IUV", "outlet"), End("DV1", "inlet"), End("LPV", "inlet"))]
    junctions += [(End(f"DV{k}", "outlet"), End(f"DV{k + 1}", "inlet")) for k in range(1, DV_SEGMENTS)]
    if case.uv_model == "cord":
        boundaries.append((End("cord", "inlet"), bc.Inflow(Constant(case.Q_UV_ml_min * ML_PER_MIN), 1.0)))
        boundaries.append((End("HeL", "outlet"), bc.Inflow(Constant(-case.Q_HeL_ml_min * ML_PER_MIN), 1.0)))
        junctions.append((End("cord", "outlet"), End("IUV", "inlet"), End("HeL", "inlet")))
    else:
        q0 = case.Q0_ml_min * ML_PER_MIN
        uv = UVCompartment(C=case.C_UV_ml_mmHg * ML_PER_MMHG, Zc=0.0, Q0=q0)
        boundaries.append((End("IUV", "inlet"), bc.CompartmentEnd(uv, Constant(q0), matched=True)))
    probes = [Probe("IUV_in", "IUV", 0.0), Probe("IUV", "IUV", 0.5), Probe("LPV", "LPV", 0.5),
              Probe("DVout", last_dv, 1.0)]
    for k, frac in enumerate((0.0, 0.5, 1.0)):  # three sections over the sample volume (the isthmus)
        probes.append(Probe(f"DVin{k + 1}", "DV1", frac))
    if case.uv_model == "cord":
        probes.append(Probe("cord_in", "cord", 0.0))
    probes += [Probe(f"mid_{v.name}", v.name, 0.5) for v in vessels]  # for the calibration
    net = Network(blood, tuple(vessels), tuple(junctions), tuple(boundaries), tuple(probes),
                  f"fetal case '{case.name}'").validate()
    opts = SolverOptions(cfl=0.9, period=case.period_s, cycles=case.max_cycles,
                         tolerance=case.tolerance_mmHg * MMHG,
                         initial_pressure=float(np.mean(list(p_mean.values()))) if p_mean else
                         case.P0_HeR_mmHg * MMHG)
    return net, opts


def first_estimate(case: FetalCase) -> dict[str, float]:
    """Mean transmural pressures before any run: the liver side at P0_HeR, the DV from there to IVC."""
    p_iuv = (case.P0_HeR_mmHg + 0.2) * MMHG
    p_ivc = (case.P0_IVC_mmHg + 0.35 * case.PA_IVC_mmHg) * MMHG
    est = {"IUV": p_iuv, "LPV": p_iuv, "cord": p_iuv, "HeL": p_iuv}
    for k in range(DV_SEGMENTS):
        f = (k + 0.5) / DV_SEGMENTS
        est[f"DV{k + 1}"] = p_iuv + (p_ivc - p_iuv) * f  # a rough guess: the calibration corrects it
    return est
