"""Sec. 9.3 'Conservation of mass': a pulse into a closed vessel and back out of its inlet.

The thesis reports m_eps = 100 (1 - m_out / m_in) = 0.047, 0.096, 0.201 % for L = 0.2, 0.4, 0.8 m;
the target here is below 0.005 %, and the network-wide volume balance is checked to round-off.
"""

import pytest

from tests.oned.helpers import PULSE, V1, build, vessel


@pytest.mark.parametrize("length,nodes", [(0.2, 401), (0.4, 801), (0.8, 1601)])
def test_closed_vessel_returns_the_mass_it_received(length, nodes):
    sim = build({"solver": {"cfl": 0.95},
                 "vessels": [vessel("v1", length=length, nodes=nodes, **V1)],
                 "boundaries": {"v1.inlet": {"inflow": PULSE}, "v1.outlet": {"reflection": 1.0}},
                 "probes": {"S1": "v1@0.5"}})
    t_end = 0.05 + 2 * length / 1.2 + 0.1  # the reflected pulse has left through the inlet
    s = sim.run(t_end=t_end).summary
    m_in, m_out = s["volume_in_m3"], s["volume_out_m3"]
    assert m_in == pytest.approx(3.925e-7 * 0.01 * (2 * 3.141592653589793) ** 0.5, rel=1e-3)
    m_eps = 100.0 * (1.0 - m_out / m_in)
    assert abs(m_eps) < 0.005
    # the discrete volume balance holds to round-off at any time
    assert abs(s["mass_error_relative"]) < 1e-10


def test_volume_balance_through_junctions_and_windkessels():
    doc = {"vessels": [vessel("a", nodes=41), vessel("b", nodes=31), vessel("c", nodes=21)],
           "junctions": [["a.outlet", "b.inlet", "c.inlet"]],
           "boundaries": {"a.inlet": {"inflow": {"constant": 2e-6}, "reflection": 1.0},
                          "b.outlet": {"windkessel": {"R1": 2e7, "R2": 2e8, "C": 1e-10}},
                          "c.outlet": {"resistance": {"R": 3e8}}}}
    s = build(doc).run(t_end=0.3).summary
    assert s["stored_volume_change_m3"] > 0
    assert abs(s["mass_error_relative"]) < 1e-10
