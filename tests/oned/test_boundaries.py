"""Boundary conditions and junction orientations beyond the thesis cases."""

import numpy as np
import pytest

from tests.oned.helpers import PULSE, RHO, V1, build, vessel

STIFF = {"area": 78.5e-6, "wall": {"laplace": {"beta": 3e7}}}


def test_pressure_ends_drive_poiseuille_flow():
    """p prescribed at both ends with a parabolic profile: q = A^2 dp / (8 pi mu L) (Hagen-Poiseuille,
    A the inflated lumen area; the wall is stiff, so A varies by 1e-4 along the vessel)."""
    mu, L, dp = 0.004, 0.1, 20.0
    doc = {"blood": {"density": RHO, "viscosity": mu, "profile": {"power_law": 2}},
           "vessels": [vessel("v", length=L, nodes=41, **STIFF)],
           "boundaries": {"v.inlet": {"pressure": {"constant": 1000.0 + dp}},
                          "v.outlet": {"pressure": {"constant": 1000.0}}},
           "probes": {"mid": "v@0.5"}}
    sim = build(doc, initial_pressure=1000.0)
    r = sim.run(t_end=8.0)
    st = sim.vessel_state("v")
    assert st["A"].min() > 1.005 * 78.5e-6  # inflated by the 1 kPa lumen pressure
    # steady momentum: delta d(q^2/A)/dz + (A/rho) dp/dz = -8 pi mu/rho q/A, with delta = 4/3, i.e.
    # dp = 8 pi mu q int dz/A^2 + rho delta q^2 (1/A_L^2 - 1/A_0^2)/2, a quadratic in q
    b = 8 * np.pi * mu * np.trapezoid(1.0 / st["A"] ** 2, st["z"])
    a = RHO * (4 / 3) * 0.5 * (1 / st["A"][-1] ** 2 - 1 / st["A"][0] ** 2)
    q_exact = (-b + np.sqrt(b * b + 4 * a * dp)) / (2 * a)
    assert r.probes["mid"]["q"][-1] == pytest.approx(q_exact, rel=1e-4)
    assert np.ptp(st["q"]) < 1e-4 * q_exact  # MacCormack steady states carry an O(dt) imprint on nodal q
    assert r.probes["mid"]["p"][-1] == pytest.approx(1000.0 + dp / 2, abs=0.02)  # convective term: not quite linear


def test_inflow_at_an_outlet_mirrors_the_inlet_case():
    fwd = build({"vessels": [vessel("v", nodes=201, **V1)],
                 "boundaries": {"v.inlet": {"inflow": PULSE}, "v.outlet": {"reflection": 0.0}},
                 "probes": {"S": "v@0.25"}}).run(t_end=0.25)
    rev = build({"vessels": [vessel("v", nodes=201, **V1)],
                 "boundaries": {"v.outlet": {"inflow": PULSE}, "v.inlet": {"reflection": 0.0}},
                 "probes": {"S": "v@0.75"}}).run(t_end=0.25)
    assert np.allclose(fwd.probes["S"]["p"], rev.probes["S"]["p"], atol=1e-3 * 6.0)
    assert np.allclose(fwd.probes["S"]["q"], -rev.probes["S"]["q"], atol=1e-3 * 3.925e-7)


def test_head_to_head_junction_equals_one_vessel():
    """[a.outlet, b.outlet]: b runs backwards; the wave must pass as through one long vessel."""
    one = build({"vessels": [vessel("v", length=0.4, nodes=401, **V1)],
                 "boundaries": {"v.inlet": {"inflow": PULSE}, "v.outlet": {"reflection": 0.0}},
                 "probes": {"S": "v@0.75"}}).run(t_end=0.35)
    two = build({"vessels": [vessel("a", nodes=201, **V1), vessel("b", nodes=201, **V1)],
                 "junctions": [["a.outlet", "b.outlet"]],
                 "boundaries": {"a.inlet": {"inflow": PULSE}, "b.inlet": {"reflection": 0.0}},
                 "probes": {"S": "b@0.5"}}).run(t_end=0.35)
    assert np.allclose(one.probes["S"]["p"], two.probes["S"]["p"], atol=2e-3 * 6.0)
    assert np.allclose(one.probes["S"]["q"], -two.probes["S"]["q"], atol=2e-3 * 3.925e-7)


def test_windkessel_at_an_inlet_and_matched_r1():
    """Flow drawn out through an inlet-side Windkessel with R1 = rho c/A of the end (Eq. 8.16)."""
    from venosus.oned.wall_laws import Laplace

    Q, R2, p0 = 4e-6, 1e8, 300.0
    doc = {"vessels": [vessel("v", length=0.1, nodes=51, **V1)],
           "boundaries": {"v.outlet": {"inflow": {"constant": Q}, "reflection": 1.0},
                          "v.inlet": {"windkessel": {"R1": "matched", "R2": R2, "C": 1e-10, "p0": p0}}},
           "probes": {"end": "v@0.0"}}
    r = build(doc).run(t_end=30.0)
    A, p = r.probes["end"]["A"][-1], r.probes["end"]["p"][-1]
    zc = RHO * Laplace(beta=V1["wall"]["laplace"]["beta"]).wave_speed(np.array([A]), V1["area"], RHO)[0] / A
    assert r.probes["end"]["q"][-1] == pytest.approx(-Q, rel=1e-9)     # out of the vessel at its inlet
    assert p == pytest.approx(p0 + Q * (zc + R2), rel=1e-6)


def test_compartment_end_steady_state():
    """Eq. 8.15: with Q0 in and a resistance out, the steady flow is Q0 and p = p0 + R Q0."""
    doc = {"vessels": [vessel("v", length=0.1, nodes=51, **V1)],
           "boundaries": {"v.inlet": {"compartment": {"C": 2e-9, "Q0": {"constant": 5e-6}}},
                          "v.outlet": {"resistance": {"R": 4e7, "p0": 500.0}}},
           "probes": {"in": "v@0.0", "out": "v@1.0"}}
    r = build(doc).run(t_end=30.0)
    assert r.probes["in"]["q"][-1] == pytest.approx(5e-6, rel=1e-9)
    assert r.probes["out"]["p"][-1] == pytest.approx(500.0 + 4e7 * 5e-6, rel=1e-9)
    assert abs(r.summary["mass_error_relative"]) < 1e-10
