"""The dynamic wall (venosus.threed.solid_dynamic): energy with rho_inf = 1 and < 1, the step-loaded tube
against the static solver and the breathing-mode period, checkpoint/restore, a Newton failure.

All on the DV tube of tests/threed/test_solid.py, one P2 layer through the wall and one cell along it
(L = H; the solution is uniform along the tube): 738 cells, 5.6k displacement dofs."""

import numpy as np
import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402

pytest.importorskip("dolfinx")
pytest.importorskip("gmsh")

import venosus.threed  # noqa: E402,F401
from venosus.errors import ConvergenceError  # noqa: E402
from venosus.threed.solid import WallMaterial  # noqa: E402
from venosus.threed.solid_dynamic import DynamicWall  # noqa: E402
from venosus.threed.solid_tube import tube_mesh, tube_solid  # noqa: E402
from venosus.units import MMHG  # noqa: E402
from venosus.wall.materials import IsoExp  # noqa: E402
from venosus.wall.tube import TubeGeometry, inflate  # noqa: E402

RI, H = 1.3e-3, 2 * 1.3e-3 / 18.0
L = H
MAT = WallMaterial.from_thesis("DV")
RHO = 1200.0


@pytest.fixture(scope="module")
def data():
    return tube_mesh(MPI.COMM_WORLD, RI, H, L, 1)


def wall(data, **kw):
    return DynamicWall(tube_solid(data, MAT, RI, H, L, 1.0), **kw)


def breathing_period(P: float) -> float:
    """The small-amplitude breathing period (s) of the tube pre-stressed at ``P`` (Pa), plane strain.

    Incompressibility makes the axisymmetric plane motion one-degree-of-freedom, ``r^2 = R^2 + r_i^2 -
    R_i^2`` (Knowles, Q. Appl. Math. 18 (1960) 71-77, radial oscillations of an incompressible tube):
    kinetic energy ``pi rho L r_i^2 ln(r_o / r_i) rdot_i^2``, stiffness about the equilibrium ``2 pi L
    r_i dP/dr_i`` from the static pressure-radius curve, so ``omega^2 = (dP/dr_i) / (rho r_i ln(r_o /
    r_i))``; thin and linear it is the ring frequency ``omega = sqrt(E_eff / rho) / r`` with ``E_eff =
    4 mu``. ``dP/dr_i`` by a central difference of :func:`venosus.wall.tube.inflate`."""
    dP = 0.01 * MMHG
    Ps = np.array([max(P - dP, 0.0), P + dP, P])
    ri = inflate(IsoExp.from_ck(MAT.c1, MAT.k1, MAT.k2), TubeGeometry.from_thickness(RI, H), 1.0, Ps).ri
    ro = np.sqrt(ri[2] ** 2 + (RI + H) ** 2 - RI ** 2)
    omega = np.sqrt((Ps[1] - Ps[0]) / (ri[1] - ri[0]) / (RHO * ri[2] * np.log(ro / ri[2])))
    return 2 * np.pi / omega


def radial_velocity(V):
    """``v = V R_i / r e_r``: divergence-free, so compatible with the incompressibility."""
    def f(x):
        r2 = x[0] ** 2 + x[1] ** 2
        return np.vstack([V * RI * x[0] / r2, V * RI * x[1] / r2, 0 * x[0]])
    return f


def free_energy(data, rho_inf, steps=30):
    w = wall(data, rho_inf=rho_inf)
    w.set_velocity(radial_velocity(0.08))   # about 5 % radius amplitude
    dt = breathing_period(0.0) / 20
    E = [w.energy()]
    for _ in range(steps):
        w.step(dt, 0.0)
        E.append(w.energy())
    return np.asarray(E) / E[0] - 1, w


def test_energy_is_conserved_with_rho_inf_1(data):
    """No load, an initial radial velocity, 30 steps of T/20 (1.5 periods of the breathing mode):
    kinetic + strain energy within 0.5 % (measured: at most 0.17 %, an O(dt^2) drift-and-wobble of
    the nonlinear midpoint evaluation; the trapezoidal rule conserves a linear system's energy exactly)."""
    err, w = free_energy(data, 1.0)
    assert np.max(np.abs(err)) < 5e-3, err
    assert np.max(np.abs(err)) > 1e-6  # the test sees a real motion with nonlinear terms
    assert all(r.residual < 1e-8 and r.iterations >= 1 for r in w.reports)


