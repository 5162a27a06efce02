"""The samples of a sweep: grid expansion and the Monte Carlo draws, as validated cases.

:func:`expand` turns a :class:`~venosus.sweep.spec.SweepSpec` into one validated
:class:`~venosus.fetal.case.FetalCase` per sample (no case runs here).

The Monte Carlo values come from :mod:`venosus.sweep.distributions` (one random stream per named
parameter, prefix-stable in the number of samples).
"""

from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from venosus.errors import InputError
from venosus.fetal.case import FIELD_NAMES, FetalCase, check_case
from venosus.sweep.wall_spread import map_wall, wall_fields, wall_statistics
from venosus.sweep.distributions import Distribution, stream

if TYPE_CHECKING:
    from venosus.sweep.spec import SweepSpec

# -- samples -----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Sample:
    index: int
    parameters: dict                 # the fields this sample sets, {name: value}
    case: FetalCase
    key: str                         # hash of every input of the case (resume check)


def case_key(case: FetalCase) -> str:
    """A hash of every input of a case except its name: equal keys run the same model."""
    d = {f: getattr(case, f) for f in FIELD_NAMES if f != "name"}
    return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]


def draw(spec: SweepSpec, n: int | None = None) -> dict[str, np.ndarray]:
    """The Monte Carlo values ``{field: array (n,)}`` (default n = ``spec.samples``); no cases built."""
    if spec.kind != "monte_carlo":
        raise InputError(f"{spec.source}: draw() is for a monte_carlo sweep")
    n = spec.samples if n is None else n
    out = {name: d.draw(stream(spec.seed, name), n) for name, d in spec.distributions}
    if spec.wall is not None:
        for vessel in spec.wall.vessels:
            st = wall_statistics(vessel)
            a = {k: Distribution("normal", m, sd, low=0.0).draw(stream(spec.seed, f"{spec.wall.table}:{vessel}:{k}"), n)
                 for k, (m, sd) in st.items()}
            for f, v in zip(wall_fields(vessel), map_wall(a["a1"], a["a2"], a["a3"], spec.wall.mapping)):
                out[f] = np.asarray(v, dtype=float)
    return out


def grid_points(spec: SweepSpec) -> list[dict]:
    """The grid's points in order (full factorial, the last parameter varying fastest)."""
    names = [n for n, _ in spec.grid]
    return [dict(zip(names, combo)) for combo in itertools.product(*(v for _, v in spec.grid))]


def expand(spec: SweepSpec) -> list[Sample]:
    """Every sample as a validated case; a value making an invalid case is an :class:`InputError`
    naming the sample index and the parameter."""
    if spec.kind == "grid":
        points = grid_points(spec)
    else:
        values = draw(spec)
        points = [{k: float(v[i]) for k, v in values.items()} for i in range(spec.samples)]
    samples = []
    for i, params in enumerate(points):
        where = f"{spec.source}: sample {i} ({_show(params)})"
        case = spec.base.replace(name=f"{spec.name} #{i}", **params)
        try:
            check_case(case, where)
        except InputError as exc:
            raise InputError(f"{exc} [sample {i} of the {spec.kind.replace('_', ' ')}; change the sweep "
                             f"so that every sample is a valid case]") from None
        samples.append(Sample(i, params, case, case_key(case)))
    return samples


def _show(params: dict) -> str:
    return ", ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}" for k, v in params.items())
