"""The coupling algorithms on linear interface problems ``x = A x + b``, against numpy.linalg.solve.

IQN-ILS on a linear problem: with ``r^k = (A - I) x^k + b`` the update ``x^{k+1} = x^k + W c + r^k``
gives ``r^{k+1} = A (r^k + V c)``, ``c`` the least-squares coefficients; once ``V`` has ``n``
independent columns (after the iterates ``x^0 .. x^n``) the bracket is zero, so ``x^{n+1}`` is the
solution: at most ``n + 1`` updates, i.e. at most ``n + 2`` evaluations of ``S(F(x))``, the last
confirming the zero residual (``StepRecord.iterations`` counts evaluations). Gauss-Seidel with
relaxation converges iff every ``|1 + omega (lam - 1)| < 1`` (``lam`` the eigenvalues of ``A``).
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from tests.coupling.linear_problem import LinearFluid, LinearSolid, direct, forcing, matrix
from venosus.coupling import (
    IQNILS,
    AbsoluteNorm,
    Aitken,
    Constant,
    Convergence,
    CoupledSolver,
    GaussSeidel,
    LeastSquaresModel,
    Linear,
    Quadratic,
    RelativeNorm,
)
from venosus.errors import ConvergenceError, InputError

N = 10
#: eigenvalues of A: Gauss-Seidel (omega = 1) diverges (|lam| up to 3); relaxation converges for omega < 0.5
LAM_STRONG = np.linspace(-3.0, 0.5, N)
#: a problem every algorithm here converges on (relaxation omega = 0.5: factors in [0.1, 0.75])
LAM_MILD = np.linspace(-0.8, 0.5, N)


def one_step(A, b, algorithm, convergence, predictor=None):
    run = CoupledSolver(LinearFluid(A), LinearSolid(b, A.shape[0]), algorithm, predictor or Constant(), convergence,
                        dt=1.0)
    run.initialise()
    return run, run.step()


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("n", [3, 6, 10])
def test_iqn_ils_solves_a_linear_problem_in_at_most_n_plus_1_updates(n, seed):
    A = matrix(np.linspace(-3.0, 0.5, n), seed)
    b = np.random.default_rng(seed + 100).normal(size=n)
    exact = direct(A, b)
    run, rec = one_step(A, b, IQNILS(LeastSquaresModel(q=0), omega=0.5),
                        Convergence(RelativeNorm(1e-11), max_iterations=4 * n))
    assert rec.converged
    assert rec.iterations <= n + 2  # x^0 ... x^{n+1}: n + 1 updates
    assert run.fluid.solves == rec.iterations
    np.testing.assert_allclose(run.x["displacement"], exact, rtol=1e-9, atol=1e-9 * np.abs(exact).max())


def test_gauss_seidel_alone_diverges_on_that_problem_and_the_cap_raises():
    A, b = matrix(LAM_STRONG), np.ones(N)
    with pytest.raises(ConvergenceError) as info:
        one_step(A, b, GaussSeidel(omega=1.0), Convergence(RelativeNorm(1e-8), max_iterations=25))
    err = info.value
    assert err.iterations == 25
    # the slowest-growing unstable mode grows as |lam| = 3 per iteration: far above the first residual
    assert err.residual > 1e6 * np.linalg.norm(b)
    assert "did not converge in 25 iterations" in str(err) and "\n" not in str(err)


def test_gauss_seidel_with_a_small_relaxation_converges_to_the_direct_solution():
    A, b = matrix(LAM_STRONG), np.ones(N)
    omega = 0.3  # factors 1 + omega (lam - 1) in [-0.2, 0.85]: a contraction
    run, rec = one_step(A, b, GaussSeidel(omega), Convergence(RelativeNorm(1e-10), max_iterations=500))
    assert rec.converged
    np.testing.assert_allclose(run.x["displacement"], direct(A, b), rtol=1e-8)
    # linear convergence; asymptotically at the rate of the slowest mode, max |1 + omega (lam - 1)| = 0.85
    rates = np.array(rec.residuals[1:]) / np.array(rec.residuals[:-1])
    assert rates[-1] == pytest.approx(1 + omega * (LAM_STRONG.max() - 1), abs=1e-3)


def test_aitken_and_iqn_ils_reach_the_same_solution():
    A, b = matrix(LAM_STRONG, seed=5), np.random.default_rng(6).normal(size=N)
    conv = Convergence(RelativeNorm(1e-11), max_iterations=400)
    run_a, rec_a = one_step(A, b, Aitken(omega_initial=0.1, omega_max=1.0), conv)
    run_q, rec_q = one_step(A, b, IQNILS(LeastSquaresModel(q=0), omega=0.1), conv)
    assert rec_a.converged and rec_q.converged
    exact = direct(A, b)
    for run in (run_a, run_q):
        np.testing.assert_allclose(run.x["displacement"], exact, rtol=1e-8)
    np.testing.assert_allclose(run_a.x["displacement"], run_q.x["displacement"], rtol=1e-8)
    assert rec_q.iterations < rec_a.iterations


ALGORITHMS = {
    "gauss-seidel": lambda: GaussSeidel(0.5),
    "aitken": lambda: Aitken(0.1, 1.0),
    "iqn-ils q=0": lambda: IQNILS(LeastSquaresModel(q=0), omega=0.1),
    "iqn-ils q=3": lambda: IQNILS(LeastSquaresModel(q=3), omega=0.1),
}


@pytest.mark.parametrize("name", ALGORITHMS)
def test_every_algorithm_follows_the_direct_solution_in_time(name):
    """Every step of ``x = A x + b(t)`` converges to ``(I - A)^-1 b(t)``, the records say so."""
    A = matrix(LAM_MILD, seed=2)
    b = forcing(N)
    run = CoupledSolver(LinearFluid(A), LinearSolid(b, N), ALGORITHMS[name](), Linear(),
                        Convergence(RelativeNorm(1e-10) | AbsoluteNorm(1e-13), max_iterations=200), dt=0.1)
    run.initialise()
    records = run.run(5)
    assert [r.step for r in records] == [1, 2, 3, 4, 5]
    assert all(r.converged and r.residual == r.residuals[-1] and len(r.residuals) == r.iterations for r in records)
    for rec, (x, _y) in zip(records, run.history):
        assert rec.time == pytest.approx(0.1 * rec.step, rel=1e-15)
        exact = direct(A, b(rec.time))
        np.testing.assert_allclose(x["displacement"], exact, rtol=0, atol=1e-8 * np.abs(exact).max())


@pytest.mark.parametrize("predictor", [Constant, Linear, Quadratic])
@pytest.mark.parametrize("name", ALGORITHMS)
def test_restart_from_a_checkpoint_is_bit_for_bit(name, predictor):
    """4 steps == 2 steps, checkpoint (pickled), fresh objects restored, 2 steps."""
    A, b = matrix(LAM_MILD, seed=4), forcing(N, seed=7)

    def build():
        return CoupledSolver(LinearFluid(A), LinearSolid(b, N), ALGORITHMS[name](), predictor(),
                             Convergence(RelativeNorm(1e-9) | AbsoluteNorm(1e-12), max_iterations=200), dt=0.05)

    full = build()
    full.initialise()
    full.run(4)
    first = build()
    first.initialise()
    first.run(2)
    state = pickle.loads(pickle.dumps(first.save_checkpoint()))
    second = build()
    second.restore_checkpoint(state)
    second.run(2)
    assert [r.step for r in second.records] == [3, 4]
    history = first.history + second.history
    assert len(history) == 4
    for (x, y), (x2, y2) in zip(full.history, history):
        assert x == x2 and y == y2  # exact equality, every value
    assert full.records == first.records + second.records


def test_restore_with_another_time_step_is_an_input_error():
    A = matrix(LAM_MILD)
    run = CoupledSolver(LinearFluid(A), LinearSolid(np.ones(N), N), GaussSeidel(0.5), Constant(),
                        Convergence(RelativeNorm(1e-8)), dt=0.1)
    run.initialise()
    state = run.save_checkpoint()
    other = CoupledSolver(LinearFluid(A), LinearSolid(np.ones(N), N), GaussSeidel(0.5), Constant(),
                          Convergence(RelativeNorm(1e-8)), dt=0.2)
    with pytest.raises(InputError, match="dt = 0.1"):
        other.restore_checkpoint(state)


@pytest.mark.parametrize("make,name", [
    (lambda: GaussSeidel(omega=-0.5), "omega = -0.5"),
    (lambda: GaussSeidel(omega=0.0), "omega = 0.0"),
    (lambda: Aitken(omega_initial=-1.0), "omega_initial = -1.0"),
    (lambda: Aitken(omega_initial=0.5, omega_max=0.1), "omega_max = 0.1"),
    (lambda: IQNILS(omega=float("nan")), "omega = nan"),
    (lambda: IQNILS(LeastSquaresModel(q=-1)), "q = -1"),
    (lambda: IQNILS(LeastSquaresModel(q=1.5)), "q = 1.5"),
    (lambda: LeastSquaresModel(epsilon=2.0), "epsilon = 2.0"),
])
def test_bad_parameters_are_one_line_input_errors_naming_the_argument(make, name):
    with pytest.raises(InputError) as info:
        make()
    msg = str(info.value)
    assert msg.startswith(name) and "expected" in msg and "\n" not in msg


def test_components_of_the_wrong_kind_are_input_errors():
    A = matrix(LAM_MILD)
    fluid, solid = LinearFluid(A), LinearSolid(np.ones(N), N)
    conv = Convergence(RelativeNorm(1e-8))
    with pytest.raises(InputError, match="fluid = object: expected a Solver; missing initialise"):
        CoupledSolver(object(), solid, GaussSeidel(), Constant(), conv, dt=1.0)
    with pytest.raises(InputError, match="algorithm"):
        CoupledSolver(fluid, solid, "aitken", Constant(), conv, dt=1.0)
    with pytest.raises(InputError, match="predictor"):
        CoupledSolver(fluid, solid, GaussSeidel(), "linear", conv, dt=1.0)
    with pytest.raises(InputError, match="dt = -1"):
        CoupledSolver(fluid, solid, GaussSeidel(), Constant(), conv, dt=-1)


def test_a_solid_giving_other_blocks_is_an_input_error():
    """The solid must give back the fluid's input layout (Dirichlet-Neumann)."""
    A = matrix(LAM_MILD)

    class WrongSolid(LinearSolid):
        def solve(self, y):
            from venosus.coupling import Interface
            return Interface({"rotation": y["traction"]})

    run = CoupledSolver(LinearFluid(A), WrongSolid(np.ones(N), N), GaussSeidel(), Constant(),
                        Convergence(RelativeNorm(1e-8)), dt=1.0)
    run.initialise()
    with pytest.raises(InputError, match="solid output has blocks.*rotation.*expected.*displacement"):
        run.step()