def test_energy_decays_with_rho_inf_below_1(data):
    """rho_inf = 0.5: the first step removes 1 % (the high-frequency content of the projected initial
    velocity), then the energy decays by windows of half a period (measured maxima -0.96, -1.44,
    -1.74 %; step by step it is not monotone: the endpoint energy of the alpha method is no Lyapunov
    function) -- about 2 % after 1.5 periods against 0.12 % with rho_inf = 1."""
    err, _ = free_energy(data, 0.5)
    windows = [err[1:11].max(), err[11:21].max(), err[21:31].max()]
    assert windows[0] < -5e-3 and windows[1] < windows[0] and windows[2] < windows[1], windows
    assert err[-1] < -1.5e-2


@pytest.mark.slow  # 76 s on the 2-core machine under load (the static solve to 6 mmHg is 45 s of it)
def test_step_load_oscillates_about_the_static_solution(data):
    """Pre-stressed at 5 mmHg, the pressure raised to 6 mmHg at once and held (rho_inf = 1, dt = T/20
    of the hand estimate, 1.5 periods). The mean inner radius over one period is StaticWall's at 6 mmHg
    within 0.2 % (measured -0.036 %; StaticWall itself is within 0.5 % of venosus.wall.tube); the period
    is the breathing estimate's within 3 % (measured +1.2 %, of which the trapezoidal period elongation
    (omega dt)^2 / 12 = 0.8 %; the rest is the mesh and the finite amplitude)."""
    static = tube_solid(data, MAT, RI, H, L, 1.0)
    static.load(6 * MMHG)
    r_static = static.inner_radius("end")
    T = breathing_period(6 * MMHG)
    w = DynamicWall.from_static(static, 5 * MMHG, stretch=False, rho_inf=1.0)
    dt = T / 20
    t, r = [0.0], [w.inner_radius("end")]
    for _ in range(30):
        w.step(dt, 6 * MMHG)
        t.append(w.t)
        r.append(w.inner_radius("end"))
    t, r = np.asarray(t), np.asarray(r)
    x = r - 0.5 * (r.max() + r.min())
    up = [t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])
          for i in range(len(x) - 1) if x[i] < 0 <= x[i + 1]]
    assert len(up) == 2, up
    period = up[1] - up[0]
    one = (t >= up[0]) & (t < up[1])
    mean = np.trapezoid(r[one], t[one]) / (t[one][-1] - t[one][0])
    assert abs(mean / r_static - 1) < 2e-3, (mean, r_static)
    assert abs(period / T - 1) < 3e-2, (period, T)
    assert r.max() / r.min() - 1 > 5e-3  # a real oscillation (measured max / min - 1 = 1.3 %)


def test_checkpoint_and_restore_are_exact(data):
    """4 steps == 2 steps, checkpoint, restore into a new wall, 2 steps (bit for bit)."""
    dt = 2e-4
    a = wall(data)
    a.set_velocity(radial_velocity(0.05))
    for _ in range(2):
        a.step(dt, 0.5 * MMHG)
    state = a.checkpoint()
    for _ in range(2):
        a.step(dt, 1.0 * MMHG)
    b = wall(data)
    b.restore(state)
    assert b.t == state.t
    for _ in range(2):
        b.step(dt, 1.0 * MMHG)
    assert a.t == b.t
    for fa, fb in ((a.u_n, b.u_n), (a.v_n, b.v_n), (a.a_n, b.a_n)):
        assert np.array_equal(fa.x.array, fb.x.array)
    Xa, ua = a.interface_displacement()
    Xb, ub = b.interface_displacement()
    assert np.array_equal(ua, ub) and len(ua) > 0
    # the interface moved radially outwards under the load
    assert np.mean(np.einsum("ij,ij->i", ua, Xa[:, :3] * [1, 1, 0])) > 0


def test_newton_failure_raises_and_leaves_the_state(data):
    w = wall(data)
    w.step(1e-4, 0.5 * MMHG)
    before = w.checkpoint()
    with pytest.raises(ConvergenceError, match="Newton failed"):
        w.step(1e-4, 1e6)
    after = w.checkpoint()
    assert after.t == before.t and len(w.reports) == 1
    for name in ("u", "v", "a", "w", "P"):
        assert np.array_equal(getattr(after, name), getattr(before, name)), name
    w.step(1e-4, 0.5 * MMHG)  # and it goes on


