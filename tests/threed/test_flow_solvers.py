"""The flow solver's building blocks on the Womersley tube: the split assembly, BDF2's observed order
and the extrapolated (linear) convection step.

References: the full-form assembly (for the split), the Womersley solution of pipe.womersley (closed
form, Bessel functions)."""

import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402, F401 (before DOLFINx)

pytest.importorskip("dolfinx")
pytest.importorskip("gmsh")

import numpy as np  # noqa: E402

from venosus.errors import InputError  # noqa: E402
from tests.threed.tube import CASE, COMM  # noqa: E402
from tests.threed.tube import solver as _solver  # noqa: E402
from venosus.threed import fluid, pipe  # noqa: E402


@pytest.mark.parametrize("convection", ["implicit", "linearised"])
def test_split_assembly_equals_the_full_form(tube, convection):
    """For backward Euler, then BDF2 (alpha = 3/2), then backward Euler again: the constant part
    ``K + c M`` is formed again for each new ``c`` and the sum equals the full form each time (with
    Newton's term about the iterate, or about the extrapolated velocity)."""
    from dolfinx.fem import petsc

    ns = _solver(tube, solver="lagged", convection=convection)
    swirl = (lambda x: np.vstack([0.1 + 20 * x[1], 5 * x[2], 0 * x[0] - 3 * x[1]]))
    (ns._w_ext if convection == "linearised" else ns.u_k).interpolate(swirl)
    A_full = petsc.create_matrix(ns.a)
    for alpha in (1.0, 1.5, 1.0):
        ns._alpha.value = alpha
        A_split = ns._matrix.assemble(alpha / ns.params.dt).copy()
        A_full.zeroEntries()
        petsc.assemble_matrix(A_full, ns.a, bcs=ns.bcs)
        A_full.assemble()
        A_split.axpy(-1.0, A_full)
        assert A_split.norm() < 1e-12 * A_full.norm()
    assert ns._matrix.constant_assemblies == 3
    ns._matrix.assemble(1.0 / ns.params.dt)  # the same c: C is kept
    assert ns._matrix.constant_assemblies == 3


def _womersley(steps, solver="direct", scheme="be", convection="implicit", periods=0.5):
    return pipe.run_womersley(COMM, CASE, steps_per_period=steps, periods=periods, solver=solver, scheme=scheme,
                              convection=convection)


def test_bdf2_is_second_order_and_backward_euler_first():
    """Observed order of the pressure-drop error (against Womersley's) from 20 to 40 steps per period;
    the flow error is left out (its spatial part, ~0.3 % on this mesh, is reached at 40 steps)."""
    be = [_womersley(n, scheme="be")["err_dp"] for n in (20, 40)]
    bdf2 = [_womersley(n, scheme="bdf2")["err_dp"] for n in (20, 40)]
    order_be, order_bdf2 = np.log2(be[0] / be[1]), np.log2(bdf2[0] / bdf2[1])
    assert 0.8 < order_be < 1.2
    assert order_bdf2 > 1.7
    assert bdf2[1] < be[1] / 5


def test_extrapolated_convection_gives_the_implicit_answer():
    implicit = _womersley(20, solver="lagged", periods=0.25)
    linear = _womersley(20, solver="lagged", convection="extrapolated", periods=0.25)
    # the tube's convection is small (entrance effects only), so the convecting velocity extrapolated
    # from the last two levels changes the pressure drop by O(dt^2) of it: measured 1e-4 relative
    assert np.allclose(linear["history"]["dp_Pa"], implicit["history"]["dp_Pa"], rtol=5e-4)
    assert not np.allclose(linear["history"]["dp_Pa"], implicit["history"]["dp_Pa"], rtol=1e-7)
    assert abs(linear["err_dp"] - implicit["err_dp"]) < 1e-3


