"""Fixtures shared by all tests: the thesis tables (skipped cleanly when absent)."""

import csv
from pathlib import Path

import pytest

TABLES = Path(__file__).parents[1] / ".." / "shared" / "spec" / "tables"


def read_table(name):
    path = TABLES / name
    if not path.exists():
        pytest.skip(f"thesis table {name} not found at {TABLES}")
    with open(path, encoding="utf-8") as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))


@pytest.fixture
def table61():
    return read_table("table_6_1_iuv_dv_parameters.csv")


@pytest.fixture
def table71():
    return read_table("table_7_1_uvwj_parameters.csv")
