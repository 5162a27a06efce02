"""Fixtures of the 3D tests: the Womersley tube of tests/threed/tube.py, meshed once per module (DOLFINx
and gmsh imported only when a test asks for it)."""

import pytest


@pytest.fixture(scope="module")
def tube():
    from tests.threed.tube import mesh

    return mesh()
