"""The 3D flexible tube's parts (venosus.threed.fsi_tube, fsi_interface, solid_elastic, fsi_solvers,
fsi_run): conforming interface maps, the elastic wall against Lame's thick cylinder, the front-passage
measure, and the coupled run: Aitken and IQN-ILS agree, and 4 steps = 2 + 2 steps after a checkpoint.

The coupled runs use a short tube (10 mm, the coarse 2 mm cells: 2.3 k fluid cells) and a few steps."""

import pickle

import numpy as np
import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402

pytest.importorskip("dolfinx")
pytest.importorskip("gmsh")

import venosus.threed  # noqa: E402,F401
from dolfinx import fem  # noqa: E402

from venosus.coupling import (IQNILS, AbsoluteNorm, Aitken, Convergence, LeastSquaresModel, Linear,  # noqa: E402
                              RelativeNorm)
from venosus.errors import InputError  # noqa: E402
from venosus.threed.fsi_interface import InterfaceNodes, match  # noqa: E402
from venosus.threed.fsi_run import TubeFSI, TubeNumerics  # noqa: E402
from venosus.threed.fsi_tube import FLUID_TAGS, SOLID_TAGS, TubeBenchmark, tube_meshes  # noqa: E402
from venosus.threed.solid_elastic import ElasticWall  # noqa: E402

COMM = MPI.COMM_WORLD
SHORT = TubeBenchmark(length=0.01)


@pytest.fixture(scope="module")
def short_meshes():
    return tube_meshes(COMM, SHORT, 2e-3)


def test_benchmark_numbers():
    b = TubeBenchmark()
    # Moens-Korteweg by hand: sqrt(3e5 * 1e-3 / (2 * 1000 * 5e-3)) = sqrt(30) m/s
    assert b.moens_korteweg == pytest.approx(np.sqrt(30.0), rel=1e-12)
    assert b.inlet_pressure(3e-3) == 1333.2 and b.inlet_pressure(3.1e-3) == 0.0
    with pytest.raises(InputError, match="nu must lie"):
        TubeBenchmark(nu=0.5)


def test_interface_nodes_conform_and_round_trip(short_meshes):
    fm, ff, sm, sf = short_meshes
    Vf, Vs = (fem.functionspace(m, ("Lagrange", 2, (3,))) for m in (fm, sm))
    a = InterfaceNodes(Vf, ff.find(FLUID_TAGS["wall"]), "fluid")
    b = InterfaceNodes(Vs, sf.find(SOLID_TAGS["inner"]), "solid", reference=a.X)
    match(a, b)
    # built on its own, the solid side finds the same nodes (its own order agrees to round-off)
    np.testing.assert_allclose(InterfaceNodes(Vs, sf.find(SOLID_TAGS["inner"]), "solid").X, a.X, rtol=0, atol=1e-15)
    assert a.size == b.size > 100
    # every interface node lies on the lumen cylinder r = R, 0 <= z <= L
    assert np.allclose(np.hypot(a.X[:, 0], a.X[:, 1]), SHORT.radius, rtol=1e-3)
    assert a.X[:, 2].min() == pytest.approx(0.0, abs=1e-12) and a.X[:, 2].max() == pytest.approx(SHORT.length)
    # scatter a field given at the canonical nodes into the fluid's dofs, read the dofs' own coordinates
    field = lambda X: np.stack([X[:, 0] * 2.0, X[:, 1] - X[:, 2], 3.0 * X[:, 2] ** 2], axis=1)
    u = fem.Function(Vf)
    a.scatter(field(a.X), u.x.array)
    X_dofs = Vf.tabulate_dof_coordinates()[a.dofs]
    assert np.allclose(u.x.array.reshape(-1, 3)[a.dofs], field(X_dofs), rtol=0, atol=1e-15)
    assert np.allclose(a.gather(u.x.array), field(a.X), rtol=0, atol=1e-15)
    # the same field written on the solid side gathers to the same global array
    w = fem.Function(Vs)
    b.scatter(field(b.X), w.x.array)
    np.testing.assert_allclose(b.gather(w.x.array), a.gather(u.x.array), rtol=0, atol=1e-15)


def test_nonconforming_interface_is_refused(short_meshes):
    fm, ff, sm, sf = short_meshes
    Vf, Vs = (fem.functionspace(m, ("Lagrange", 1)) for m in (fm, sm))
    a = InterfaceNodes(Vf, ff.find(FLUID_TAGS["wall"]), "fluid wall")
    with pytest.raises(InputError, match="non-conforming interface"):
        InterfaceNodes(Vs, sf.find(SOLID_TAGS["outer"]), "solid outer surface", reference=a.X)
    outer = InterfaceNodes(Vs, sf.find(SOLID_TAGS["outer"]), "solid outer surface")
    with pytest.raises(InputError, match="non-conforming interface"):
        match(a, outer)
    with pytest.raises(InputError, match="not an interface node"):
        a.locate(np.array([[SHORT.radius + 1e-4, 0.0, 0.0]]))


@pytest.fixture(scope="module")
def long_wall_mesh():
    return tube_meshes(COMM, TubeBenchmark(), 2e-3)


def mid_radial(wall, L, h):
    X, u = wall.interface_displacement()
    m = np.abs(X[:, 2] - 0.5 * L) <= 0.5 * h
    r = np.hypot(X[m, 0], X[m, 1])
    num = COMM.allreduce(float(np.sum((u[m, 0] * X[m, 0] + u[m, 1] * X[m, 1]) / r)))
    return num / COMM.allreduce(int(m.sum()))


