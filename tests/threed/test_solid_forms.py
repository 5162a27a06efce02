"""The wall's forms (venosus.threed.solid_forms): the closed-form stresses against UFL's own
derivatives of Eq. 8.12's energy and of the incompressibility term, on a deformed P2 cube."""

import numpy as np
import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402

pytest.importorskip("dolfinx")

import venosus.threed  # noqa: E402,F401  (h5py before dolfinx)


@pytest.mark.parametrize("name", ["DV", "LPV_IUV"])
def test_the_closed_form_stresses_are_the_derivatives_of_the_energy(name):
    """``first_piola`` is d psi / d F of ``strain_energy`` and ``pressure_stress`` the derivative of
    p (J - 1): the residual vectors built from them equal those of UFL's automatic derivative of the
    potential, to rounding, at a state well into the exponential part of Eq. 8.12 (I1 - 3 about 0.5)."""
    import basix.ufl
    import ufl
    from dolfinx import fem, mesh
    from dolfinx.fem.petsc import assemble_vector

    from venosus.threed.solid_forms import WallMaterial, first_piola, pressure_stress, strain_energy

    m = WallMaterial.from_thesis(name)
    msh = mesh.create_unit_cube(MPI.COMM_WORLD, 2, 2, 2)
    cell = msh.basix_cell()
    W = fem.functionspace(msh, basix.ufl.mixed_element([basix.ufl.element("Lagrange", cell, 2, shape=(3,)),
                                                        basix.ufl.element("Lagrange", cell, 1)]))
    w = fem.Function(W)
    w.sub(0).interpolate(lambda x: np.vstack([0.25 * x[0] + 0.05 * x[1] ** 2, 0.2 * x[1] - 0.03 * x[0] * x[2],
                                              -0.1 * x[2] + 0.04 * x[0] ** 2]))
    w.sub(1).interpolate(lambda x: 300.0 + 200.0 * x[0])
    u, p = ufl.split(w)
    test = ufl.TestFunction(W)
    v, q = ufl.split(test)
    dx = ufl.Measure("dx", domain=msh, metadata={"quadrature_degree": 4})
    F = ufl.Identity(3) + ufl.grad(u)
    potential = strain_energy(F.T * F, m) * dx - p * (ufl.det(F) - 1) * dx
    reference = ufl.derivative(potential, w, test)
    closed = (ufl.inner(first_piola(F, m), ufl.grad(v)) - ufl.inner(pressure_stress(p, F), ufl.grad(v))
              - q * (ufl.det(F) - 1)) * dx
    a, b = (assemble_vector(fem.form(r)) for r in (reference, closed))
    for x in (a, b):
        x.assemble()
    I1 = fem.assemble_scalar(fem.form(ufl.inner(F, F) * dx))  # the cube's volume is 1: the mean I1
    assert I1 - 3 > 0.3  # the exponential part is active
    assert a.norm() > 0 and (a - b).norm() <= 1e-12 * a.norm()
