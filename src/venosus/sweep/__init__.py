"""Sweep files of the fetal model: a parameter grid or a Monte Carlo sample of the uncertain inputs.

The names of the sweep API in one place; the code is in four pure modules (no case runs):

* :mod:`venosus.sweep.spec` -- the sweep file: its schema, read strictly into a
  :class:`SweepSpec`, and the shipped example sweeps;
* :mod:`venosus.sweep.distributions` -- the Monte Carlo distributions and their random streams (a leaf);
* :mod:`venosus.sweep.sampling` -- grid expansion and the samples as validated
  :class:`~venosus.fetal.case.FetalCase` objects;
* :mod:`venosus.sweep.wall_spread` -- thesis Table 6.1 and its mappings to the chapter-8 wall parameters.

Running the samples (Dask, resume) is :mod:`venosus.sweep.runner`; the files it writes,
:mod:`venosus.sweep.results`.
"""

from __future__ import annotations

from venosus.fetal.outputs import OUTPUT_NAMES  # the names clinical_outputs writes
from venosus.sweep.distributions import Distribution, stream
from venosus.sweep.sampling import Sample, case_key, draw, expand, grid_points
from venosus.sweep.spec import (DEFAULT_OUTPUTS, FEATURE_NAMES, SweepSpec, builtin_sweep_path,
                                      builtin_sweeps, load_sweep, parse_sweep)
from venosus.sweep.wall_spread import (DEFAULT_WALL_MAPPING, WALL_MAPPINGS, WALL_TABLES, WALL_VESSELS,
                                       WallSpread, map_wall, table_6_1, wall_fields, wall_statistics)

__all__ = ["DEFAULT_OUTPUTS", "DEFAULT_WALL_MAPPING", "Distribution", "FEATURE_NAMES", "OUTPUT_NAMES", "Sample",
           "SweepSpec", "WALL_MAPPINGS", "WALL_TABLES", "WALL_VESSELS", "WallSpread", "builtin_sweep_path",
           "builtin_sweeps", "case_key", "draw", "expand", "grid_points", "load_sweep", "map_wall", "parse_sweep",
           "stream", "table_6_1", "wall_fields", "wall_statistics"]
