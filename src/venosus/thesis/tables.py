"""The thesis tables packaged with venosus, read once (``venosus/data/thesis/*.csv``).

The files are verbatim copies of the specification's ``shared/spec/tables/`` (a test compares them),
so an installed venosus needs no checkout of the specification. Lines starting with ``#`` are the
table captions; the first other line is the header.
"""

from __future__ import annotations

import csv
import functools
from importlib import resources

#: short name -> packaged file
FILES = {
    "6.1": "table_6_1_iuv_dv_parameters.csv",
    "7.1": "table_7_1_uvwj_parameters.csv",
    "8.1-8.3": "table_8_1_to_8_3_dv_model_inputs.csv",
    "8.4": "table_8_4_parametric_study.csv",
    "9.1": "table_9_1_bifurcation.csv",
}


def path(table: str):
    """The packaged file of ``table`` (a key of :data:`FILES`) as an importlib resource."""
    return resources.files("venosus").joinpath("data", "thesis", FILES[table])


@functools.cache
def rows(table: str) -> tuple[dict[str, str], ...]:
    """The data rows of ``table`` as dicts of strings keyed by the header (read once)."""
    lines = [ln for ln in path(table).read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    return tuple(dict(r) for r in csv.DictReader(lines))


def number(text: str) -> float | None:
    """A table cell as a float; None for an empty cell (no value in the thesis)."""
    text = text.strip()
    return float(text) if text else None
