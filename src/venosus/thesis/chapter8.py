"""Thesis chapter 8: the inputs of the IUV / DV / LPV bifurcation model (Tables 8.1-8.3, Sec. 8.2.2)
and the parametric study of Table 8.4.

:data:`INPUTS` is one frozen record of every number of ``table_8_1_to_8_3_dv_model_inputs.csv``; its
field names carry the unit of the table (``_mm``, ``_mmHg``, ``_ml_min``, ``_ml_mmHg``...). The
reader checks each row's unit against the field's, so a changed table cannot be read silently in
another unit. :func:`table_8_4` gives the rows of Table 8.4 (FSI cases 1-9 and the rigid CFD cases
1, 6 and 9) as :class:`Table84Row`.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, fields
from types import MappingProxyType

from venosus.errors import InputError
from venosus.thesis.tables import number, rows


@dataclass(frozen=True)
class Material:
    """Eq. 8.12 parameters of one wall material (Table 8.2)."""

    c1_Pa: float
    k1_Pa: float
    k2: float


@dataclass(frozen=True)
class BifurcationInputs:
    """Tables 8.1-8.3 and Sec. 8.2.2 (36 weeks of gestation), in the units of the table."""

    # geometry (Table 8.1; D/H ratios and the sample volume of Sec. 8.2.2)
    L0_LPV_mm: float
    L0_DV_mm: float
    L0_IUV_mm: float
    R0_IUV_mm: float                 # mean curvature radius of the IUV tract
    beta0_IUV_deg: float             # IUV tract angle
    DH_LPV: float
    DH_DVin: float                   # D/H at the DV isthmus
    DH_DVout: float
    DH_IUV: float
    sample_volume_mm: float          # DV-inlet sample volume (three sections)
    # wall (Table 8.2, Sec. 8.2.2)
    c1_LPV_IUV_Pa: float
    k1_LPV_IUV_Pa: float
    k2_LPV_IUV: float
    c1_DV_Pa: float
    k1_DV_Pa: float
    k2_DV: float
    wall_density_kg_m3: float
    # blood (Sec. 8.2.2)
    density_kg_m3: float
    viscosity_cP: float
    # lumped ends (Table 8.3)
    C_UV_ml_mmHg: float
    Rc_IVC_mmHg_s_ml: float
    C_IVC_ml_mmHg: float
    Rc_HeR_mmHg_s_ml: float
    C_HeR_ml_mmHg: float
    # loading (Sec. 8.2.2, Eq. 8.21, Fig. 8.7)
    Q_UV_ml_min: float               # placental inflow (Haugen)
    Q_DV_measured_ml_min: float
    Q_LPV_measured_ml_min: float
    Q0_ml_min: float                 # inflow of the bifurcation model, Eq. 8.21
    P0_HeR_mmHg: float
    P0_IVC_mmHg: float
    period_s: float
    dL_IUV_mm: float                 # axial displacements of the initialisation
    dL_DV_mm: float
    dL_LPV_mm: float
    # numerics of the thesis' 3D runs (Sec. 8.2.2)
    time_step_ms: float
    cycles: int

    @property
    def Q_HeL_ml_min(self) -> float:
        """Flow to the left liver lobe along the IUV, ``Q_UV - Q0`` (Eq. 8.21)."""
        return self.Q_UV_ml_min - self.Q0_ml_min

    def material(self, name: str) -> Material:
        """Table 8.2 material ``"LPV_IUV"`` or ``"DV"``."""
        return Material(getattr(self, f"c1_{name}_Pa"), getattr(self, f"k1_{name}_Pa"), getattr(self, f"k2_{name}"))


#: CSV row name -> (field, unit as printed in the CSV)
_ROW_FIELDS = {
    "L0_LPV": ("L0_LPV_mm", "mm"), "L0_DV": ("L0_DV_mm", "mm"), "L0_IUV": ("L0_IUV_mm", "mm"),
    "R0_IUV_curvature": ("R0_IUV_mm", "mm"), "beta0_IUV_tract_angle": ("beta0_IUV_deg", "deg"),
    "D_over_H_LPV": ("DH_LPV", "-"), "D_over_H_DV_isthmus": ("DH_DVin", "-"),
    "D_over_H_DV_outlet": ("DH_DVout", "-"), "D_over_H_IUV": ("DH_IUV", "-"),
    "sample_volume_length": ("sample_volume_mm", "mm"),
    "c1_LPV_IUV": ("c1_LPV_IUV_Pa", "Pa"), "k1_LPV_IUV": ("k1_LPV_IUV_Pa", "Pa"), "k2_LPV_IUV": ("k2_LPV_IUV", "-"),
    "c1_DV": ("c1_DV_Pa", "Pa"), "k1_DV": ("k1_DV_Pa", "Pa"), "k2_DV": ("k2_DV", "-"),
    "wall_density": ("wall_density_kg_m3", "kg/m3"), "density": ("density_kg_m3", "kg/m3"),
    "viscosity": ("viscosity_cP", "cP"),
    "C_UV": ("C_UV_ml_mmHg", "ml/mmHg"), "Rc_IVC": ("Rc_IVC_mmHg_s_ml", "mmHg s/ml"),
    "C_IVC": ("C_IVC_ml_mmHg", "ml/mmHg"), "Rc_HeR": ("Rc_HeR_mmHg_s_ml", "mmHg s/ml"),
    "C_HeR": ("C_HeR_ml_mmHg", "ml/mmHg"),
    "Q_UV_placenta": ("Q_UV_ml_min", "ml/min"), "Q_DV_measured": ("Q_DV_measured_ml_min", "ml/min"),
    "Q_LPV_measured": ("Q_LPV_measured_ml_min", "ml/min"), "Q0_UV_star": ("Q0_ml_min", "ml/min"),
    "P0_HeR": ("P0_HeR_mmHg", "mmHg"), "P0_IVC": ("P0_IVC_mmHg", "mmHg"), "cardiac_period": ("period_s", "s"),
    "dL_IUV": ("dL_IUV_mm", "mm"), "dL_DV": ("dL_DV_mm", "mm"), "dL_LPV": ("dL_LPV_mm", "mm"),
    "time_step": ("time_step_ms", "ms"), "cycles": ("cycles", "-"),
}


def _read_inputs() -> BifurcationInputs:
    values = {}
    for r in rows("8.1-8.3"):
        if r["name"] not in _ROW_FIELDS:
            raise InputError(f"thesis table 8.1-8.3: row '{r['name']}' is not known to venosus.thesis")
        field, unit = _ROW_FIELDS[r["name"]]
        if r["unit"].strip() != unit:
            raise InputError(f"thesis table 8.1-8.3: row '{r['name']}': unit '{r['unit']}', expected '{unit}'")
        values[field] = number(r["value"])
    missing = [f.name for f in fields(BifurcationInputs) if f.name not in values]
    if missing:
        raise InputError(f"thesis table 8.1-8.3: no row for {', '.join(missing)}")
    values["cycles"] = int(values["cycles"])
    return BifurcationInputs(**values)


#: Tables 8.1-8.3 and Sec. 8.2.2
INPUTS = _read_inputs()

#: Table 8.4 input columns (the parameters of a case)
INPUT_COLUMNS = ("alpha0_DV_deg", "alpha0_IUV_deg", "PA_IVC_mmHg", "D_LPV_mm", "D_DVin_mm", "D_DVout_mm", "D_IUV_mm")
#: Table 8.4 output columns (DPI is empty for the rigid CFD rows)
OUTPUT_COLUMNS = ("Qsplit_DV_IUV", "h_LPV", "h_DVin", "h_DVout", "h_IUV", "Vmax_DVin_cm_s", "Vmax_DVout_cm_s",
                  "Vmean_DVin_cm_s", "Vmean_DVout_cm_s", "PIV_DVin", "PIV_DVout", "DPI_DVin", "DPI_DVout")


@dataclass(frozen=True)
class Table84Row:
    """One row of Table 8.4: ``case`` 1-9, ``model`` "FSI" or "CFD", inputs and outputs (None: empty)."""

    case: int
    model: str
    inputs: MappingProxyType
    outputs: MappingProxyType

    def __getitem__(self, column: str):
        return self.inputs[column] if column in self.inputs else self.outputs[column]

    def as_dict(self) -> dict:
        """``case``, ``model`` and every column, as in the CSV."""
        return {"case": self.case, "model": self.model, **self.inputs, **self.outputs}


@functools.cache
def table_8_4(model: str | None = None) -> tuple[Table84Row, ...]:
    """The rows of Table 8.4, optionally only those of ``model`` ("FSI" or "CFD")."""
    out = []
    for r in rows("8.4"):
        row = Table84Row(case=int(r["case"]), model=r["model"],
                         inputs=MappingProxyType({c: number(r[c]) for c in INPUT_COLUMNS}),
                         outputs=MappingProxyType({c: number(r[c]) for c in OUTPUT_COLUMNS}))
        if model is None or row.model == model:
            out.append(row)
    return tuple(out)


def table_8_4_row(case: int, model: str = "FSI") -> Table84Row:
    """The Table 8.4 row of ``case`` for ``model``; a one-line error names the cases that exist."""
    for row in table_8_4(model):
        if row.case == case:
            return row
    cases = ", ".join(str(r.case) for r in table_8_4(model))
    raise InputError(f"case {case!r} has no {model} row in thesis Table 8.4 (cases {cases})")


def case_inputs(case: int) -> dict[str, float]:
    """The Table 8.4 inputs of ``case`` (1-9), keyed by the CSV column names."""
    try:
        n = int(case)
    except (TypeError, ValueError):
        raise InputError(f"case {case!r} is not in Table 8.4 (cases 1-9)") from None
    if n != case:
        raise InputError(f"case {case!r} is not in Table 8.4 (cases 1-9)")
    return dict(table_8_4_row(n).inputs)


def measured_dv_shunt() -> float:
    """Q_DV / Q_UV of the reference case from Haugen's measured flows (Sec. 8.2.2; not in Table 8.4)."""
    return INPUTS.Q_DV_measured_ml_min / INPUTS.Q_UV_ml_min
