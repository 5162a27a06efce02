"""The names of the 3D flow solvers and time schemes (no DOLFINx: configs and the CLI check them).

* ``SOLVERS``: one saddle-point system per nonlinear iteration (:mod:`venosus.threed.fluid`, linear
  solvers of :mod:`venosus.threed.linsolve`): ``direct`` (MUMPS LU each iteration), ``lagged`` (GMRES
  with a lagged MUMPS LU), ``compressed`` (the same with a single-precision block-low-rank LU),
  ``krylov`` (FGMRES with a Schur field split); ``LAGGED`` are the ones that keep a factorisation;
* ``SCHEMES``: ``be`` (backward Euler) and ``bdf2`` (second-order backward differences);
* ``CONVECTION``: ``implicit`` (the convection iterated to the tolerance within each step) and
  ``extrapolated`` (the convecting velocity extrapolated from the last two levels: a linear step).
"""

SOLVERS = ("direct", "lagged", "compressed", "krylov")
LAGGED = ("lagged", "compressed")
SCHEMES = ("be", "bdf2")
CONVECTION = ("implicit", "extrapolated")


def check(solver: str, scheme: str, convection: str) -> None:
    """Raise :class:`~venosus.errors.InputError` naming the first unknown solver, scheme or convection."""
    from venosus.errors import InputError

    for what, value, known in (("solver", solver, SOLVERS), ("time scheme", scheme, SCHEMES),
                               ("convection", convection, CONVECTION)):
        if value not in known:
            raise InputError(f"{what} {value!r}: expected one of {', '.join(known)}")
