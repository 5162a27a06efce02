"""The lumped ends of the bifurcation (Sec. 8.2.2, Table 8.3) with the impedance Zc = rho c(P*)/A**.

* Gamma_IUV: the UV compartment (Eqs. 8.15, 8.24), compliance of Table 8.3, placental inflow
  ``Q0`` (Eq. 8.21);
* Gamma_LPV: the HeR three-element Windkessel (Eqs. 8.14, 8.23), reservoir ``P0,HeR``;
* Gamma_DV: the IVC Windkessel, reservoir ``P0W,IVC(t) = P0,IVC + PA PW(t)`` (Eq. 8.22,
  :class:`venosus.lumped.forcing.IVCForcing`: the 1D model's forcing, with its optional waveform file
  and raised A wave).

All presets come from :mod:`venosus.lumped.presets`, the numbers from :mod:`venosus.thesis`. The series element of each block is the
characteristic impedance of its face, ``Zc* = rho c(P*) / A**`` (Eqs. 8.16, 8.25), re-evaluated every
nonlinear iteration from the face's mean pressure ``P*`` and area ``A**``. The wave speed ``c(P)``
comes from the wall-mechanics tube model (:func:`venosus.wall.pressure_area.wave_speed`, Bramwell-Hill)
with the Table 8.2 materials -- the isotropic exponential energy of Eq. 8.12, ``c1, k1, k2`` of the
LPV/IUV for Gamma_IUV and Gamma_LPV and of the DV for Gamma_DV -- on an unloaded tube whose inner
radius is the face radius and whose thickness follows the D/H ratios of Sec. 8.2.2 (IUV, LPV, DV
outlet), with no axial pre-stretch (lambda_z = 1). These tube choices are documented
assumptions (the thesis took c(P) from a static analysis of its own solid, Fig. 8.5). It is
tabulated once on 0.25-20 mmHg and interpolated (held constant outside). A constant wave speed can
be given instead (``wave_speed_m_s``).

Initialisation (Sec. 8.2.2: "ramping up boundary values" from zero load). The constant parts of the
boundary values are ramped smoothly from zero over ``t_ramp`` (:func:`venosus.lumped.forcing.ramp`):
the placental inflow Q0, the HeR reservoir P0,HeR and the IVC reservoir at the *cycle mean* of P0W(t)
(Eq. 8.22, :func:`cycle_mean` of the :class:`~venosus.lumped.forcing.IVCForcing`; with the built-in
PW, P0 + 0.354 PA, 2.46 mmHg for case 2). Starting the compliances empty would not reach the
physiological state in three cycles: the HeR compliance (3 ml/mmHg) and the UV compliance must be
filled through the model's small resistances, a time scale of seconds (measured: the IUV pressure
was still 2.6 mmHg and the LPV flow reversed 0.48 s after the start). So during the ramp every
compliance is scaled by :data:`RAMP_COMPLIANCE_FACTOR`, which makes the blocks quasi-static (the UV
compartment delivers its inflow, the Windkessels act as R1 + R2); their states then carry the
steady cycle-mean values into the cycles, where the Table 8.3 compliances apply (:func:`release`). At
``t_ramp`` the pulsation P0W - mean starts from that state, in the phase ``t - t_ramp`` of the
cardiac cycles (:class:`IVCReservoir`), at once (``t_blend = 0``).

Measured (``venosus dv cfd --case 2 --grid 1``, 3 cycles, mean IUV inflow of cycles 1 / 2 / 3 against
Q0 = 96.7 ml/min; docs/threed.md):

* the earlier initialisation ramped into the pulsation, ``ramp(t) P0W(t - t_ramp)``, and ended the
  ramp at PW(0) = 0.646 instead of the mean 0.354: compliances about 0.9 mmHg high, 103.16 / 101.13 /
  99.81 ml/min (+3.2 % in cycle 3, changing by -1.3 % from cycle 2);
* the cycle-mean ramp with the hard switch: 97.55 / 96.89 / 96.83 ml/min (+0.14 %; change from
  cycle 2 at most 0.07 %, Q_LPV);
* the pulsating part blended in over 0.1 s (``t_blend``): 97.64 / 96.86 / 96.81 ml/min (+0.12 %).
  The first cycle's excess is the same with and without the blend: it is the settling of the slow
  UV and HeR compliances into the pulsating state (whose mean differs slightly from the steady state
  at the mean forcing), not a transient of the switch, so the switch stays hard. A lumped model of
  the same ends joined by resistances gives the same picture (+3.3 % / +0.04 % / +0.02 % in cycle 3).
* The switch must not come a step early: the solver's time after 40 steps of 5 ms is 0.2 + 1e-16 s,
  and starting the pulsation at that last ramp step (compliances still quasi-static) charged them to
  PW(0) again (+1.65 % in cycle 3); hence :data:`TIME_TOLERANCE_S`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from venosus import lumped
from venosus.errors import InputError
from venosus.lumped import presets
from venosus.lumped.forcing import IVCForcing, ramp
from venosus.lumped.wave_speed import read_tables
from venosus.thesis import INPUTS
from venosus.threed.coupling import LumpedEnd
from venosus.units import ML_PER_MIN, MMHG, MMHG_S_PER_ML

#: face -> (Table 8.2 material, D/H of Sec. 8.2.2)
FACE_WALL = {"IUV": ("LPV_IUV", INPUTS.DH_IUV), "LPV": ("LPV_IUV", INPUTS.DH_LPV), "DV": ("DV", INPUTS.DH_DVout)}
#: pressures (mmHg) of the c(P) table: a choice covering the physiological 0.25-20 mmHg range
P_TABLE_MMHG = np.linspace(0.25, 20.0, 80)
#: compliance scale during the ramp (a choice: makes the blocks quasi-static; see the docstring)
RAMP_COMPLIANCE_FACTOR = 1e-3
#: times within this of the end of the ramp count as the ramp (a choice: far above the rounding of the
#: summed time steps, ~1e-16 s per step, which put t = 40 x 5 ms at 0.2 + 1e-16 s; far below a step)
TIME_TOLERANCE_S = 1e-9


@dataclass(frozen=True)
class EndsConfig:
    PA_IVC_mmHg: float = 3.0             # IVC pulsation amplitude (thesis: Table 8.4 case 2; cfd sets the case's)
    Q0_ml_min: float = INPUTS.Q0_ml_min
    P0_IVC_mmHg: float = INPUTS.P0_IVC_mmHg
    P0_HeR_mmHg: float = INPUTS.P0_HeR_mmHg
    A_wave_extra_mmHg: float = 0.0       # raised end-diastolic pressure: extra A-wave height
    ivc_waveform: str = ""               # CSV table t_over_T,PW replacing the built-in PW (Eq. 8.22)
    period: float = INPUTS.period_s
    t_ramp: float = 0.2                  # s, initialisation (a choice; the thesis gives no length)
    t_blend: float = 0.0                 # s, blend of the IVC pulsation after the ramp (a choice: 0, a hard
                                         # switch; a blend measured no better, see the docstring)
    wave_speed_m_s: float | None = None  # None: tube model of the Table 8.2 materials
    wave_speed_table: str = ""           # folder of 'dv wall-static' tables: Zc(P) of the static analysis
    Rc_HeR_mmHg_s_ml: float | None = None  # None: Table 8.3; else a calibrated value (venosus.threed.calibration)
    rho: float = INPUTS.density_kg_m3

    def ivc_forcing(self) -> IVCForcing:
        """P0W(t) of Eq. 8.22 (SI), in the phase of the cardiac cycles (t = 0 at their start)."""
        return IVCForcing(self.P0_IVC_mmHg * MMHG, self.PA_IVC_mmHg * MMHG, self.period,
                          self.A_wave_extra_mmHg * MMHG, self.ivc_waveform)

    def __post_init__(self):
        if self.wave_speed_m_s is not None and not self.wave_speed_m_s > 0:
            raise InputError(f"wave speed {self.wave_speed_m_s!r} m/s: expected > 0")
        if self.wave_speed_m_s is not None and self.wave_speed_table:
            raise InputError("give a constant wave speed or a wave-speed table folder, not both")
        if self.Rc_HeR_mmHg_s_ml is not None and not self.Rc_HeR_mmHg_s_ml > 0:
            raise InputError(f"Rc_HeR = {self.Rc_HeR_mmHg_s_ml!r} mmHg s/ml: expected > 0")
        if not self.period > 0 or self.t_ramp < 0 or self.t_blend < 0:
            raise InputError("period must be > 0, t_ramp >= 0 and t_blend >= 0")


def cycle_mean(forcing: IVCForcing) -> float:
    """Cycle mean of ``forcing`` (Pa): the exact mean of its periodic linear interpolation, i.e. the
    trapezoidal rule over its samples closed by the first one at ``t = period``."""
    ts, p = forcing.samples()
    t, y = np.append(ts, forcing.period), np.append(p, p[0])
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)) / forcing.period)


class IVCReservoir:
    """``P0W`` at the DV face during and after the initialisation (SI, callable in t):

    ``ramp(t) Pbar + w(t - t_ramp) (P0W(t - t_ramp) - Pbar)`` with ``Pbar`` the :func:`cycle_mean` of
    Eq. 8.22 and ``w`` 0 up to the end of the ramp, then :func:`ramp` over ``t_blend`` (1 at once for
    ``t_blend = 0``): the constant part ramps with the other boundary values, the pulsation starts
    from the cycle-mean state in the phase of the cardiac cycles (t - t_ramp)."""

    def __init__(self, p0w: IVCForcing, t_ramp: float, t_blend: float):
        self.p0w, self.t_ramp, self.t_blend = p0w, t_ramp, t_blend
        self.mean = cycle_mean(p0w)

    def weight(self, t: float) -> float:
        """The weight of the pulsating part at ``t``."""
        tau = t - self.t_ramp
        return 0.0 if tau <= TIME_TOLERANCE_S else float(ramp(tau, self.t_blend))

    def __call__(self, t: float) -> float:
        w = self.weight(t)
        pulse = w * (float(self.p0w(t - self.t_ramp)) - self.mean) if w > 0 else 0.0
        return float(ramp(t, self.t_ramp)) * self.mean + pulse


def wave_speed_table(face: str, radius_m: float) -> np.ndarray:
    """Bramwell-Hill c (m/s) at :data:`P_TABLE_MMHG` for the tube model of ``face``."""
    from venosus.wall.materials import IsoExp
    from venosus.wall.pressure_area import wave_speed
    from venosus.wall.tube import TubeGeometry

    mat, d_over_h = FACE_WALL[face]
    m = INPUTS.material(mat)
    tube = TubeGeometry.from_thickness(radius_m, 2 * radius_m / d_over_h)
    return np.asarray(wave_speed(IsoExp.from_ck(m.c1_Pa, m.k1_Pa, m.k2), tube, 1.0, P_TABLE_MMHG * MMHG), float)


class Impedance:
    """``Zc(P, A) = rho c(P) / A`` for one face (callable as ``LumpedEnd.zc``).

    ``c_table`` is a constant or c at :data:`P_TABLE_MMHG`; ``table`` a
    :class:`venosus.lumped.wave_speed.WaveSpeedTable` of the static analysis, whose own lumen area
    ``A(P)`` then replaces the rigid face's ``A``: ``Zc(P) = rho c(P) / A(P)``, the curve of Fig. 8.5 (the
    area the pressurised wall has, as the FSI model's ``A**`` would be)."""

    def __init__(self, rho: float, c_table: np.ndarray | float | None = None, table=None):
        self.rho, self.table = rho, table
        self.c = None if table is not None else np.atleast_1d(np.asarray(c_table, float))

    def wave_speed(self, P: float) -> float:
        if self.table is not None:
            return self.table.wave_speed(P)
        if self.c.size == 1:
            return float(self.c[0])
        return float(np.interp(P / MMHG, P_TABLE_MMHG, self.c))

    def area(self, P: float, A: float) -> float:
        """The area Zc is evaluated with: the table's A(P), else the face's ``A``."""
        return A if self.table is None else float(np.interp(P, self.table.P, self.table.A))

    def __call__(self, P: float, A: float) -> float:
        return lumped.characteristic_impedance(self.rho, self.wave_speed(P), self.area(P, A))


