"""The names of the 3D flow solvers and time schemes (no DOLFINx: configs and the CLI check them).

* ``SOLVERS``: one saddle-point system per nonlinear iteration (:mod:`venosus.threed.fluid`, linear
  solvers of :mod:`venosus.threed.linsolve`): ``direct`` (MUMPS LU each iteration), ``lagged`` (GMRES
  with a lagged MUMPS LU), ``compressed`` (the same with a single-precision block-low-rank LU),
  ``krylov`` (FGMRES with a Schur field split); ``LAGGED`` are the ones that keep a factorisation;
  ``PROJECTION``: the pressure-correction step of :mod:`venosus.threed.projection` instead;
* ``SCHEMES``: ``be`` (backward Euler) and ``bdf2`` (second-order backward differences);
* ``CONVECTION``: ``implicit`` (the convection iterated to the tolerance within each step) and
  ``extrapolated`` (the convecting velocity extrapolated from the last two levels: a linear step) and
  ``linearised`` (Newton's linearisation of the convection about that extrapolated velocity: a linear
  step too, with the velocity components coupled).
"""

SOLVERS = ("direct", "lagged", "compressed", "krylov")
LAGGED = ("lagged", "compressed")
#: the pressure-correction step (:mod:`venosus.threed.projection`): no saddle-point system, the
#: convection extrapolated, rigid meshes only
PROJECTION = "projection"
#: what a run may ask for: a solver, or ``auto`` (:func:`resolve`)
SOLVER_CHOICES = ("auto",) + SOLVERS + (PROJECTION,)
#: ``auto`` takes ``compressed`` from this many P2-P1 unknowns on (measured, case 2, 1 rank, beside
#: other jobs: grid 2, 192 k dofs, 12.2 s per step and 1.7 GB against the lagged LU's 15.9 s and 2.7 GB;
#: grid 3, 739 k dofs, 63 s and 6.6 GB against 111 s and 13.8 GB; docs/threed.md, Flow solvers)
AUTO_COMPRESSED_DOFS = 150_000
#: ... and ``krylov`` from this many on: the LU's fill grows faster than the unknowns (grid 4, 1.54 M
#: dofs, projects to about 20 GB compressed), the Krylov split's memory like the unknowns (grid 3: 5.5 GB,
#: its iterations per solve not growing from grid 2 to 3; docs/threed.md, Flow solvers)
AUTO_KRYLOV_DOFS = 1_000_000


def resolve(solver: str, dofs: int, convection: str = "implicit") -> str:
    """The solver a run uses: ``solver`` itself, or for ``auto`` the lagged LU below
    :data:`AUTO_COMPRESSED_DOFS` unknowns and the Krylov split from :data:`AUTO_KRYLOV_DOFS` on; in
    between the compressed LU, or with ``extrapolated`` or ``linearised`` convection (one linear system
    per step) the Krylov split (measured with BDF2: grid 2, a cycle in 370 s against the lagged LU's 511 s
    with extrapolated convection, 493 s with linearised against the lagged LU's 555 s with implicit;
    grid 3, 22.4 s per step against the compressed LU's 49.8 s; with implicit Newton convection it needs
    twice the iterations and the LUs are faster)."""
    if solver != "auto":
        return solver
    if dofs >= AUTO_KRYLOV_DOFS:
        return "krylov"
    if dofs >= AUTO_COMPRESSED_DOFS:
        return "krylov" if convection in LINEAR_STEP else "compressed"
    return "lagged"


#: the ``krylov`` solver's Schur complement approximations (:mod:`venosus.threed.schur`): pressure
#: convection-diffusion and Cahouet-Chabard
SCHUR_CHOICES = ("pcd", "cc")

SCHEMES = ("be", "bdf2")
CONVECTION = ("implicit", "extrapolated", "linearised")
#: the convection treatments whose step is one linear system
LINEAR_STEP = ("extrapolated", "linearised")


def check(solver: str, scheme: str, convection: str, schur: str = "pcd") -> None:
    """Raise :class:`~venosus.errors.InputError` naming the first unknown solver, scheme, convection or
    Schur approximation."""
    from venosus.errors import InputError

    for what, value, known in (("solver", solver, SOLVER_CHOICES), ("time scheme", scheme, SCHEMES),
                               ("convection", convection, CONVECTION), ("schur", schur, SCHUR_CHOICES)):
        if value not in known:
            raise InputError(f"{what} {value!r}: expected one of {', '.join(known)}")
