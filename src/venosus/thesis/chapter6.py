"""Thesis Table 6.1: the isotropic wall model (Eq. 6.8) fitted to fetal-sheep inflation data.

``psi = a1 (I1 - 3) + a2 (exp(a3 (I1 - 3)^2) - 1)``; four samples of the IUV and of the DV, their
mean and standard deviation. The table caption gives the thickness ratios R_i/H of the samples.
"""

from __future__ import annotations

from dataclasses import dataclass

from venosus.thesis.tables import number, rows

#: unloaded inner radius over wall thickness of the Table 6.1 samples (caption of the table)
RI_OVER_H = {"IUV": 7.0, "DV": 6.7}


@dataclass(frozen=True)
class Table61Row:
    """One row of Table 6.1; ``sample`` is "1".."4", "mean" or "std"."""

    vessel: str
    sample: str
    Ri_mm: float
    a1_Pa: float
    a2_Pa: float
    a3: float
    eps_mmHg: float

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def table_6_1() -> tuple[Table61Row, ...]:
    """All rows of Table 6.1, in table order."""
    return tuple(Table61Row(vessel=r["vessel"], sample=r["sample"],
                            **{k: number(r[k]) for k in ("Ri_mm", "a1_Pa", "a2_Pa", "a3", "eps_mmHg")})
                 for r in rows("6.1"))


def statistics(vessel: str) -> dict[str, tuple[float, float]]:
    """``{"a1": (mean, std), "a2": ..., "a3": ...}`` of one vessel (IUV or DV), as printed."""
    by = {r.sample: r for r in table_6_1() if r.vessel == vessel}
    return {a: (getattr(by["mean"], f), getattr(by["std"], f)) for a, f in
            (("a1", "a1_Pa"), ("a2", "a2_Pa"), ("a3", "a3"))}