def impedances(cfg: EndsConfig, radii_m: dict[str, float]) -> dict[str, Impedance]:
    """The :class:`Impedance` of each face of ``radii_m``: from ``cfg.wave_speed_table``'s tables, a
    constant ``cfg.wave_speed_m_s``, or the tube model of the face (:func:`wave_speed_table`)."""
    tables = read_tables(cfg.wave_speed_table) if cfg.wave_speed_table else {}
    out = {}
    for face, r in radii_m.items():
        if face in tables:
            out[face] = Impedance(cfg.rho, table=tables[face])
        else:
            c = cfg.wave_speed_m_s if cfg.wave_speed_m_s is not None else wave_speed_table(face, r)
            out[face] = Impedance(cfg.rho, c)
    return out


def bifurcation_ends(cfg: EndsConfig, radii_m: dict[str, float], areas: dict[str, float]) -> dict[str, LumpedEnd]:
    """The three :class:`LumpedEnd` of the model, at rest (zero pressure and flow) at t = 0."""
    mm = MMHG
    zc = impedances(cfg, radii_m)
    z0 = {k: zc[k](0.0, areas[k]) for k in zc}

    def ramped(t):
        return ramp(t, cfg.t_ramp)

    uv = presets.uv_compartment(z0["IUV"], cfg.Q0_ml_min * ML_PER_MIN)
    her = presets.her_windkessel(z0["LPV"], cfg.P0_HeR_mmHg * mm)
    if cfg.Rc_HeR_mmHg_s_ml is not None:  # the reference-case calibration (venosus.threed.calibration)
        her = dataclasses.replace(her, R2=cfg.Rc_HeR_mmHg_s_ml * MMHG_S_PER_ML)
    ivc_wk = presets.ivc_windkessel(z0["DV"], cfg.P0_IVC_mmHg * mm)
    q0, p_her = uv.Q0, her.p_out
    p_ivc = IVCReservoir(cfg.ivc_forcing(), cfg.t_ramp, cfg.t_blend)

    ends = {
        "IUV": LumpedEnd(uv, lumped.UVCompartmentState(p=0.0, q=0.0, zc=z0["IUV"], q0=0.0),
                         forcing=lambda t: ramped(t) * q0, zc=zc["IUV"]),
        "LPV": LumpedEnd(her, her.state_at(0.0, 0.0, 0.0), forcing=lambda t: ramped(t) * p_her, zc=zc["LPV"]),
        "DV": LumpedEnd(ivc_wk, ivc_wk.state_at(0.0, 0.0, 0.0), forcing=p_ivc, zc=zc["DV"]),
    }
    for e, full in zip(ends.values(), (q0, p_her, p_ivc.mean)):
        e.physiological, e.full_load = e.block, full
        if cfg.t_ramp > 0:
            e.block = dataclasses.replace(e.block, C=e.block.C * RAMP_COMPLIANCE_FACTOR)
    return ends