def test_linearised_convection_is_one_linear_solve_closer_to_the_implicit_answer_than_extrapolated():
    """Newton's linearisation of (u . grad) u about the extrapolated velocity w keeps the term
    ((u - w) . grad) w that the extrapolated convection leaves out (what is left of the implicit
    convection is ((u - w) . grad)(u - w), and the outlet's backflow term, still taken with w); and
    like the extrapolated step it is one linear problem: the Krylov solver closes each step in one
    solve (the tube's linear end). The pressure drop's distance to the implicit one after the start
    (w of the first steps is the rest state): measured 3.0e-4 Pa against 1.25e-3 Pa (20 steps per
    period), 7.0e-5 against 3.7e-4 (40): both second order, the linearised one 4-5 times closer."""
    kw = {"scheme": "bdf2", "periods": 0.5}
    implicit = _womersley(20, solver="lagged", **kw)
    extrapolated = _womersley(20, solver="lagged", convection="extrapolated", **kw)
    linearised = _womersley(20, solver="krylov", convection="linearised", **kw)
    assert linearised["history"]["iterations"] == [1] * len(linearised["history"]["iterations"])
    dp = np.asarray(implicit["history"]["dp_Pa"])
    off_lin = np.max(np.abs(np.asarray(linearised["history"]["dp_Pa"]) - dp)[2:])
    off_ext = np.max(np.abs(np.asarray(extrapolated["history"]["dp_Pa"]) - dp)[2:])
    assert off_ext > 1e-5 * np.max(np.abs(dp))  # the extrapolation error is there to be reduced
    assert off_lin < 0.35 * off_ext
    for key in ("err_Q", "err_dp", "err_h"):
        assert linearised[key] == pytest.approx(implicit[key], rel=2e-2, abs=1e-5)


def test_fluid_params_refuse_unknown_names():
    with pytest.raises(InputError, match="convection 'explicit'"):
        fluid.FluidParams(convection="explicit")
    with pytest.raises(InputError, match="time scheme 'cn'"):
        fluid.FluidParams(scheme="cn")
    with pytest.raises(InputError, match="solver 'ipcs'"):
        fluid.FluidParams(solver="ipcs")


def test_a_failed_solve_on_a_lagged_factorisation_refactorises(tube):
    """GMRES capped at 2 iterations: once the lagged factors drift from the matrix a solve fails, is
    repeated on a fresh factorisation, and the step ends as the direct solver's (independent LU)."""
    def run(solver, **kw):
        ns = _solver(tube, solver=solver, dt=2e-3, **kw)
        for n in range(6):
            ns.step(lambda Q, P3, n=n: {"in": (20.0 + 40.0 * n, 0.0), "out": (0.0, CASE.R_out)})
        return ns

    lagged, direct = run("lagged", ksp_max_it=2, refactor_every=50), run("direct")
    assert lagged.refactorised_after_failure >= 1
    assert lagged.flow("out") == pytest.approx(direct.flow("out"), rel=1e-6)


def test_the_compressed_lu_is_single_precision_and_gives_the_direct_answer(tube):
    """``compressed``: the lagged LU's factors in single precision with block low-rank compression
    (MUMPS ICNTL(35) = 2, CNTL(7) = compression). Its steps end where the direct solver's do (to the
    nonlinear tolerance), its factor matrix holds CNTL(7) as a float32 (the single-precision MUMPS
    instance), and its defaults stay under its own prefix: a lagged solver built after it is double."""
    def run(solver, **kw):
        ns = _solver(tube, solver=solver, dt=2e-3, **kw)
        for n in range(4):
            ns.step(lambda Q, P3, n=n: {"in": (20.0 + 40.0 * n, 0.0), "out": (0.0, CASE.R_out)})
        return ns

    compressed, direct = run("compressed", compression=1e-3), run("direct")
    assert compressed.flow("out") == pytest.approx(direct.flow("out"), rel=1e-5)
    F = compressed.ksp.getPC().getFactorMatrix()
    assert F.getMumpsIcntl(35) == 2
    cntl7 = F.getMumpsCntl(7)
    assert cntl7 == pytest.approx(1e-3, rel=1e-7) and cntl7 != 1e-3   # float32(1e-3) = 1.00000005e-3
    assert compressed.ksp.getOptionsPrefix() == "nsc_"
    lagged = run("lagged")
    G = lagged.ksp.getPC().getFactorMatrix()
    assert G.getMumpsIcntl(35) == 0 and G.getMumpsCntl(7) == 0.0
    assert lagged.flow("out") == pytest.approx(direct.flow("out"), rel=1e-6)


