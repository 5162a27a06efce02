"""Periodic runs: cycle-to-cycle convergence of probe pressure, and openBF's ADAN56 (slow)."""

import numpy as np
import pytest

from tests.oned.helpers import BENCHMARKS, build, vessel
from venosus.oned.config import load_network
from venosus.oned.simulation import Simulation


def _pulsatile(tolerance=None):
    sig = {"fourier": {"period": 0.5, "mean": 4e-6, "sin": [3e-6, 1e-6]}}
    doc = {"vessels": [vessel("a", length=0.15, nodes=61), vessel("b", length=0.1, nodes=41)],
           "junctions": [["a.outlet", "b.inlet"]],
           "boundaries": {"a.inlet": {"inflow": sig, "reflection": 1.0},
                          "b.outlet": {"windkessel": {"R1": 1.5e7, "R2": 1e8, "C": 5e-10}}},
           "probes": {"mid": "b@0.5"}}
    # start near the mean state: the slow mode (vessel compliance x Windkessel resistance) is ~1.6 s
    solver = {"initial_pressure": 400.0}
    if tolerance:
        solver["tolerance"] = tolerance
    return build(doc, **solver)


def test_cycle_changes_shrink_and_the_run_stops_when_periodic():
    r = _pulsatile().run(cycles=8)
    ch = np.array(r.summary["cycle_change_Pa"])
    assert len(ch) == 7 and r.summary["cycles"] == 8 and r.summary["converged"] is None
    assert np.all(np.diff(ch) < 0)
    tol = 0.5 * (ch[2] + ch[3])  # the change falls below it at cycle 5
    r2 = _pulsatile(tolerance=tol).run(cycles=20)
    assert r2.summary["converged"] is True
    assert r2.summary["cycles"] == 5
    assert r2.summary["cycle_change_Pa"][-1] < tol
    # mean pressure of the last cycle: mean flow times total resistance (the network is short)
    n = round(0.5 / 1e-3)
    assert r.probes["mid"]["p"][-n:].mean() == pytest.approx(4e-6 * 1.15e8, rel=0.02)


def test_not_converged_within_the_cycle_budget_is_reported():
    r = _pulsatile(tolerance=1e-9).run(cycles=3)
    assert r.summary["converged"] is False and r.summary["cycles"] == 3


@pytest.mark.slow
def test_adan56_reaches_periodic_state():
    path = BENCHMARKS / "boileau2015" / "adan56" / "adan56.yaml"
    if not path.exists():
        pytest.skip("benchmark networks not present")
    net, opts = load_network(path)
    assert len(net.vessels) == 77 and sum(v.nodes for v in net.vessels) == 8859
    r = Simulation(net, opts).run(cycles=10)
    s = r.summary
    assert s["converged"] is True, s["cycle_change_Pa"]
    assert s["cycle_change_Pa"][-1] < 133.322
    assert abs(s["mass_error_relative"]) < 1e-10
    assert s["junction_residual_max"] <= 1e-11
    aorta = r.probes["aortic_arch_I"]["p"]
    assert 60 * 133.322 < aorta[-1000:].min() < aorta[-1000:].max() < 200 * 133.322
