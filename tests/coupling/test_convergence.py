"""Convergence criteria, the iteration cap (raise or warn) and the step records."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from tests.coupling.linear_problem import LinearFluid, LinearSolid, matrix
from venosus.coupling import (
    IQNILS,
    AbsoluteNorm,
    And,
    Constant,
    Convergence,
    CoupledSolver,
    CouplingWarning,
    GaussSeidel,
    Or,
    RelativeNorm,
    StepRecord,
)
from venosus.errors import ConvergenceError, InputError


def test_absolute_relative_and_their_combinations():
    a, r = AbsoluteNorm(1e-6), RelativeNorm(1e-3)
    cases = [(1e-7, 1.0), (1e-5, 1.0), (1e-5, 1e-1), (1e-4, 1e-2)]
    for norm, first in cases:
        ok_a, ok_r = norm <= 1e-6, norm <= 1e-3 * first
        assert a.is_satisfied(norm, first) == ok_a
        assert r.is_satisfied(norm, first) == ok_r
        assert (a & r).is_satisfied(norm, first) == (ok_a and ok_r) == And(a, r).is_satisfied(norm, first)
        assert (a | r).is_satisfied(norm, first) == (ok_a or ok_r) == Or(a, r).is_satisfied(norm, first)
    assert RelativeNorm(1e-9).is_satisfied(0.0, 0.0)  # an exact first guess is converged


def diverging_run(on_max):
    A = matrix(np.linspace(-3.0, 0.5, 6))
    run = CoupledSolver(LinearFluid(A), LinearSolid(np.ones(6), 6), GaussSeidel(1.0), Constant(),
                        Convergence(RelativeNorm(1e-8), max_iterations=7, on_max=on_max), dt=1.0)
    run.initialise()
    return run


def test_the_cap_with_warn_gives_an_unconverged_record_and_a_warning():
    run = diverging_run("warn")
    with pytest.warns(CouplingWarning, match="did not converge in 7 iterations"):
        rec = run.step()
    assert rec.converged is False and rec.iterations == 7 and len(rec.residuals) == 7
    assert rec.residual == rec.residuals[-1] > rec.residuals[0]
    assert run.records == [rec] and run.n == 1  # the step was accepted with its last iterate


def test_the_cap_with_raise_is_a_convergence_error_with_iterations_and_residual():
    run = diverging_run("raise")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no warning on the way
        with pytest.raises(ConvergenceError) as info:
            run.step()
    assert info.value.iterations == 7 and info.value.residual > 0
    assert info.value.partial == [] and run.n == 0 and run.records == []  # nothing accepted


def test_a_converged_record_and_the_record_is_frozen():
    A = matrix(np.linspace(-0.5, 0.5, 6))
    run = CoupledSolver(LinearFluid(A), LinearSolid(np.ones(6), 6), IQNILS(), Constant(),
                        Convergence(RelativeNorm(1e-10), max_iterations=30), dt=1.0)
    run.initialise()
    rec = run.step()
    assert isinstance(rec, StepRecord) and rec.converged and rec.residual <= 1e-10 * rec.residuals[0]
    with pytest.raises(dataclasses.FrozenInstanceError):
        rec.converged = False


@pytest.mark.filterwarnings("ignore:overflow:RuntimeWarning")
def test_a_non_finite_residual_raises_even_with_warn():
    A = matrix(np.linspace(-1e200, 0.5, 6))
    run = CoupledSolver(LinearFluid(A), LinearSolid(np.ones(6), 6), GaussSeidel(1.0), Constant(),
                        Convergence(RelativeNorm(1e-8), max_iterations=50, on_max="warn"), dt=1.0)
    run.initialise()
    with pytest.raises(ConvergenceError, match="expected a finite value") as info:
        run.step()
    assert info.value.iterations < 50


@pytest.mark.parametrize("kwargs,name", [
    ({"max_iterations": 0}, "max_iterations = 0"),
    ({"max_iterations": 2.5}, "max_iterations = 2.5"),
    ({"on_max": "ignore"}, "on_max = 'ignore'"),
])
def test_bad_settings_are_input_errors(kwargs, name):
    with pytest.raises(InputError) as info:
        Convergence(RelativeNorm(1e-6), **kwargs)
    assert str(info.value).startswith(name)


@pytest.mark.parametrize("make,name", [(lambda: AbsoluteNorm(-1.0), "tolerance = -1.0"),
                                       (lambda: RelativeNorm(0.0), "tolerance = 0.0"),
                                       (lambda: Convergence(1e-6), "criterion = 1e-06"),
                                       (lambda: Or(), "Or()")])
def test_bad_criteria_are_input_errors(make, name):
    with pytest.raises(InputError) as info:
        make()
    assert str(info.value).startswith(name)