def test_the_lag_rule_counts_the_iterations_beyond_the_fresh_solves():
    """The refactorisation rule by hand: the first solve on a factorisation sets the base (3 here); a
    solve of ``its`` iterations taking ``s`` seconds then costs ``s (its - 3) / its``, and the lag ends
    once that sum exceeds the factorisation time (1 s), or a solve needs more than ``max_it``."""
    from venosus.threed.linsolve import LaggedLU

    lag = LaggedLU(None, COMM, max_it=40)
    lag.t_factor, lag.cost, lag.base = 1.0, 0.0, None
    assert not lag.solved(3, 0.3)                  # the base: no cost
    assert not lag.solved(6, 0.6) and lag.cost == pytest.approx(0.3)
    assert not lag.solved(9, 0.9) and lag.cost == pytest.approx(0.9)
    assert lag.solved(6, 0.6) and lag.cost == pytest.approx(1.2)   # 1.2 s > 1 s: refactorise
    lag.cost, lag.base = 0.0, None
    assert lag.solved(41, 0.1)                     # more than max_it, whatever the cost


def test_auto_takes_the_compressed_lu_from_150k_unknowns_and_the_krylov_split_from_1m(tube):
    from venosus.threed import choices

    assert choices.resolve("auto", choices.AUTO_COMPRESSED_DOFS - 1) == "lagged"
    assert choices.resolve("auto", choices.AUTO_COMPRESSED_DOFS) == "compressed"
    assert choices.resolve("auto", choices.AUTO_KRYLOV_DOFS - 1) == "compressed"
    assert choices.resolve("auto", choices.AUTO_KRYLOV_DOFS) == "krylov"
    # with extrapolated convection the Krylov split already from AUTO_COMPRESSED_DOFS on
    assert choices.resolve("auto", choices.AUTO_COMPRESSED_DOFS - 1, "extrapolated") == "lagged"
    assert choices.resolve("auto", choices.AUTO_COMPRESSED_DOFS, "extrapolated") == "krylov"
    assert choices.resolve("auto", choices.AUTO_COMPRESSED_DOFS, "linearised") == "krylov"
    assert choices.resolve("direct", 10**7) == "direct"          # an explicit choice is kept
    ns = _solver(tube, solver="auto")                              # the tube: about 10 k unknowns
    assert ns.dofs < choices.AUTO_COMPRESSED_DOFS and ns.params.solver == "lagged"
    assert ns.ksp.getOptionsPrefix() == "ns_"


def test_the_krylov_solver_closes_a_linear_lumped_end_within_its_one_solve():
    """The Krylov solver has the lumped ends in its operator (venosus.threed.end_operator): with
    extrapolated convection and the tube's linear resistance outlet (no Zc(P*)) every step is one
    linear solve, and the flow and pressure drop are the lagged LU's, whose interface iteration
    closes the same coupling by Newton steps (two or more solves per step)."""
    kw = {"scheme": "bdf2", "convection": "extrapolated", "periods": 0.25}
    krylov = _womersley(40, solver="krylov", **kw)
    lagged = _womersley(40, solver="lagged", **kw)
    assert krylov["history"]["iterations"] == [1] * len(krylov["history"]["iterations"])
    assert min(lagged["history"]["iterations"]) >= 2
    assert np.allclose(krylov["history"]["dp_Pa"], lagged["history"]["dp_Pa"], rtol=1e-5)
    for key in ("err_Q", "err_dp", "err_h"):
        assert krylov[key] == pytest.approx(lagged[key], rel=1e-3, abs=1e-6)


def _tube_with_a_pressure_dependent_outlet(tube, solver, steps=12):
    """The Womersley tube's first steps with an outlet law whose slope depends on the mean outlet
    pressure, b(P*) = R (1 + P*/50 Pa) (the kind of dependence Zc(P*) gives, Eq. 8.25, made strong)."""
    from venosus.threed import pipe as p

    params = fluid.FluidParams(rho=CASE.rho, mu=CASE.mu, dt=CASE.period / 40, solver=solver, scheme="bdf2",
                               convection="extrapolated")
    _, ns, _, _ = p._solver(COMM, CASE, params)
    its, dp = [], []
    for n in range(steps):
        p_in = CASE.P_in + CASE.P1 * np.sin(CASE.omega * (ns.t + params.dt))
        its.append(ns.step(lambda Q, P3: {"in": (p_in, 0.0), "out": (0.0, CASE.R_out * (1 + P3["out"] / 50.0))}))
        dp.append(ns.mean_pressure("in") - ns.mean_pressure("out"))
    # the converged face law, checked on the result: P_out = b(P*) Q_out
    law = CASE.R_out * (1 + ns.mean_pressure("out") / 50.0) * ns.flow("out")
    return its, np.array(dp), ns.face_pressure["out"], law


