"""Thesis Table 7.1: the fiber-dispersion model of the human umbilical vein with Wharton's jelly.

Nine specimens fitted to inflation-extension data (Alg. 2), their mean and standard deviation. The
caption fixes the dispersion angle beta = 10 deg for all specimens and N = 180 fiber families.
"""

from __future__ import annotations

from dataclasses import dataclass

from venosus.thesis.tables import number, rows

#: fiber dispersion angle and number of fiber families of every Table 7.1 fit (table caption)
BETA_DEG = 10.0
FIBER_FAMILIES = 180


@dataclass(frozen=True)
class Table71Row:
    """One row of Table 7.1; ``specimen`` is "1".."9", "mean" or "std" (units as in the names)."""

    specimen: str
    lambda_z: float
    A_WJ_UV: float
    A0_mm2: float
    Ri_mm: float
    c1_kPa: float
    k1_kPa: float
    k2: float
    alpha_deg: float
    eps_r: float
    eps_dF: float
    one_minus_omega_e_3: float


def table_7_1() -> tuple[Table71Row, ...]:
    """All rows of Table 7.1, in table order."""
    keys = [f for f in Table71Row.__dataclass_fields__ if f != "specimen"]
    return tuple(Table71Row(specimen=r["specimen"],
                            **{k: number(r["one_minus_omega_e-3" if k == "one_minus_omega_e_3" else k]) for k in keys})
                 for r in rows("7.1"))


def table_7_1_row(specimen: str) -> Table71Row:
    """The row of ``specimen`` ("1".."9", "mean", "std")."""
    for r in table_7_1():
        if r.specimen == specimen:
            return r
    raise KeyError(specimen)
