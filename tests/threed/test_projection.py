"""The pressure-correction step (venosus.threed.projection) on the Womersley tube: Poiseuille and
Womersley against their closed forms (pipe.run_steady, pipe.run_womersley), the observed orders of
backward Euler and BDF2, the face laws closed exactly within the step, mass conservation of the face
flows, and a stiff compliant end (the ramp's) followed without growth."""

import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402, F401 (before DOLFINx)

pytest.importorskip("dolfinx")
pytest.importorskip("gmsh")

import numpy as np  # noqa: E402

from venosus import lumped  # noqa: E402
from venosus.errors import InputError  # noqa: E402
from tests.threed.tube import CASE, COMM  # noqa: E402
from tests.threed.tube import solver as _solver  # noqa: E402
from venosus.threed import pipe  # noqa: E402
from venosus.threed.coupling import LumpedEnd  # noqa: E402


def test_poiseuille_with_a_resistance_outlet():
    """The steady march (dt 0.05 s) ends at Hagen-Poiseuille's pressure drop and flow, coupled with the
    lumped resistance, within 0.1 % (the coupled solvers' tolerance is 1 %), and h within 0.01 of 1/2."""
    res = pipe.run_steady(COMM, CASE, dt=0.05, tol=1e-5, solver="projection")
    assert res["err_dp"] < 1e-3 and res["err_Q"] < 1e-3
    assert abs(res["h"] - 0.5) < 0.01


def test_womersley_with_bdf2_within_the_projections_measured_tolerances():
    """Womersley flow with the lumped outlet, BDF2 at 80 steps per period, against the closed form: the
    projection's errors (measured 1.8 % in the pressure drop, 2.8 % in the flow, 1.5 % in h, 4.8 % in the
    profile) are far above the coupled solvers' (0.05-0.1 % with BDF2, docs/threed.md), which the
    tolerances here bound; backward Euler at 40 steps is worse (3.7 % in the pressure drop)."""
    bdf2 = pipe.run_womersley(COMM, CASE, steps_per_period=80, periods=0.5, solver="projection", scheme="bdf2")
    be = pipe.run_womersley(COMM, CASE, steps_per_period=40, periods=0.5, solver="projection", scheme="be")
    assert bdf2["err_dp"] < 0.025 and bdf2["err_Q"] < 0.04 and bdf2["err_h"] < 0.02
    assert bdf2["err_profile"] < 0.05
    assert bdf2["err_dp"] < be["err_dp"]


def test_the_face_laws_hold_exactly_and_the_face_flows_conserve_mass(tube):
    """After each step the face pressures are those of the face laws at the step's own flows (the
    implicit coupling: P_out = R Q_out of the resistance, P_in prescribed) to round-off, and the outward
    face flows sum to zero (the weak flows of the harmonic functions, which sum to one)."""
    ns = _solver(tube, solver="projection", dt=CASE.period / 40)
    R = CASE.R_out
    for _ in range(4):
        ns.step(lambda Q, P3: {"in": (CASE.P_in, 0.0), "out": (0.0, R)})
        q_out, q_in = ns.flow("out"), ns.flow("in")
        assert q_out > 0
        assert ns.face_pressure["out"] == pytest.approx(R * q_out, rel=1e-10)
        assert ns.mean_pressure("out") == pytest.approx(R * q_out, rel=1e-8)
        assert ns.mean_pressure("in") == pytest.approx(CASE.P_in, rel=1e-10)
        assert abs(q_in + q_out) < 1e-10 * q_out


def test_a_stiff_compliant_inlet_is_followed_without_growth(tube):
    """The IUV's end on the tube's inlet: a UV compartment (a flow source Q0 filling a compliance, Eq.
    8.15) whose compliance is the initialisation ramp's, Table 8.3's 0.3 ml/mmHg scaled by 1e-3, so
    that its face law ``P = a + (dt / C) Q_out`` is about a thousand times steeper than the tube and
    outlet resistance: the projection's inflow follows the lagged LU's (the monolithic step, the same
    face laws) within 3 % of Q0 in the first steps from rest and 0.1 % from the tenth on, and the inlet pressure ends within 1 % of
    its steady value (R_hp + R_out) Q0 (closed form)."""
    from venosus.units import ML_PER_MMHG

    dt = CASE.period / 40
    q0 = 0.5 * CASE.P_in / (CASE.R_hp + CASE.R_out)
    C = 1e-3 * 0.3 * ML_PER_MMHG
    assert dt / C > 100 * (CASE.R_hp + CASE.R_out)  # the steep face law this test is about
    out = {}
    for name in ("projection", "lagged"):
        ns = _solver(tube, solver=name, dt=dt)
        uv = lumped.UVCompartment(C=C, Zc=0.0, Q0=q0)
        inlet = LumpedEnd(uv, uv.state_at(0.0, q=0.0, q0=0.0))
        outlet = LumpedEnd(lumped.Resistance(R=CASE.R_out), lumped.Resistance(R=CASE.R_out).steady_state(0.0))
        q = []
        for n in range(40):
            t_new = ns.t + dt
            ns.step(lambda Q, P3: {"in": inlet.coefficients(t_new, dt), "out": outlet.coefficients(t_new, dt)})
            inlet.accept(ns.flow("in"), t_new, dt)
            outlet.accept(ns.flow("out"), t_new, dt)
            q.append(-ns.flow("in"))
        out[name] = (np.array(q), ns.mean_pressure("in"))
    gap = np.abs(out["projection"][0] - out["lagged"][0])
    assert np.max(gap[:5]) < 0.03 * q0 and np.max(gap[10:]) < 1e-3 * q0  # measured: 2.5 % at the start
    assert out["projection"][1] == pytest.approx((CASE.R_hp + CASE.R_out) * q0, rel=0.01)


def test_the_projection_refuses_a_moving_mesh(tube):
    ns = _solver(tube, solver="projection")
    with pytest.raises(InputError, match="rigid meshes"):
        ns.mesh_moved()
