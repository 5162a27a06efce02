"""Thesis Table 6.1 wall spread: the a1, a2, a3 statistics of the IUV and DV and their mapping to the
chapter-8 wall parameters, sampled by ``monte_carlo.wall_spread`` of a sweep file.

The table comes from :mod:`venosus.thesis`. For each vessel (IUV: the IUV/LPV
material; DV), a1, a2 and a3 are drawn independently from normal distributions with
the Table 6.1 mean and std, truncated to positive values, and mapped to the chapter-8 parameters of
Eq. 8.12, ``psi = c1 (I1-3) + k1/(2 k2) (exp(k2 (I1-3)^2) - 1)``:

* ``mapping: table_8_2`` (default): c1 = a1, k1 = a2, k2 = a3. This is how the thesis carried the
  Table 6.1 means into Table 8.2 (IUV 1320.5, 702.0, 5.5; DV 374.4, 1128.9, 6.2), so the sample is
  centred on the reference case;
* ``mapping: energy``: c1 = a1, k1 = 2 a2 a3, k2 = a3, the identity that makes Eq. 8.12 the same
  energy as Eq. 6.8 (:meth:`venosus.wall.materials.IsoExp.from_ck`). At the means it gives k1 = 7.8
  kPa (IUV) and 13.9 kPa (DV), a stiffer wall than the reference case.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from venosus.errors import InputError
from venosus import thesis
from venosus.io.schema import Section, suggest
from venosus.thesis.chapter6 import statistics

WALL_MAPPINGS = ("table_8_2", "energy")
DEFAULT_WALL_MAPPING = "table_8_2"
WALL_VESSELS = ("IUV", "DV")
WALL_TABLES = ("table_6_1",)


def table_6_1() -> list[dict]:
    """The rows of thesis Table 6.1 (:func:`venosus.thesis.table_6_1`) as dicts: vessel, sample,
    Ri_mm, a1_Pa, a2_Pa, a3, eps_mmHg; ``sample`` is 1-4, ``mean`` or ``std``."""
    return [r.as_dict() for r in thesis.table_6_1()]


def wall_statistics(vessel: str) -> dict[str, tuple[float, float]]:
    """``{"a1": (mean, std), "a2": ..., "a3": ...}`` of one vessel (IUV or DV) from Table 6.1."""
    return statistics(vessel)


def wall_fields(vessel: str) -> tuple[str, str, str]:
    """The FetalCase fields (c1, k1, k2) of a Table 6.1 vessel (IUV covers the IUV and LPV)."""
    return f"c1_{vessel}_Pa", f"k1_{vessel}_Pa", f"k2_{vessel}"


def map_wall(a1, a2, a3, mapping: str = DEFAULT_WALL_MAPPING):
    """Chapter-6 (a1, a2, a3) -> chapter-8 (c1, k1, k2); see the module docstring for the mappings."""
    if mapping == "table_8_2":
        return a1, a2, a3
    if mapping == "energy":
        return a1, 2.0 * np.asarray(a2) * np.asarray(a3), a3
    raise InputError(f"wall mapping '{mapping}' is not one of {', '.join(WALL_MAPPINGS)}")


# -- the sweep-file entry ----------------------------------------------------------------------------
@dataclass(frozen=True)
class WallSpread:
    table: str = "table_6_1"
    vessels: tuple = WALL_VESSELS
    mapping: str = DEFAULT_WALL_MAPPING

    def fields(self) -> tuple[str, ...]:
        return tuple(f for v in self.vessels for f in wall_fields(v))


def parse_wall_spread(raw, source: str) -> WallSpread:
    """``monte_carlo.wall_spread`` of a sweep file: a table name, or {table, vessels, mapping}."""
    where = f"{source}: monte_carlo.wall_spread"
    if isinstance(raw, str):
        if raw not in WALL_TABLES:
            raise InputError(f"{where}: '{raw}' is not one of {', '.join(WALL_TABLES)}{suggest(raw, WALL_TABLES)}")
        return WallSpread(table=raw)
    s = Section(raw, source, "monte_carlo.wall_spread")
    s.only("table", "vessels", "mapping")
    table = s.string("table", "table_6_1", choices=WALL_TABLES)
    mapping = s.string("mapping", DEFAULT_WALL_MAPPING, choices=WALL_MAPPINGS)
    vessels = s.sequence("vessels", list(WALL_VESSELS))
    if not vessels:
        raise s.error("vessels", "empty list (expected some of IUV, DV)")
    for i, v in enumerate(vessels):
        if v not in WALL_VESSELS:
            raise InputError(f"{where}.vessels[{i}]: {v!r} is not one of {', '.join(WALL_VESSELS)}"
                             f"{suggest(str(v), WALL_VESSELS)}")
    if len(set(vessels)) != len(vessels):
        raise s.error("vessels", f"a vessel is listed twice: {vessels}")
    s.done()
    return WallSpread(table=table, vessels=tuple(vessels), mapping=mapping)