def hold(ends: dict[str, LumpedEnd], fraction: float, uv_compliance_factor: float = RAMP_COMPLIANCE_FACTOR) -> None:
    """The load of a quasi-static start (:mod:`venosus.coupling.quasi_static`, ``dv fsi --start steady``):
    every block forced by ``fraction`` of its constant load at all times (the placental inflow Q0, the
    HeR reservoir P0,HeR, the IVC reservoir at the cycle mean of Eq. 8.22), the Windkessels with their
    compliance scaled by :data:`RAMP_COMPLIANCE_FACTOR` (quasi-static, as during the ramp), the UV
    compartment's by ``uv_compliance_factor``. Over a step dt its face law is ``P = a - (dt / C + Zc) Q``:
    a slope far steeper than the 3D domain's resistance makes the flow's interface Newton, with its
    lagged flow-pressure Jacobian, diverge (measured: C scaled by 1e-3 at steps of 100 s failed at 69 %
    load), so the caller keeps dt / C at the ramp's value (:meth:`venosus.threed.dv_fsi.DVFSI.quasi_static`).
    :func:`end_hold` undoes it."""
    for e in ends.values():
        if not hasattr(e, "run_forcing"):
            e.run_forcing = e.forcing
        value = float(fraction) * e.full_load
        e.forcing = lambda t, v=value: v
        uv = isinstance(e.physiological, lumped.UVCompartment)
        factor = uv_compliance_factor if uv else RAMP_COMPLIANCE_FACTOR
        e.block = dataclasses.replace(e.physiological, C=e.physiological.C * factor)


def end_hold(ends: dict[str, LumpedEnd]) -> None:
    """After :func:`hold`: the run's own forcing back; the compliances as the run's ramp leaves them
    (:func:`release` switches them to Table 8.3's)."""
    for e in ends.values():
        if hasattr(e, "run_forcing"):
            e.forcing = e.run_forcing
            del e.run_forcing


def release(ends: dict[str, LumpedEnd]) -> None:
    """End of the initialisation: switch every block to its Table 8.3 compliance."""
    for e in ends.values():
        e.block = e.physiological
