"""Fixtures and paths shared by all tests: the thesis tables and the benchmark networks of the shared
folder (skipped cleanly, with a reason, when absent).

The shared folder is found relative to the repository, never by an absolute machine path: first
``<repo>/shared`` (a checkout that carries it inside), then ``<repo>/../shared`` (the working layout).
"""

import csv
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def _shared_root() -> Path:
    for candidate in (REPO / "shared", REPO.parent / "shared"):
        if (candidate / "spec").is_dir() or (candidate / "benchmarks").is_dir():
            return candidate
    return REPO.parent / "shared"


SHARED = _shared_root()
TABLES = SHARED / "spec" / "tables"
BENCHMARKS = SHARED / "benchmarks" / "openbf-models"


def shared_path(*parts: str) -> Path:
    """A path under the shared folder; the calling test is skipped (with the path) if it is absent."""
    path = SHARED.joinpath(*parts)
    if not path.exists():
        pytest.skip(f"shared file {'/'.join(parts)} not found under {SHARED}")
    return path


def require(path: Path) -> Path:
    """``path`` itself; the calling test is skipped (naming the path) if it is absent."""
    if not Path(path).exists():
        pytest.skip(f"{path} not found (the shared folder is not in this checkout)")
    return Path(path)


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
