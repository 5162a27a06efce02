"""Junctions (Eqs. 9.65-9.66): mass and total pressure continuity to solver tolerance."""

import numpy as np
import pytest

from tests.oned.helpers import PULSE, RHO, V1, V23, build, vessel


def _junction_balance(sim, ends):
    """(mass residual relative to the flow scale, total-pressure spread relative to rho c^2)."""
    mass, heads, scale = 0.0, [], 0.0
    for name, side in ends:
        st = sim.vessel_state(name)
        k = 0 if side == "inlet" else -1
        A, q, p = st["A"][k], st["q"][k], st["p"][k]
        mass += q if side == "outlet" else -q
        heads.append(p + 0.5 * RHO * (q / A) ** 2)
        scale = max(scale, 1.2 * A)  # c A
    return abs(mass) / scale, (max(heads) - min(heads)) / (RHO * 1.2 ** 2)


def _check_along_run(sim, ends, t_end, n=20):
    worst_m = worst_h = 0.0
    for t in np.linspace(t_end / n, t_end, n):
        sim.advance(t)
        m, h = _junction_balance(sim, ends)
        worst_m, worst_h = max(worst_m, m), max(worst_h, h)
    return worst_m, worst_h


def test_four_vessel_diverging_junction():
    doc = {"vessels": [vessel("a", nodes=201, **V1)] + [vessel(n, nodes=101, **V23) for n in "bcd"],
           "junctions": [["a.outlet", "b.inlet", "c.inlet", "d.inlet"]],
           "boundaries": {"a.inlet": {"inflow": PULSE}, "b.outlet": {"reflection": 0.0},
                          "c.outlet": {"reflection": 1.0}, "d.outlet": {"reflection": -0.5}}}
    sim = build(doc)
    ends = [("a", "outlet"), ("b", "inlet"), ("c", "inlet"), ("d", "inlet")]
    m, h = _check_along_run(sim, ends, 0.6)
    assert m < 1e-10 and h < 1e-10
    assert sim.status.junction_residual_max <= 1e-11  # the Newton residual reached its tolerance at every solve


def test_converging_and_mixed_junctions():
    """Two daughters merging into a parent (converging) and a mixed 3-way connection."""
    doc = {"vessels": [vessel("d1", nodes=101, **V23), vessel("d2", nodes=101, **V23),
                       vessel("p", nodes=201, **V1), vessel("x", nodes=101, **V23)],
           "junctions": [["d1.outlet", "d2.outlet", "p.inlet"], ["p.outlet", "x.outlet"]],
           "boundaries": {"d1.inlet": {"inflow": PULSE}, "d2.inlet": {"inflow": {"constant": 0.0}},
                          "x.inlet": {"windkessel": {"R1": 9e7, "R2": 5e8, "C": 1e-10}}}}
    sim = build(doc)
    m1, h1 = _check_along_run(sim, [("d1", "outlet"), ("d2", "outlet"), ("p", "inlet")], 0.5)
    m2, h2 = _check_along_run(sim, [("p", "outlet"), ("x", "outlet")], 0.8)
    assert max(m1, h1, m2, h2) < 1e-10
    assert abs(sim.run(t_end=sim.t + 0.1).summary["mass_error_relative"]) < 1e-9


def test_matched_junction_does_not_reflect():
    """Eq. 9.68: daughters with Zc2 = Zc3 = 2 Zc1 transmit without reflection (Gamma = 0)."""
    d = {"area": 78.5e-6 / 2, "wall": {"laplace": {"beta": 324.97e3 * 2 ** 0.5}}}  # same c, half area
    doc = {"solver": {"output_interval": 2e-4},
           "vessels": [vessel("a", nodes=401, **V1), vessel("b", nodes=401, **d), vessel("c", nodes=401, **d)],
           "junctions": [["a.outlet", "b.inlet", "c.inlet"]],
           "boundaries": {"a.inlet": {"inflow": PULSE}, "b.outlet": {"reflection": 0.0},
                          "c.outlet": {"reflection": 0.0}},
           "probes": {"S1": "a@0.5", "S2": "b@0.5"}}
    r = build(doc).run(t_end=0.45)
    p1 = r.probes["S1"]["p"]
    incident = p1[r.t < 0.2].max()
    reflected = np.abs(p1[(r.t > 0.25) & (r.t < 0.4)]).max()
    assert reflected / incident < 0.01
    assert r.probes["S2"]["p"].max() / incident == pytest.approx(1.0, rel=0.02)
