"""Verification in a tube with a lumped outlet, same solver and coupling as the bifurcation:
steady Poiseuille (direct and Krylov solvers) and Womersley flow."""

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


@pytest.fixture(scope="module")
def direct_womersley():
    return pipe.run_womersley(MPI.COMM_WORLD, pipe.PipeCase(h=0.7e-3), steps_per_period=40, periods=0.1,
                              solver="direct")


@pytest.mark.parametrize("solver", ["krylov", "lagged"])
def test_iterative_solvers_give_the_direct_answer(direct_womersley, solver):
    # time-accurate steps (the regime of the bifurcation runs; the Krylov preconditioner is built
    # for the mass-dominated velocity block, not for the dt = 1 s steady march)
    direct = direct_womersley
    other = pipe.run_womersley(MPI.COMM_WORLD, pipe.PipeCase(h=0.7e-3), steps_per_period=40, periods=0.1,
                               solver=solver)
    for key in ("dp_Pa", "h"):
        assert other[key] == pytest.approx(direct[key], rel=1e-6), key
    assert np.allclose(other["history"]["h"], direct["history"]["h"], rtol=1e-6)
    if solver == "lagged":  # the factorisation is kept across steps (the point of the lagged solver)
        assert 1 <= other["factorisations"] < other["steps"] and direct["factorisations"] == 0


def test_womersley_profile_flow_and_h_with_lumped_outlet():
    case = pipe.PipeCase(h=0.7e-3)
    coarse = pipe.run_womersley(MPI.COMM_WORLD, case, steps_per_period=20, periods=0.5)
    fine = pipe.run_womersley(MPI.COMM_WORLD, case, steps_per_period=40, periods=0.5)
    assert fine["alpha"] == pytest.approx(2.95, abs=0.01)
    # analytic Womersley solution of the tube + lumped resistance circuit
    assert fine["err_dp"] < 0.03 and fine["err_Q"] < 0.04
    assert fine["err_h"] < 0.02
    assert fine["err_profile"] < 0.03
    # backward Euler: the time error halves with the step
    assert coarse["err_Q"] / fine["err_Q"] > 1.6
    assert len(fine["history"]["t_s"]) == 20
