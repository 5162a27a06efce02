"""The flow solver's building blocks on the Womersley tube: the split assembly, BDF2's observed order
and the extrapolated (linear) convection step.

References: the full-form assembly (for the split), the Womersley solution of pipe.womersley (closed
form, Bessel functions)."""

import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402

pytest.importorskip("dolfinx")
pytest.importorskip("gmsh")

import numpy as np  # noqa: E402

from venosus.errors import InputError  # noqa: E402
from venosus.threed import fluid, pipe  # noqa: E402

CASE = pipe.PipeCase(h=0.7e-3)
COMM = MPI.COMM_WORLD


@pytest.fixture(scope="module")
def tube():
    return pipe.pipe_mesh(COMM, CASE)


def _solver(tube, **kw):
    return fluid.NavierStokes(tube.mesh, tube.facet_tags, {"in": pipe.TAG_IN, "out": pipe.TAG_OUT}, pipe.TAG_WALL,
                      fluid.FluidParams(rho=CASE.rho, mu=CASE.mu, **kw), outlets=("out",),
                      no_tangential=("in", "out"))


def test_split_assembly_equals_the_full_form(tube):
    from dolfinx.fem import petsc

    ns = _solver(tube, solver="lagged")
    ns.u_k.interpolate(lambda x: np.vstack([0.1 + 20 * x[1], 5 * x[2], 0 * x[0] - 3 * x[1]]))
    A_split = ns._matrix.assemble(1.0 / ns.params.dt).copy()
    A_full = petsc.create_matrix(ns.a)
    petsc.assemble_matrix(A_full, ns.a, bcs=ns.bcs)
    A_full.assemble()
    A_split.axpy(-1.0, A_full)
    assert A_split.norm() < 1e-12 * A_full.norm()


def _womersley(steps, solver="direct", scheme="be", convection="implicit", periods=0.5):
    return pipe.run_womersley(COMM, CASE, steps_per_period=steps, periods=periods, solver=solver, scheme=scheme,
                              convection=convection)


def test_bdf2_is_second_order_and_backward_euler_first():
    """Observed order of the pressure-drop error (against Womersley's) from 20 to 40 steps per period;
    the flow error is left out (its spatial part, ~0.3 % on this mesh, is reached at 40 steps)."""
    be = [_womersley(n, scheme="be")["err_dp"] for n in (20, 40)]
    bdf2 = [_womersley(n, scheme="bdf2")["err_dp"] for n in (20, 40)]
    order_be, order_bdf2 = np.log2(be[0] / be[1]), np.log2(bdf2[0] / bdf2[1])
    assert 0.8 < order_be < 1.2
    assert order_bdf2 > 1.7
    assert bdf2[1] < be[1] / 5


def test_extrapolated_convection_gives_the_implicit_answer():
    implicit = _womersley(20, solver="lagged", periods=0.25)
    linear = _womersley(20, solver="lagged", convection="extrapolated", periods=0.25)
    # the tube's convection is small (entrance effects only), so the convecting velocity extrapolated
    # from the last two levels changes the pressure drop by O(dt^2) of it: measured 1e-4 relative
    assert np.allclose(linear["history"]["dp_Pa"], implicit["history"]["dp_Pa"], rtol=5e-4)
    assert not np.allclose(linear["history"]["dp_Pa"], implicit["history"]["dp_Pa"], rtol=1e-7)
    assert abs(linear["err_dp"] - implicit["err_dp"]) < 1e-3


def test_fluid_params_refuse_unknown_names():
    with pytest.raises(InputError, match="convection 'explicit'"):
        fluid.FluidParams(convection="explicit")
    with pytest.raises(InputError, match="time scheme 'cn'"):
        fluid.FluidParams(scheme="cn")
    with pytest.raises(InputError, match="solver 'projection'"):
        fluid.FluidParams(solver="projection")


def test_a_failed_solve_on_a_lagged_factorisation_refactorises(tube):
    """GMRES capped at 2 iterations: once the lagged factors drift from the matrix a solve fails, is
    repeated on a fresh factorisation, and the step ends as the direct solver's (independent LU)."""
    def run(solver, **kw):
        ns = _solver(tube, solver=solver, dt=2e-3, **kw)
        for n in range(6):
            ns.step(lambda Q, P3, n=n: {"in": (20.0 + 40.0 * n, 0.0), "out": (0.0, CASE.R_out)})
        return ns

    lagged, direct = run("lagged", ksp_max_it=2, refactor_every=50), run("direct")
    assert lagged.refactorised_after_failure >= 1
    assert lagged.flow("out") == pytest.approx(direct.flow("out"), rel=1e-6)