def _failing_lagged_wall(data, monkeypatch, fails):
    """A full-Jacobian wall stepped once to 0.5 mmHg (the reference), and a lagged wall whose Newton
    solves report a divergence (residual 1e7) where ``fails(calls, predict, start)`` says so; ``calls``
    lists the ``predict`` flag of each solve."""
    ref = wall(data)
    ref.step(1e-4, 0.5 * MMHG)
    w = wall(data, jacobian="lagged")
    real, calls = DynamicWall._newton, []

    def newton(self, dt, predict=True, start=None):
        calls.append(predict)
        if fails(calls, predict, start):
            return False, 3, 1e7, -9
        return real(self, dt, predict, start)

    monkeypatch.setattr(DynamicWall, "_newton", newton)
    return ref, w, calls


def test_a_step_whose_newton_fails_from_the_predictor_is_rescued_by_full_newton(data, monkeypatch):
    """A lagged wall whose Newton fails from the predictor, with the lagged Jacobian and with a new one
    (a stand-in for dv fsi's step 5 from the unloaded geometry), takes the step by full Newton with a
    backtracking line search from the last state: the same state as a full-Jacobian wall's step (to the
    Newton tolerance), and the next step goes the lagged way again."""
    ref, w, calls = _failing_lagged_wall(data, monkeypatch, lambda calls, predict, start: len(calls) <= 2)
    assert w.rescued == []
    w.step(1e-4, 0.5 * MMHG)
    # the predictor, the retry with a new Jacobian from the last state, the full Newton from it
    assert calls == [True, False, False]
    assert w.rescued == [pytest.approx(1e-4)]  # the rescued solve is recorded by its end time
    assert w.tries == {"first": 0, "retry": 0, "full Newton": 1}
    u, u_ref = w.checkpoint().u, ref.checkpoint().u
    assert np.linalg.norm(u - u_ref) <= 1e-6 * np.linalg.norm(u_ref)
    w.step(1e-4, 0.6 * MMHG)
    assert calls[-1] is True and len(w.reports) == 2 and len(w.rescued) == 1
    assert w.tries == {"first": 1, "retry": 0, "full Newton": 1}


def test_a_solve_that_fails_from_the_predictor_is_retried_from_the_last_state(data, monkeypatch):
    """A lagged wall whose predictor start fails retries with a new Jacobian from the last state (not
    the predictor again), and lands where a full-Jacobian wall does."""
    ref, w, calls = _failing_lagged_wall(data, monkeypatch, lambda calls, predict, start: predict and start is None)
    w.step(1e-4, 0.5 * MMHG)
    assert calls == [True, False] and w.tries["retry"] == 1 and w.rescued == []
    # modified Newton stops at its residual tolerance (atol 1e-10 N) with a last correction of about
    # 2e-5 of the displacement here (measured: 1.7e-5), full Newton far below it
    u, u_ref = w.checkpoint().u, ref.checkpoint().u
    assert np.linalg.norm(u - u_ref) <= 1e-4 * np.linalg.norm(u_ref)


def test_a_warm_started_solve_of_the_same_step_needs_fewer_iterations_and_lands_on_the_cold_one(data):
    """A coupling iteration solves the step again from its start with a slightly different load: from
    the last solve's solution (``start``) it takes fewer Newton iterations than from the predictor, and
    ends on the same state (to the Newton tolerance)."""
    w = wall(data)
    start = w.checkpoint()
    w.step(1e-4, 0.5 * MMHG)
    warm = w.w.x.array.copy()
    w.restore(start)
    cold = w.step(1e-4, 0.52 * MMHG)
    u_cold = w.checkpoint().u
    w.restore(start)
    hot = w.step(1e-4, 0.52 * MMHG, start=warm)
    assert hot.iterations < cold.iterations
    u_hot = w.checkpoint().u
    assert np.linalg.norm(u_hot - u_cold) <= 1e-6 * np.linalg.norm(u_cold)


def test_close_destroys_the_dynamic_walls_petsc_objects_at_once(data):
    """``DynamicWall.close`` destroys its Newton solve's PETSc objects on the spot (dv fsi's two ranks
    deadlocked at exit when the garbage collector destroyed them in different orders)."""
    w = wall(data)
    w.step(1e-4, 0.5 * MMHG)
    snes = w.problem.solver
    assert snes.handle != 0
    w.close()
    assert snes.handle == 0 and w.problem.A.handle == 0
