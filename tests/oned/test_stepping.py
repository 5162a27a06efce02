"""Time stepping: restart exactness, well-balanced rest states, eigen-structure, stability watch."""

import numpy as np
import pytest

from tests.oned.helpers import PULSE, V1, V23, bifurcation, build, vessel
from venosus.errors import StabilityError


def test_four_steps_equal_two_plus_two():
    a = build(bifurcation(101))
    b = build(bifurcation(101))
    a.advance(max_steps=40)
    b.advance(max_steps=20)
    b.advance(max_steps=20)
    assert a.t == b.t
    for x, y in ((a.A, b.A), (a.q, b.q), (a.p, b.p), (a.a.bc_state, b.a.bc_state), (a.a.bc_vol, b.a.bc_vol)):
        assert np.array_equal(x, y)


def test_run_in_two_parts_equals_one_run():
    a = build(bifurcation(101))
    b = build(bifurcation(101))
    ra = a.run(t_end=0.2)
    b.run(t_end=0.1)
    rb = b.run(t_end=0.2)
    assert a.t == b.t and np.array_equal(a.A, b.A) and np.array_equal(a.q, b.q)
    assert ra.probes["S1"]["p"][-1] == rb.probes["S1"]["p"][-1]


def test_tapered_vessel_at_rest_stays_at_rest():
    """Reference area tapering 2:1 with p = p_ext everywhere is an exact steady state."""
    doc = {"vessels": [{"name": "t", "length": 0.1, "nodes": 81, "area": {"inlet": 4e-5, "outlet": 2e-5},
                        "external_pressure": 300.0, "wall": {"laplace": {"beta": 5e5}}}],
           "boundaries": {"t.inlet": {"reflection": 1.0}, "t.outlet": {"reflection": 1.0}}}
    sim = build(doc)
    A0 = sim.A.copy()
    sim.advance(0.5)
    assert np.max(np.abs(sim.q)) < 1e-18
    assert np.max(np.abs(sim.A - A0) / A0) < 1e-14
    assert np.allclose(sim.p, 300.0, atol=1e-9)


def test_tapered_steady_flow_conserves_flow_and_total_pressure():
    doc = {"blood": {"density": 1000.0, "viscosity": 0.0, "profile": "flat"},
           "vessels": [{"name": "t", "length": 0.1, "nodes": 201, "area": {"inlet": 4e-5, "outlet": 2e-5},
                        "wall": {"laplace": {"beta": 5e5}}}],
           "boundaries": {"t.inlet": {"inflow": {"constant": 2e-6}, "reflection": 1.0},
                          "t.outlet": {"resistance": {"R": 1e8}}}}
    sim = build(doc)
    sim.advance(20.0)
    st = sim.vessel_state("t")
    assert np.allclose(st["q"], 2e-6, rtol=1e-6)
    head = st["p"] + 0.5 * 1000.0 * (st["q"] / st["A"]) ** 2
    # interior: Bernoulli to round-off of the steady MacCormack state; the end nodes carry the
    # O(dz) imprint of the conservative end-face correction
    assert np.ptp(head[6:-6]) / head.mean() < 1e-6
    assert np.ptp(head) / head.mean() < 2e-4


def test_tabulated_law_reproduces_laplace():
    from venosus.oned.wall_laws import Laplace, Tabulated

    beta, A0 = 324.97e3, 78.5e-6
    law = Laplace(beta=beta)
    A = np.linspace(0.6 * A0, 1.6 * A0, 200)
    tab = Tabulated(areas=tuple(A), pressures=tuple(law.pressure(A, A0)))
    assert np.allclose(tab.pressure(A, A0), law.pressure(A, A0), atol=1e-6)
    assert np.allclose(tab.dp_dA(A, A0), law.dp_dA(A, A0), rtol=1e-4)
    sims = [build(bifurcation(201))]
    # swap vessel 1's law for its tabulated twin and compare the incident wave
    from dataclasses import replace

    from venosus.oned.simulation import Simulation
    sim_tab = build(bifurcation(201))
    net = sim_tab.net
    vessels = (replace(net.vessels[0], wall=tab),) + net.vessels[1:]
    sims.append(Simulation(replace(net, vessels=vessels), sim_tab.options))
    r = [s.run(t_end=0.2) for s in sims]
    assert np.allclose(r[0].probes["S1"]["p"], r[1].probes["S1"]["p"], atol=2e-3 * 6.0)


def test_exponential_law_wave_speed_and_run():
    from venosus.oned.wall_laws import Exponential

    law = Exponential(b=8.55)
    A0 = np.array([3e-6])
    c = law.wave_speed(A0, A0, 1060.0)[0]
    from venosus.units import MMHG

    assert c == pytest.approx(np.sqrt(8.55 * 5 * MMHG / 1060.0), rel=1e-12)  # c^2 = b p / rho at A = As
    doc = {"blood": {"density": 1060.0, "viscosity": 0.004, "profile": {"power_law": 2}},
           "vessels": [{"name": "uv", "length": 0.05, "nodes": 51, "area": 3e-6,
                        "wall": {"exponential": {"b": 8.55}}}],
           "boundaries": {"uv.inlet": {"inflow": {"constant": 2e-6}, "reflection": 1.0},
                          "uv.outlet": {"resistance": {"R": 1e9, "p0": 666.6}}}}
    s = build(doc).run(t_end=2.0).summary
    assert abs(s["mass_error_relative"]) < 1e-9


