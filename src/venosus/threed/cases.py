"""The parameter sets of thesis Table 8.4 (inputs only), by case number.

The rows are copied from ``tables/table_8_4_parametric_study.csv`` of the specification so that an
installed venosus needs no spec checkout; ``tests/threed/test_cases.py`` checks them against the CSV.
Lengths in mm, angles in degrees, pressure amplitude in mmHg, exactly as in the table. The rigid CFD
runs of the thesis (cases 1, 6 and 9) use these same diameters (Sec. 8.2.2, "CFD simulations").
"""

from __future__ import annotations

from venosus.errors import InputError

#: input columns of Table 8.4
COLUMNS = ("alpha0_DV_deg", "alpha0_IUV_deg", "PA_IVC_mmHg", "D_LPV_mm", "D_DVin_mm", "D_DVout_mm", "D_IUV_mm")

_ROWS = {
    1: (0, 0, 1.5, 3.5, 1.6, 2.6, 6.1),
    2: (0, 0, 3.0, 3.5, 1.6, 2.6, 6.1),
    3: (0, 0, 4.5, 3.5, 1.6, 2.6, 6.1),
    4: (50, 28, 3.0, 3.5, 1.6, 2.6, 6.1),
    5: (70, 35, 3.0, 3.5, 1.6, 2.6, 6.1),
    6: (0, 0, 3.0, 3.5, 1.6, 1.6, 6.1),
    7: (0, 0, 3.0, 3.5, 1.6, 3.2, 6.1),
    8: (0, 0, 3.0, 3.5, 2.1, 2.1, 6.1),
    9: (0, 0, 3.0, 3.5, 1.6, 2.6, 4.1),
}

#: thesis rigid-CFD results (Table 8.4, CFD columns) for comparison in reports
CFD_REFERENCE = {
    1: {"Qsplit_DV_IUV": 0.54, "h_LPV": 0.64, "h_DVin": 0.70, "h_DVout": 0.34, "h_IUV": 0.51,
        "PIV_DVin": 0.24, "PIV_DVout": 0.32},
    6: {"Qsplit_DV_IUV": 0.32, "h_LPV": 0.69, "h_DVin": 0.64, "h_DVout": 0.49, "h_IUV": 0.51,
        "PIV_DVin": 0.54, "PIV_DVout": 0.61},
    9: {"Qsplit_DV_IUV": 0.61, "h_LPV": 0.51, "h_DVin": 0.68, "h_DVout": 0.34, "h_IUV": 0.51,
        "PIV_DVin": 0.53, "PIV_DVout": 0.66},
}


def case_inputs(case: int) -> dict[str, float]:
    """The Table 8.4 inputs of ``case`` (1-9) as a dict keyed by the CSV column names."""
    try:
        row = _ROWS[int(case)]
    except (KeyError, ValueError):
        raise InputError(f"case {case!r} is not in Table 8.4 (cases 1-9)") from None
    return dict(zip(COLUMNS, (float(v) for v in row)))
