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