def test_eigen_decomposition_eq_9_20():
    """M = R Lambda L with LR = I (Eqs. 9.14-9.20) for a power-law profile."""
    from venosus.oned.analysis import impedances

    A, q, rho, delta = 5e-5, 2e-5, 1060.0, (9 + 2) / (9 + 1)
    dpdA = 2e8
    C = 1 / dpdA
    c2 = A / (rho * C)
    v = q / A
    M = np.array([[0, 1 / C], [C * (c2 - delta * v * v), 2 * delta * v]])
    Z1, Z2 = impedances(A, q, dpdA, rho, delta)
    lam1, lam2 = 1 / (C * Z1), -1 / (C * Z2)
    R = np.array([[Z1, -Z2], [1, 1]])
    L = np.array([[1, Z2], [-1, Z1]]) / (Z1 + Z2)
    assert np.allclose(L @ R, np.eye(2))
    assert np.allclose(R @ np.diag([lam1, lam2]) @ L, M, rtol=1e-12)
    assert np.allclose(sorted(np.linalg.eigvals(M)), sorted([lam1, lam2]))


def test_cfl_above_one_stops_the_run():
    sim = build(bifurcation(101), dt=0.01)
    with pytest.raises(StabilityError, match=r"CFL number .* > 1 at t = 0"):
        sim.advance(0.1)


def test_blow_up_names_vessel_node_and_time():
    doc = {"vessels": [vessel("weak", nodes=51, area=1e-6, wall={"laplace": {"beta": 1e3}})],
           "boundaries": {"weak.inlet": {"inflow": {"constant": -5e-5}, "reflection": 1.0},
                          "weak.outlet": {"reflection": 1.0}}}
    sim = build(doc)
    with pytest.raises(StabilityError, match=r"vessel 'weak', node \d+.* t = [0-9.e-]+ s"):
        sim.advance(1.0)


def test_run_to_a_time_already_passed_is_an_error():
    from venosus.errors import InputError

    sim = build(bifurcation(51))
    sim.run(t_end=0.05)
    with pytest.raises(InputError, match="is not after the current time"):
        sim.run(t_end=0.02)


def test_a_simulation_that_stopped_on_an_error_refuses_to_continue():
    sim = build(bifurcation(51), dt=0.01)
    with pytest.raises(StabilityError, match="CFL"):
        sim.advance(0.1)
    with pytest.raises(StabilityError, match="start a new one"):
        sim.advance(0.2)


def test_periodic_signals_with_different_periods_need_solver_period():
    from venosus.errors import InputError

    doc = {"vessels": [vessel("v", nodes=21)],
           "boundaries": {"v.inlet": {"inflow": {"fourier": {"period": 0.5, "mean": 1e-6}}, "reflection": 1.0},
                          "v.outlet": {"windkessel": {"R1": 1e7, "R2": 1e8, "C": 1e-10,
                                                      "p0": {"fourier": {"period": 0.4, "mean": 0.0}}}}}}
    with pytest.raises(InputError, match="different periods"):
        build(doc).run(cycles=2)


def test_step_status_names_the_kernel_slots():
    from venosus.oned.status import OK, StepStatus

    fresh = StepStatus()
    assert (fresh.code, fresh.steps, fresh.dt_min, fresh.dt_max) == (OK, 0, np.inf, 0.0)
    sim = build(bifurcation(51))
    res = sim.run(t_end=0.05)
    s = sim.status
    assert s.code == OK and s.steps == res.summary["steps"] > 0
    assert s.dt_min == res.summary["dt_min"] <= s.dt_max == res.summary["dt_max"]
    assert s.junction_iterations_max == res.summary["junction_newton_max_iterations"]
    assert s.junction_residual_max == res.summary["junction_residual_max"] <= 1e-11
    s.reset_run_statistics()
    assert (s.dt_min, s.dt_max, s.junction_iterations_max, s.junction_residual_max) == (np.inf, 0.0, 0, 0.0)


def test_tabulated_adapts_the_wall_table_exactly():
    """The 1D law built from venosus.wall's neutral table reproduces its nodes (PCHIP interpolates them)."""
    from venosus.oned.wall_laws import Tabulated
    from venosus.wall.materials import IsoExp
    from venosus.wall.pressure_area import tabulated_law
    from venosus.wall.tube import TubeGeometry

    table = tabulated_law(IsoExp(a1=1320.5, a2=702.1, a3=5.55), TubeGeometry.from_ratio(1.82e-3, 7.0), 1.0,
                          (0.0, 2000.0), n=33)
    law = Tabulated.from_table(table)
    assert law.source == table.source
    assert np.allclose(law.areas, table.area, rtol=0, atol=0) and np.allclose(law.pressures, table.pressure, rtol=0, atol=0)
