"""The parameters of a fetal venous-return case, in the clinical units of the thesis tables.

:class:`FetalCase` holds every input of the 36-week reference case (thesis Tables 8.1-8.4, case 2,
and Sec. 8.2.2); a scenario changes named fields. Field names carry their unit (``_mm``, ``_mmHg``,
``_ml_min``...); :mod:`venosus.fetal.network` converts them to SI when it builds the 1D model. The
defaults are read from :mod:`venosus.thesis`, except one: ``Rc_HeR_mmHg_s_ml``, the HeR Windkessel's
resistance, is the reference-case calibration of the lumped ends (Sec. 8.2.2, last paragraph of
"Lumped models"), the packaged file :data:`venosus.fetal.ends.REFERENCE` read once at import;
``ends_calibration`` names it. :meth:`FetalCase.with_ends` puts another calibration (``--ends FILE``)
or Table 8.3's raw value (:data:`venosus.fetal.ends.UNCALIBRATED`, ``--uncalibrated``) in its place.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, fields

from venosus.errors import InputError
from venosus.fetal.ends import REFERENCE as _ENDS
from venosus.fetal.ends import RC_HER_MAX, EndsCalibration
from venosus.io.schema import Section, check_number
from venosus.lumped.forcing import IVCForcing
from venosus.thesis import INPUTS as _T
from venosus.thesis import table_8_4_row
from venosus.units import MMHG

_CASE2 = table_8_4_row(2, "FSI")  # the reference case


@dataclass(frozen=True)
class FetalCase:
    """Inputs of the IUV / DV / LPV venous-return model (defaults: 36 weeks, Table 8.4 case 2)."""

    name: str = "reference 36 weeks (Table 8.4 case 2)"
    gestational_age_weeks: float = 36.0
    # flows (Sec. 8.2.2, Haugen et al.; Eq. 8.21)
    Q_UV_ml_min: float = _T.Q_UV_ml_min          # placental inflow
    Q_HeL_ml_min: float = _T.Q_HeL_ml_min        # to the left liver lobe through minor veins along the IUV
    # geometry (Table 8.1; time-averaged diameters of Table 8.4 case 2)
    L_IUV_mm: float = _T.L0_IUV_mm
    L_DV_mm: float = _T.L0_DV_mm
    L_LPV_mm: float = _T.L0_LPV_mm
    D_IUV_mm: float = _CASE2.inputs["D_IUV_mm"]
    D_DVin_mm: float = _CASE2.inputs["D_DVin_mm"]
    D_DVout_mm: float = _CASE2.inputs["D_DVout_mm"]
    D_LPV_mm: float = _CASE2.inputs["D_LPV_mm"]
    # wall: diameter-to-thickness ratios (Sec. 8.2.2), axial pre-stretch (Sec. 8.2.2), Table 8.2
    DH_IUV: float = _T.DH_IUV
    DH_DVin: float = _T.DH_DVin
    DH_DVout: float = _T.DH_DVout
    DH_LPV: float = _T.DH_LPV
    dL_IUV_mm: float = _T.dL_IUV_mm
    dL_DV_mm: float = _T.dL_DV_mm
    dL_LPV_mm: float = _T.dL_LPV_mm
    c1_IUV_Pa: float = _T.c1_LPV_IUV_Pa
    k1_IUV_Pa: float = _T.k1_LPV_IUV_Pa
    k2_IUV: float = _T.k2_LPV_IUV
    c1_DV_Pa: float = _T.c1_DV_Pa
    k1_DV_Pa: float = _T.k1_DV_Pa
    k2_DV: float = _T.k2_DV
    # lumped ends (Table 8.3, Sec. 8.2.2, Eq. 8.22); Rc_HeR: the reference-case calibration (venosus.fetal.ends)
    C_UV_ml_mmHg: float = _T.C_UV_ml_mmHg
    Rc_IVC_mmHg_s_ml: float = _T.Rc_IVC_mmHg_s_ml
    C_IVC_ml_mmHg: float = _T.C_IVC_ml_mmHg
    Rc_HeR_mmHg_s_ml: float = _ENDS.Rc_HeR_mmHg_s_ml
    C_HeR_ml_mmHg: float = _T.C_HeR_ml_mmHg
    P0_IVC_mmHg: float = _T.P0_IVC_mmHg
    P0_HeR_mmHg: float = _T.P0_HeR_mmHg
    PA_IVC_mmHg: float = _CASE2.inputs["PA_IVC_mmHg"]
    A_wave_extra_mmHg: float = 0.0      # raised end-diastolic pressure: extra height of the A wave
    period_s: float = _T.period_s
    ivc_waveform: str = ""              # CSV (t_over_T, PW) replacing the built-in waveform
    # umbilical vein upstream of the IUV: the compartment of Eq. 8.15, or a 1D cord segment
    uv_model: str = "compartment"
    cord_length_mm: float = 500.0       # a choice within the term cord length of 50-60 cm (Sec. 2.1)
    # velocity-profile coefficients (Eq. 8.4; thesis values, Table 8.4 case 2)
    h_DVin: float = _CASE2.outputs["h_DVin"]
    h_DVout: float = _CASE2.outputs["h_DVout"]
    h_IUV: float = _CASE2.outputs["h_IUV"]
    h_LPV: float = _CASE2.outputs["h_LPV"]
    # blood (Sec. 8.2.2)
    density_kg_m3: float = _T.density_kg_m3
    viscosity_cP: float = _T.viscosity_cP
    # the row of thesis Table 8.4 (FSI) that reports compare with; 0: none (not a Table 8.4 case)
    thesis_case: int = 2
    # the ends calibration the case's Rc_HeR starts from: its file, or "uncalibrated" (Table 8.3); a
    # scenario may scale that value (gestational age, scale:) or set its own (parameters:)
    ends_calibration: str = _ENDS.source
    # numerics (choices: 4 nodes per mm resolve the 2 mm sample volume; periodic to 1e-3 mmHg; 60 cycles:
    # the calibrated HeR Windkessel decays over about 17 periods, the reference case takes 17 cycles from
    # venosus.fetal.network.initial_pressure, uv_model cord 38, raised_liver_resistance 24 + 20)
    nodes_per_mm: float = 4.0
    max_cycles: int = 60
    tolerance_mmHg: float = 1e-3

    def replace(self, **changes) -> FetalCase:
        return dataclasses.replace(self, **changes)

    def with_ends(self, ends: EndsCalibration) -> FetalCase:
        """This case on other lumped ends: ``Rc_HeR_mmHg_s_ml`` and ``ends_calibration`` from ``ends``."""
        return dataclasses.replace(self, Rc_HeR_mmHg_s_ml=ends.Rc_HeR_mmHg_s_ml, ends_calibration=ends.source)

    def ivc_forcing(self) -> IVCForcing:
        """The IVC reservoir pressure P0W(t) of Eq. 8.22 for this case (SI, callable)."""
        return IVCForcing(self.P0_IVC_mmHg * MMHG, self.PA_IVC_mmHg * MMHG, self.period_s,
                          self.A_wave_extra_mmHg * MMHG, self.ivc_waveform)

    @property
    def Q0_ml_min(self) -> float:
        """Flow reaching the DV/LPV junction, Q_UV - Q_HeL (Eq. 8.21)."""
        return self.Q_UV_ml_min - self.Q_HeL_ml_min


_STRINGS = {"name", "ivc_waveform", "uv_model", "ends_calibration"}
#: fields a scenario cannot set: the command line chooses the ends (--ends FILE, --uncalibrated)
_NOT_IN_SCENARIOS = {"ends_calibration": "it is chosen on the command line (--ends FILE, --uncalibrated) or "
                                         "with FetalCase.with_ends; set Rc_HeR_mmHg_s_ml itself instead"}
_INTS = {"max_cycles", "thesis_case"}
#: integer fields -> (lowest, highest) allowed value
_INT_RANGES = {"max_cycles": (2, 500), "thesis_case": (0, 9)}  # periodicity needs two cycles
#: float field -> (low, high, low open): the physical range a case may take. A choice: a wide envelope
#: around the fetal values of Tables 8.1-8.4 (sizes about 1/10 to 10 times, pressures up to 30 mmHg,
#: heart rates 30-300 bpm), so a sweep's samples pass and a typo (1e9, 0.01 for a ratio of 6) does not
FIELD_RANGES = {
    "gestational_age_weeks": (20.0, 42.0, False),
    "Q_UV_ml_min": (0.0, 2000.0, True), "Q_HeL_ml_min": (0.0, 2000.0, False),
    "L_IUV_mm": (1.0, 300.0, False), "L_DV_mm": (1.0, 60.0, False), "L_LPV_mm": (1.0, 60.0, False),
    "D_IUV_mm": (0.5, 20.0, False), "D_DVin_mm": (0.2, 8.0, False), "D_DVout_mm": (0.2, 10.0, False),
    "D_LPV_mm": (0.3, 15.0, False),
    "DH_IUV": (2.0, 100.0, False), "DH_DVin": (2.0, 100.0, False), "DH_DVout": (2.0, 100.0, False),
    "DH_LPV": (2.0, 100.0, False),
    "dL_IUV_mm": (0.0, 10.0, True), "dL_DV_mm": (0.0, 10.0, True), "dL_LPV_mm": (0.0, 10.0, True),
    "c1_IUV_Pa": (0.0, 1e6, True), "k1_IUV_Pa": (0.0, 1e6, True), "k2_IUV": (0.0, 100.0, True),
    "c1_DV_Pa": (0.0, 1e6, True), "k1_DV_Pa": (0.0, 1e6, True), "k2_DV": (0.0, 100.0, True),
    "C_UV_ml_mmHg": (0.0, 100.0, True), "C_IVC_ml_mmHg": (0.0, 100.0, True), "C_HeR_ml_mmHg": (0.0, 100.0, True),
    "Rc_IVC_mmHg_s_ml": (0.0, 100.0, True), "Rc_HeR_mmHg_s_ml": (0.0, RC_HER_MAX, True),
    "P0_IVC_mmHg": (0.0, 30.0, False), "P0_HeR_mmHg": (0.0, 30.0, False), "PA_IVC_mmHg": (0.0, 30.0, False),
    "A_wave_extra_mmHg": (0.0, 30.0, False), "period_s": (0.2, 2.0, False), "cord_length_mm": (10.0, 1500.0, False),
    "density_kg_m3": (900.0, 1200.0, False), "viscosity_cP": (0.5, 20.0, False),
    "nodes_per_mm": (0.5, 40.0, False),  # 40/mm: 1 400 nodes on the IUV, a bounded run
    "tolerance_mmHg": (0.0, 0.5, True),  # looser than 0.5 mmHg would call a changing state periodic
}
UV_MODELS = ("compartment", "cord")
FIELD_NAMES = tuple(f.name for f in fields(FetalCase))


def check_case(case: FetalCase, where: str) -> FetalCase:
    """Validate every field (types, physical ranges, the h coefficients in (0, 1), flow balance)."""
    for f in fields(FetalCase):
        v = getattr(case, f.name)
        w = f"{where}: {f.name}"
        if f.name in _STRINGS:
            if not isinstance(v, str):
                raise InputError(f"{w}: expected a string, got {v!r}")
        elif f.name in _INTS:
            lo, hi = _INT_RANGES[f.name]
            if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
                extra = (" (a case of thesis Table 8.4, 1-9, or 0 for no thesis row to compare with)"
                         if f.name == "thesis_case" else "")
                shown = (f"an integer of about {int(v.bit_length() * 0.30103) + 1} digits"
                         if isinstance(v, int) and abs(v) > 10**12 else repr(v))
                raise InputError(f"{w}: expected an integer {lo}..{hi}{extra}, got {shown}")
        elif f.name.startswith("h_"):  # h = 1 would be a flat profile, which has no wall friction
            check_number(v, w, lo=0.0, hi=1.0, lo_open=True, hi_open=True)
        else:
            lo, hi, lo_open = FIELD_RANGES[f.name]
            check_number(v, w, lo=lo, hi=hi, lo_open=lo_open)
    if case.uv_model not in UV_MODELS:
        raise InputError(f"{where}: uv_model: '{case.uv_model}' is not one of {', '.join(UV_MODELS)}")
    if case.Q0_ml_min <= 0:
        raise InputError(f"{where}: Q_HeL_ml_min = {case.Q_HeL_ml_min:g} must be below Q_UV_ml_min = "
                         f"{case.Q_UV_ml_min:g} (the rest, Eq. 8.21, reaches the DV/LPV junction)")
    return case


def case_from_mapping(data, source: str, base: FetalCase | None = None) -> FetalCase:
    """A case from a mapping of field names to values (strict: unknown names are errors)."""
    s = Section(data, source, "parameters")
    base = base or FetalCase()
    changes = {}
    for key in s.keys():
        if key not in FIELD_NAMES:
            s.raw(key)  # mark read so that the error below names it with a suggestion
            from venosus.io.schema import suggest

            raise InputError(f"{source}: parameters.{key}: unknown parameter{suggest(key, FIELD_NAMES)}")
        value = s.raw(key)
        if key in _NOT_IN_SCENARIOS:
            raise InputError(f"{source}: parameters.{key}: not a scenario parameter: {_NOT_IN_SCENARIOS[key]}")
        if key == "gestational_age_weeks" and value != base.gestational_age_weeks:
            raise InputError(f"{source}: parameters.gestational_age_weeks: {value!r} would only relabel the "
                             f"{base.gestational_age_weeks:g}-week case; give the scenario's top-level "
                             f"gestational_age_weeks to scale it (20-40 weeks)")
        if key in _INTS and isinstance(value, float) and value.is_integer():
            value = int(value)
        if key not in _STRINGS and key not in _INTS:
            value = check_number(value, f"{source}: parameters.{key}")
        changes[key] = value
    s.done()
    return check_case(base.replace(**changes), f"{source}: parameters")
