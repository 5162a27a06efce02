"""The implicit lumped-end coupling (venosus.threed.interface_solve), on closed forms: no DOLFINx."""

import numpy as np
import pytest

from venosus.errors import ConvergenceError
from venosus.threed import interface_solve

NAMES = ["IUV", "DV", "LPV"]
#: a flow-pressure Jacobian of the kind the 3D side gives (m^3/s per Pa): a unit pressure on one face
#: drives flow out of the others; columns sum to zero (mass conservation)
G = np.array([[-2.0, 1.2, 0.8], [1.2, -1.5, 0.3], [0.8, 0.3, -1.1]]) * 1e-8
P0 = np.array([900.0, 700.0, 850.0])
Q0 = np.array([-1.6e-6, 0.65e-6, 0.95e-6])


def linear_ends(a, b):
    return lambda Q, P3: {k: (a[i], b[i]) for i, k in enumerate(NAMES)}


def test_linear_ends_give_the_closed_form_pressures():
    a, b = np.array([1000.0, 400.0, 600.0]), np.array([-2e7, 3e8, 2.5e8])
    P, its, res = interface_solve.solve(linear_ends(a, b), NAMES, P0, Q0, G, rtol=1e-12)
    # P = a + b (Q0 + G (P - P0))  <=>  (I - diag(b) G) P = a + diag(b) (Q0 - G P0)
    exact = np.linalg.solve(np.eye(3) - np.diag(b) @ G, a + b * (Q0 - G @ P0))
    assert P == pytest.approx(exact, rel=1e-10)
    assert its == 2 and res < 1e-12  # one Newton step is exact for affine ends; the second confirms


def test_pressure_dependent_impedance_converges_quadratically_and_the_cap_raises():
    b0 = np.array([-2e7, 3e8, 2.5e8])

    def ends(Q, P3):  # Zc(P*) falls with the pressure as a tube stiffens (Eq. 8.25's dependence)
        return {k: (500.0, b0[i] / (1.0 + P3[k] / 1000.0)) for i, k in enumerate(NAMES)}

    P, its, res = interface_solve.solve(ends, NAMES, P0, Q0, G, rtol=1e-10)
    Q = Q0 + G @ (P - P0)
    coef = ends(dict(zip(NAMES, Q)), dict(zip(NAMES, P)))
    assert P == pytest.approx([coef[k][0] + coef[k][1] * q for k, q in zip(NAMES, Q)], rel=1e-9)
    assert 2 <= its <= 6
    with pytest.raises(ConvergenceError, match="did not converge in 1 Newton") as err:
        interface_solve.solve(ends, NAMES, P0, Q0, G, rtol=1e-10, max_iter=1)
    assert err.value.iterations == 1 and err.value.residual > 1e-10


def test_linearised_is_exact_for_ends_that_do_not_depend_on_the_mean_pressure():
    a, b = np.array([1000.0, 400.0, 600.0]), np.array([-2e7, 3e8, 2.5e8])
    at, bt = interface_solve.linearised(linear_ends(a, b), NAMES, P0, Q0, P0 + 3.0)
    assert at == pytest.approx(a, rel=1e-12) and bt == pytest.approx(b, rel=1e-12)


def test_linearised_ends_with_the_flows_of_the_3d_side_converge_quadratically_to_the_root():
    """Each iteration solves the 3D side (here Q = Q0 + G (P - P0)) together with the linearised face
    laws P = a~ + b~ Q, as the Krylov solver's operator does; the iterates converge to the root of the
    full laws P = a(P*) + b(P*) Q with P* = P, the errors falling quadratically."""
    b0 = np.array([-2e7, 3e8, 2.5e8])

    def ends(Q, P3):  # Zc(P*) falls with the pressure as a tube stiffens (Eq. 8.25's dependence)
        return {k: (500.0 + 0.2 * P3[k], b0[i] / (1.0 + P3[k] / 1000.0)) for i, k in enumerate(NAMES)}

    root, _, _ = interface_solve.solve(ends, NAMES, P0, Q0, G, rtol=1e-14)
    P, errors = P0.copy(), []
    for _ in range(4):
        Q = Q0 + G @ (P - P0)
        at, bt = interface_solve.linearised(ends, NAMES, P, Q, P)
        # the coupled linear problem: P = at + bt (Q0 + G (P - P0))
        P = np.linalg.solve(np.eye(3) - np.diag(bt) @ G, at + bt * (Q0 - G @ P0))
        errors.append(float(np.max(np.abs(P - root))))
    assert errors[-1] < 1e-9 * np.max(np.abs(root))
    assert errors[1] < 0.05 * errors[0] and errors[2] < 1e-3 * errors[1]  # quadratic, not linear
    # the root is kept: linearised about the root it returns laws that the root satisfies
    Qr = Q0 + G @ (root - P0)
    at, bt = interface_solve.linearised(ends, NAMES, root, Qr, root)
    assert at + bt * Qr == pytest.approx(root, rel=1e-12)