def test_linear_wall_quasi_static_against_lame(long_wall_mesh):
    """A step of dt = 10 s (inertia 1e-8 of the stiffness): mid-length of the clamped 50 mm tube is in
    plane strain, so its lumen displacement is Lame's (0.121 mm at 1333.2 Pa)."""
    b = TubeBenchmark()
    _, _, sm, sf = long_wall_mesh
    expected = b.lame_displacement(b.pressure)
    # by hand: (1.3 * 1333.2 / 3e5) * (25 / 11) * (0.4 * 5e-3 + 36e-6 / 5e-3) = 1.2079e-4 m
    assert expected == pytest.approx(1.3 * 1333.2 / 3e5 * 25 / 11 * (0.4 * 5e-3 + 36e-6 / 5e-3), rel=1e-12)
    assert expected == pytest.approx(1.2079e-4, rel=1e-4)
    # its wave speed 1 / sqrt(rho D), D = 2 u / (R p): sqrt(5e-3 * 1333.2 / (2 * 1000 * 1.2079e-4)) = 5.253 m/s
    assert b.lame_wave_speed == pytest.approx(5.253, rel=1e-3)
    out = {}
    for material in ("linear", "svk"):
        wall = ElasticWall(sm, sf, SOLID_TAGS["inner"], (SOLID_TAGS["start"], SOLID_TAGS["end"]), b.E, b.nu,
                           b.wall_density, rho_inf=0.5, material=material)
        rep = wall.step(10.0, b.pressure)
        out[material] = (mid_radial(wall, b.length, 2e-3), rep.iterations)
    assert out["linear"][1] == 1  # linear: one Newton iteration
    assert out["linear"][0] == pytest.approx(expected, rel=0.01)  # measured +0.53 %
    # Saint Venant-Kirchhoff at 2.4 % strain: nonlinear (modified Newton: more iterations), close to Hooke
    assert out["svk"][1] >= 2
    assert out["svk"][0] == pytest.approx(out["linear"][0], rel=0.02)  # measured -0.46 %


def short_run(algorithm, tolerance=1e-6, solver="lagged", outlet=None):
    conv = Convergence(RelativeNorm(tolerance) | AbsoluteNorm(1e-14), max_iterations=200)
    run = TubeFSI(COMM, SHORT, TubeNumerics(solver=solver), algorithm, Linear(), conv, outlet=outlet)
    run.coupled.initialise()
    return run


@pytest.mark.slow
def test_aitken_and_iqnils_reach_the_same_interface():
    """Two steps of the short tube: both coupled solutions agree to the coupling tolerance's order."""
    xs, its = {}, {}
    for name, alg in (("aitken", Aitken()), ("iqn", IQNILS(LeastSquaresModel(q=5)))):
        run = short_run(alg)
        recs = run.coupled.run(2)
        assert all(r.converged for r in recs)
        its[name] = sum(r.iterations for r in recs)
        xs[name] = run.coupled.x["displacement"]
    scale = np.abs(xs["iqn"]).max()
    assert scale > 1e-8  # the wall moved (the pulse is on)
    assert np.abs(xs["aitken"] - xs["iqn"]).max() < 1e-4 * scale
    assert its["iqn"] < its["aitken"]


def windkessel():
    """A lumped outlet with a state (the capacitor): R1 = rho c / A of the tube, R2 = 10 R1, C = 1e-10."""
    from venosus.lumped import Windkessel3
    from venosus.threed.coupling import LumpedEnd

    r1 = SHORT.rho * SHORT.lame_wave_speed / (np.pi * SHORT.radius ** 2)
    wk = Windkessel3(R1=r1, R2=10 * r1, C=1e-10)
    return LumpedEnd(wk, wk.state_at(0.0, 0.0))


def test_restart_four_steps_equal_two_plus_two():
    """The exact direct fluid solver (no lagged factorisation outside the checkpoint) and a lumped
    Windkessel outlet (its state in the checkpoint): bit for bit."""
    a = short_run(IQNILS(LeastSquaresModel(q=2)), 1e-4, "direct", windkessel())
    a.coupled.run(4)
    b = short_run(IQNILS(LeastSquaresModel(q=2)), 1e-4, "direct", windkessel())
    b.coupled.run(2)
    state = pickle.loads(pickle.dumps(b.coupled.save_checkpoint()))
    assert state.fluid["law"]["outlet"].q != 0.0  # the outlet block has taken flow
    c = short_run(IQNILS(LeastSquaresModel(q=2)), 1e-4, "direct", windkessel())
    c.coupled.restore_checkpoint(state)
    c.coupled.run(2)
    assert c.coupled.n == 4
    assert [r.iterations for r in a.coupled.records[2:]] == [r.iterations for r in c.coupled.records]
    np.testing.assert_allclose(c.coupled.x["displacement"], a.coupled.x["displacement"], rtol=0,
                               atol=1e-12 * np.abs(a.coupled.x["displacement"]).max())
    np.testing.assert_allclose(c.fluid.fluid.p_k.x.array, a.fluid.fluid.p_k.x.array, rtol=0,
                               atol=1e-10 * np.abs(a.fluid.fluid.p_k.x.array).max())
    wa, wc = a.fluid.law.ends["outlet"].state, c.fluid.law.ends["outlet"].state
    assert (wc.p, wc.q) == pytest.approx((wa.p, wa.q), rel=1e-10, abs=1e-20)
