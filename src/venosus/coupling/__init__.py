"""Partitioned fluid-solid coupling of black-box solvers (Sec. 3.2.3, Eqs. 3.16-3.24).

The components, each in its own module, named as the algorithms name them (after CoCoNuT):

* :mod:`~venosus.coupling.interface`: :class:`Interface`, the named blocks exchanged on the interface;
* :mod:`~venosus.coupling.solver`: the :class:`Solver` protocol (Dirichlet-Neumann: the fluid takes the
  displacement and gives the stress, Eq. 3.18; the solid the reverse, Eq. 3.19) and the fixed-point
  operator :class:`FixedPoint` ``x -> S(F(x))`` (Eq. 3.20);
* :mod:`~venosus.coupling.algorithms`: :class:`GaussSeidel` (constant relaxation), :class:`Aitken`
  (dynamic relaxation), :class:`IQNILS` (the quasi-Newton update of Eq. 3.24);
* :mod:`~venosus.coupling.models`: :class:`LeastSquaresModel`, the IQN-ILS inverse-Jacobian model
  (economy QR with filtering, reuse of ``q`` time steps);
* :mod:`~venosus.coupling.predictors`: :class:`Constant`, :class:`Linear`, :class:`Quadratic`;
* :mod:`~venosus.coupling.convergence`: :class:`AbsoluteNorm`, :class:`RelativeNorm` (``&``, ``|``),
  :class:`Convergence` (the iteration cap: raise or warn), :class:`StepRecord`;
* :mod:`~venosus.coupling.coupled`: :class:`CoupledSolver`, the time loop, with checkpoints;
* :mod:`~venosus.coupling.tube1d`: the 1D flexible tube (:class:`TubeFlow`, :class:`TubeWall`), the
  test case of coupling codes;
* :mod:`~venosus.coupling.pulse`: the pressure pulse's arrival at two probes and its speed, the
  benchmarks' measurement against Moens-Korteweg.

Only numpy and scipy: the 3D fluid and solid on DOLFINx will implement :class:`Solver`. See
docs/coupling.md.

>>> from venosus.coupling import (CoupledSolver, IQNILS, LeastSquaresModel, Linear, Convergence,
...                               RelativeNorm, TubeFlow, TubeWall)
>>> run = CoupledSolver(TubeFlow(), TubeWall(), IQNILS(LeastSquaresModel(q=5)), Linear(),
...                     Convergence(RelativeNorm(1e-6)), dt=1e-4)
>>> run.initialise()
>>> records = run.run(5)
>>> all(r.converged for r in records)
True
"""

from venosus.coupling.algorithms import IQNILS, Aitken, CouplingAlgorithm, GaussSeidel
from venosus.coupling.convergence import (
    AbsoluteNorm,
    And,
    Convergence,
    CouplingWarning,
    Criterion,
    Or,
    RelativeNorm,
    StepRecord,
)
from venosus.coupling.coupled import Checkpoint, CoupledSolver
from venosus.coupling.interface import Interface
from venosus.coupling.models import LeastSquaresModel, filtered_qr
from venosus.coupling.predictors import Constant, Linear, Predictor, Quadratic
from venosus.coupling.solver import FixedPoint, Solver, check_solver
from venosus.coupling.tube1d import PressurePulse, TubeFlow, TubeParameters, TubeWall

__all__ = [
    "IQNILS",
    "AbsoluteNorm",
    "Aitken",
    "And",
    "Checkpoint",
    "Constant",
    "Convergence",
    "CoupledSolver",
    "CouplingAlgorithm",
    "CouplingWarning",
    "Criterion",
    "FixedPoint",
    "GaussSeidel",
    "Interface",
    "LeastSquaresModel",
    "Linear",
    "Or",
    "Predictor",
    "PressurePulse",
    "Quadratic",
    "RelativeNorm",
    "Solver",
    "StepRecord",
    "TubeFlow",
    "TubeParameters",
    "TubeWall",
    "check_solver",
    "filtered_qr",
]
