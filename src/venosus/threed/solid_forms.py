"""The forms and solver options of the wall solid (:mod:`venosus.threed.solid` and its dynamic and
linear-elastic kin): the material of Eq. 8.12 as a pure function of ``C`` (Table 8.2), the lumen
pressure as a follower load, the end constraints of Sec. 8.2.2 by penalty, the Newton options.
UFL and DOLFINx are imported inside the functions."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: penalty of the end constraints, relative to c1_max / H (a choice; its effect is measured in the tests)
PENALTY_FACTOR = 1e6


@dataclass(frozen=True)
class WallMaterial:
    """``c1, k1`` (Pa) and ``k2`` (-) of Eq. 8.12 (Table 8.2)."""

    c1: float
    k1: float
    k2: float

    @classmethod
    def from_thesis(cls, name: str) -> WallMaterial:
        """Table 8.2's ``"LPV_IUV"`` or ``"DV"`` row."""
        from venosus.thesis import INPUTS

        m = INPUTS.material(name)
        return cls(m.c1_Pa, m.k1_Pa, m.k2)


def strain_energy(C, m: WallMaterial):
    """Eq. 8.12 as a UFL expression of the right Cauchy-Green tensor ``C``."""
    import ufl

    x = ufl.tr(C) - 3
    return m.c1 * x + m.k1 / (2 * m.k2) * (ufl.exp(m.k2 * x ** 2) - 1)


def follower_load(mesh, P, F, v, ds_inner):
    """The lumen pressure ``P`` as a follower load on the reference surface, ``int P J F^-T N . v dA``
    (its sign as a residual term: the pressure pushes the wall outwards)."""
    import ufl

    N = ufl.FacetNormal(mesh)
    return P * ufl.det(F) * ufl.dot(ufl.inv(F).T * N, v) * ds_inner


def penalty_modulus(wall) -> float:
    """``beta = penalty_factor * c1_max / H`` of the end constraints (Pa/m)."""
    return wall.config.penalty_factor * max(m.c1 for m in wall.materials.values()) / wall.thickness


def end_penalty(mesh, ends, beta, s, u, v, ds):
    """The end constraints of Sec. 8.2.2 by penalty, ``sum_e int beta [(u.n - s dL)(v.n) +
    (u.e_theta)(v.e_theta)] dA`` (``s`` the fraction of the end displacements applied).

    The penalty, the frames and ``dL`` enter as constants, not literals, so that the compiled form is
    the same for every geometry with these face tags and is compiled once (with literals, each new
    geometry of ``dv unload``'s iterations was a new form for the compiler)."""
    import ufl
    from dolfinx import fem

    def const(value):
        return fem.Constant(mesh, np.asarray(value, dtype=float))

    X = ufl.SpatialCoordinate(mesh)
    b = const(beta)
    constraint = 0
    for e in ends:
        n, c = const(e.normal), const(e.centre)
        eps2, dL = const((1e-6 * e.radius) ** 2), const(e.dL)
        rvec = (X - c) - ufl.dot(X - c, n) * n
        et = ufl.cross(n, rvec) / ufl.sqrt(ufl.dot(rvec, rvec) + eps2)
        constraint += b * ((ufl.dot(u, n) - s * dL) * ufl.dot(v, n)
                           + ufl.dot(u, et) * ufl.dot(v, et)) * ds(e.tag)
    return constraint


def newton_options(cfg: SolidConfig) -> dict:
    """The PETSc options of the Newton solve (SNES, backtracking line search, MUMPS LU)."""
    return {"snes_type": "newtonls", "snes_linesearch_type": "bt",
            "snes_rtol": cfg.rtol, "snes_atol": cfg.atol, "snes_stol": 0.0,
            "snes_max_it": cfg.max_iterations, "ksp_type": "preonly", "pc_type": "lu",
            "pc_factor_mat_solver_type": "mumps"}


#: SNES options on top of :func:`newton_options`: the Jacobian and its LU made at
#: the first iteration of the first step and kept (modified Newton; exact for a linear wall at a
#: constant dt), a full step each iteration (no line search: the residual is exact, the step is not)
LAGGED = {"snes_lag_jacobian": -2, "snes_lag_jacobian_persists": True, "snes_lag_preconditioner": -2,
          "snes_lag_preconditioner_persists": True, "snes_linesearch_type": "basic"}


def destroy_problem(problem) -> None:
    """Destroy the PETSc objects of a DOLFINx ``NonlinearProblem`` now (its SNES with the MUMPS factors,
    matrices, vectors), on every rank together: the destroys are collective, and left to the garbage
    collector the ranks do them in different orders (the walls' ``close``)."""
    for obj in (problem.solver, problem.A, problem.P_mat, problem.b, problem.x):
        if obj is not None:
            obj.destroy()
