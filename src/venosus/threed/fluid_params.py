"""The flow solver's parameters (:class:`venosus.threed.fluid.NavierStokes`): the fluid, the step,
the linear solver and its tolerances, checked once when they are made."""

from __future__ import annotations

from dataclasses import dataclass

from venosus.errors import InputError
from venosus.threed import choices


@dataclass(frozen=True)
class FluidParams:
    rho: float = 1060.0     # kg/m^3 (Sec. 8.2.2)
    mu: float = 4.0e-3      # Pa s (4.0 cP)
    dt: float = 5.0e-3      # s (Sec. 8.2.2)
    beta: float = 1.0       # backflow stabilisation factor
    rtol: float = 1e-5      # nonlinear tolerance (relative velocity update and interface residual)
    max_iter: int = 40
    quadrature_degree: int = 4
    solver: str = "direct"  # "direct" (MUMPS), "lagged" (GMRES + lagged MUMPS LU), "compressed" (the same,
    #                         single precision with block low-rank compression), "krylov" (Schur split), or
    #                         "auto" (lagged or compressed by the number of unknowns: choices.resolve)
    scheme: str = "be"      # time levels: "be" (backward Euler) or "bdf2" (second order)
    ksp_rtol: float = 1e-8  # lagged and Krylov: relative tolerance of each linear solve
    ksp_max_it: int = 400   # lagged and Krylov
    refactor_every: int = 50  # lagged only: steps between factorisations at most
    lag_max_it: int = 40    # lagged only: refactorise after a solve that needed more GMRES iterations
    jacobian_every: int = 10  # krylov only: steps between refreshes of the unit-pressure responses
    schur: str = "pcd"      # krylov only: Schur complement approximation, "pcd" or "cc" (venosus.threed.schur)
    compression: float = 1e-4  # compressed only: block low-rank dropping tolerance of the factors (MUMPS CNTL(7))
    newton: bool = True     # implicit convection: Newton linearisation; False: Picard (Oseen)
    convection: str = "implicit"  # "implicit" (iterated to rtol), "extrapolated" (w from the last two
    #                               levels: one matrix per step, the iterations only close the lumped coupling)
    #                               or "linearised" (one Newton step of the convection about that w)

    def __post_init__(self):
        choices.check(self.solver, self.scheme, self.convection, self.schur)
        for name in ("refactor_every", "lag_max_it", "max_iter", "ksp_max_it"):
            if getattr(self, name) < 1:
                raise InputError(f"fluid parameter {name} must be >= 1, got {getattr(self, name)}")
        if not 0 < self.compression < 0.1:
            raise InputError(f"fluid parameter compression must be in (0, 0.1), got {self.compression}")
        for name in ("rho", "mu", "dt", "rtol", "ksp_rtol"):
            if not getattr(self, name) > 0:
                raise InputError(f"fluid parameter {name} must be > 0, got {getattr(self, name)}")