def test_the_krylov_solver_with_a_pressure_dependent_end_gives_the_lagged_lus_answer(tube):
    """The ends' dependence on P* is what is left of the interface iteration in the Krylov operator:
    Newton steps along the unit-pressure responses within the solve's residual budget, or one more
    solve. The flows and pressures are those of the lagged LU's interface Newton, and the face law holds."""
    its_k, dp_k, P_k, law_k = _tube_with_a_pressure_dependent_outlet(tube, "krylov")
    its_l, dp_l, P_l, law_l = _tube_with_a_pressure_dependent_outlet(tube, "lagged")
    assert np.allclose(dp_k, dp_l, rtol=1e-4)
    assert P_k == pytest.approx(law_k, rel=1e-4) and P_l == pytest.approx(law_l, rel=1e-4)
    assert P_k == pytest.approx(P_l, rel=1e-4)
    assert max(its_k) <= 3 and sum(its_k) < sum(its_l)


def _tube_steps(solver, predict, steps=10):
    """The Womersley tube's first steps (BDF2, linearised convection, 40 steps per period): the Krylov
    iterations of each step, the pressure drops, and for each step that started from its prediction the
    distances of that start and of the last level's solution from the step's solution."""
    from venosus.threed import pipe as p

    params = fluid.FluidParams(rho=CASE.rho, mu=CASE.mu, dt=CASE.period / 40, solver=solver, scheme="bdf2",
                               convection="linearised", ksp_rtol=1e-8)
    _, ns, _, _ = p._solver(COMM, CASE, params)
    starts = []
    choose = ns._choose_start

    def recorded(rhs):
        if not predict:
            ns._prediction = None
        elif ns._prediction is not None:
            starts.append((ns._prediction.copy(), ns.w_h.x.array.copy(), ns.predicted_starts))
        choose(rhs)
    ns._choose_start = recorded
    its, dp, dist = [], [], []
    for n in range(steps):
        p_in = CASE.P_in + CASE.P1 * np.sin(CASE.omega * (ns.t + params.dt))
        before = len(starts)
        ns.step(lambda Q, P3: {"in": (p_in, 0.0), "out": (0.0, CASE.R_out)})
        its.append(ns.linear_iterations)
        dp.append(ns.mean_pressure("in") - ns.mean_pressure("out"))
        if len(starts) > before:
            x = ns.w_h.x.array
            pred, last, count = starts[-1]
            dist.append((np.linalg.norm(pred - x), np.linalg.norm(last - x), ns.predicted_starts > count))
    return np.array(its), np.array(dp), dist


def test_a_steps_first_solve_starts_from_the_extrapolated_velocity_and_pressure(tube):
    """From the second step on, the first linear solve may start from the linear extrapolation of the
    last two levels (velocity and pressure) instead of the last level: it does when that start's
    residual is the smaller. On the tube's smooth flow the extrapolation is nearer the step's solution
    (its error O(dt^2) against the last level's O(dt): measured 2-9 times nearer, least where the flow
    turns), so the Krylov solver needs fewer iterations to the same tolerance (measured 10 % fewer at
    1e-8), and the answer is the same to it. The second step's extrapolation
    is from the initial state, a fluid at rest under the inlet's pressure that solves nothing (measured
    7 times farther than the last level): its residual says so and the step starts from the last level."""
    its_p, dp_p, dist = _tube_steps("krylov", predict=True)
    its_0, dp_0, _ = _tube_steps("krylov", predict=False)
    assert len(dist) == 9  # steps 2-10
    for n, (pred, last, taken) in enumerate(dist):
        assert taken == (n > 0)
        assert (pred < 0.6 * last) if taken else (pred > last)
    assert sum(d[0] for d in dist[1:]) < 0.3 * sum(d[1] for d in dist[1:])
    assert its_p[2:].sum() < 0.95 * its_0[2:].sum()
    assert np.allclose(dp_p, dp_0, rtol=1e-6)
