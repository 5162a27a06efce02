"""Population summaries over specimens: mean and standard deviation, as the mean/std rows of
Tables 6.1 and 7.1.

The default is the sample standard deviation (``ddof=1``). The thesis is not consistent (checked in
the tests): Table 7.1 and the IUV a1, a2, a3 of Table 6.1 use the population formula (ddof = 0),
the DV columns and the IUV Ri of Table 6.1 the sample formula (ddof = 1)."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np

from venosus.errors import InputError


@dataclass(frozen=True)
class PopulationSummary:
    names: tuple
    mean: dict
    std: dict
    n: int

    def as_rows(self) -> list[dict]:
        return [{"stat": "mean", **self.mean}, {"stat": "std", **self.std}]


def summarize(specimens: Iterable[Mapping[str, float]], names: Iterable[str] | None = None,
              ddof: int = 1) -> PopulationSummary:
    """Mean and std (``ddof``) of each named parameter over a list of per-specimen mappings
    (e.g. ``FitResult.params`` or rows of a table)."""
    rows = [dict(s) for s in specimens]
    if len(rows) < 2:
        raise InputError(f"population summary: {len(rows)} specimen(s), expected at least 2")
    names = tuple(names) if names is not None else tuple(k for k in rows[0] if isinstance(rows[0][k], (int, float)))
    mean, std = {}, {}
    for name in names:
        try:
            v = np.array([float(r[name]) for r in rows])
        except KeyError:
            i = next(k for k, r in enumerate(rows) if name not in r)
            raise InputError(f"population summary: specimen {i + 1} has no parameter '{name}'") from None
        mean[name] = float(np.mean(v))
        std[name] = float(np.std(v, ddof=ddof))
    return PopulationSummary(names, mean, std, len(rows))
