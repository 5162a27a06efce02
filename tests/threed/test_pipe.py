"""Verification: steady Poiseuille flow with a lumped Resistance outlet, same solver as the bifurcation."""

import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402

pytest.importorskip("dolfinx")
pytest.importorskip("gmsh")

import numpy as np  # noqa: E402

from venosus.threed import pipe  # noqa: E402


def test_poiseuille_with_resistance_outlet_converges():
    coarse = pipe.run_steady(MPI.COMM_WORLD, pipe.PipeCase(h=1.0e-3))
    fine = pipe.run_steady(MPI.COMM_WORLD, pipe.PipeCase(h=0.7e-3))
    # Hagen-Poiseuille pressure drop (coupled with the lumped resistance) within 1 % on the moderate mesh
    assert fine["err_dp"] < 0.01 and fine["err_Q"] < 0.01
    assert abs(fine["h"] - 0.5) < 0.01
    # observed mesh convergence of the flow rate
    order = np.log(coarse["err_Q"] / fine["err_Q"]) / np.log(coarse["mesh_size_m"] / fine["mesh_size_m"])
    assert order > 1.5
    assert fine["err_h"] < coarse["err_h"]
