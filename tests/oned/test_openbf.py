"""Reading openBF's YAML networks: graph counts, tapers, wall stiffness, outlets, inflow and period.

Expected values are computed here from the raw YAML (and the README's formulas), independently of
the reader.
"""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
import yaml

from tests.conftest import BENCHMARKS, require
from venosus.oned import boundaries as bc
from venosus.oned.config import load_network
from venosus.oned.openbf import openbf_h0
from venosus.units import MMHG

MODELS = BENCHMARKS
ADAN56 = MODELS / "boileau2015" / "adan56" / "adan56.yaml"
IBIF = MODELS / "boileau2015" / "ibif" / "ibif.yaml"


def beta_readme(E, h0, A0):
    """README: p = beta_o (sqrt(A/A0) - 1), beta_o = sqrt(pi) E h0 / ((1 - 0.5^2) sqrt(A0)) in openBF's
    scaling; in venosus' Laplace form p = beta (sqrt(A) - sqrt(A0)), beta = beta_o / sqrt(A0)."""
    return math.sqrt(math.pi) * E * h0 / (0.75 * A0)


@pytest.fixture(scope="module")
def adan():
    require(ADAN56)
    return load_network(ADAN56), yaml.safe_load(ADAN56.read_text())


@pytest.fixture(scope="module")
def ibif():
    require(IBIF)
    return load_network(IBIF), yaml.safe_load(IBIF.read_text())


def by_end(net):
    return {str(end): spec for end, spec in net.boundaries}


def test_adan56_counts(adan):
    (net, opts), raw = adan
    segs = raw["network"]
    assert len(net.vessels) == len(segs) == 77
    assert sum(v.nodes for v in net.vessels) == 8859
    assert [v.name for v in net.vessels] == [s["label"] for s in segs]
    outlets = [s for s in segs if "R1" in s or "Rt" in s or "Cc" in s]
    assert len(outlets) == 31
    sources = {s["sn"] for s in segs}
    targets = {s["tn"] for s in segs}
    assert len(sources - targets) == 1
    assert len(net.boundaries) == 31 + 1
    # every internal node (neither the inlet nor an outlet) is a junction
    internal = (sources | targets) - (sources - targets) - {s["tn"] for s in outlets}
    assert len(net.junctions) == len(internal) == 46
    # every end used once: 2 per vessel
    assert sum(len(j) for j in net.junctions) + len(net.boundaries) == 2 * 77
    assert len(net.probes) == 77 and all(p.fraction == 0.5 for p in net.probes)


def test_adan56_tapers_and_default_h0(adan):
    (net, _), raw = adan
    for seg, v in zip(raw["network"], net.vessels):
        rp, rd = seg.get("Rp", seg.get("R0")), seg.get("Rd", seg.get("R0"))
        assert v.length == seg["L"] and v.nodes == seg["M"]
        assert v.area_inlet == pytest.approx(math.pi * rp ** 2, rel=1e-14)
        assert v.area_outlet == pytest.approx(math.pi * rd ** 2, rel=1e-14)
        assert v.external_pressure == seg.get("Pext", 0.0)
        assert v.gamma == seg["gamma_profile"] == 2
        assert "h0" not in seg
        # tapering linear in radius; beta per node from openBF's h0(R0)
        A0 = v.reference_area()
        r = np.linspace(rp, rd, v.nodes)
        assert np.allclose(A0, math.pi * r ** 2, rtol=1e-12)
        h0 = r * (0.2802 * np.exp(-505.3 * r) + 0.1324 * np.exp(-11.14 * r))
        assert np.allclose(v.wall.beta_at(A0), beta_readme(float(seg["E"]), h0, A0), rtol=1e-12)
    v = net.vessels[0]  # aortic_arch_I tapers: 15.95 mm -> 12.95 mm
    assert v.area_inlet > 1.5 * v.area_outlet
    beta = v.wall.beta_at(v.reference_area())
    assert beta[-1] > beta[0]  # stiffer where narrower


def test_openbf_h0_formula():
    r = 0.01
    assert openbf_h0(r) == pytest.approx(r * (0.2802 * math.exp(-5.053) + 0.1324 * math.exp(-0.1114)))
    assert 0.05 * r < openbf_h0(r) < 0.2 * r


def test_adan56_windkessels(adan):
    (net, _), raw = adan
    ends = by_end(net)
    for seg in raw["network"]:
        if "R1" not in seg:
            continue
        spec = ends[f"{seg['label']}.outlet"]
        assert isinstance(spec, bc.WindkesselEnd)
        assert (spec.block.R1, spec.block.R2, spec.block.C) == tuple(float(seg[k]) for k in ("R1", "R2", "Cc"))
        assert spec.p0(0.0) == 0.0


def test_adan56_inflow_and_solver(adan):
    (net, opts), raw = adan
    inlet = [spec for end, spec in net.boundaries if isinstance(spec, bc.Inflow)]
    assert len(inlet) == 1 and inlet[0].reflection == 1.0
    assert str(next(e for e, s in net.boundaries if s is inlet[0])) == "aortic_arch_I.inlet"
    t, q = np.loadtxt(ADAN56.parent / raw["inlet_file"]).T
    assert opts.period == pytest.approx(t[-1] - t[0]) == pytest.approx(1.0)
    assert inlet[0].signal.period == opts.period
    assert np.allclose(inlet[0].signal(t[:-1]), q[:-1], rtol=1e-12, atol=0)
    assert opts.cfl == raw["solver"]["Ccfl"] == 0.9
    assert opts.cycles == raw["solver"]["cycles"] == 10
    assert opts.tolerance == pytest.approx(raw["solver"]["convergence_tolerance"] * MMHG)
    assert net.blood.density == 1060.0 and net.blood.viscosity == 0.004


def test_ibif(ibif):
    (net, opts), raw = ibif
    assert [v.name for v in net.vessels] == ["parent", "d1", "d2"]
    # no M: openBF's spacing, max(5, ceil(L / 1 mm))
    assert [v.nodes for v in net.vessels] == [86, 85, 85]
    assert [tuple(map(str, j)) for j in net.junctions] == [("parent.outlet", "d1.inlet", "d2.inlet")]
    ends = by_end(net)
    assert set(ends) == {"parent.inlet", "d1.outlet", "d2.outlet"}
    assert isinstance(ends["parent.inlet"], bc.Inflow) and ends["parent.inlet"].reflection == 1.0
    assert isinstance(raw["network"][0]["E"], str)  # PyYAML reads 500.0e3 as text: taken as the number
    for seg, v in zip(raw["network"], net.vessels):
        A0 = math.pi * float(seg["R0"]) ** 2
        assert v.area_inlet == v.area_outlet == pytest.approx(A0, rel=1e-14)
        assert v.wall.beta_at(np.array([A0]))[0] == pytest.approx(beta_readme(float(seg["E"]), float(seg["h0"]), A0), rel=1e-12)
        assert v.gamma == 9 and v.profile_set
    for name in ("d1", "d2"):
        seg = next(s for s in raw["network"] if s["label"] == name)
        wk = ends[f"{name}.outlet"]
        assert isinstance(wk, bc.WindkesselEnd)
        assert (wk.block.R1, wk.block.R2, wk.block.C) == (6.8123e7, 3.1013e9, 3.6664e-10)
        assert seg["inlet_impedance_matching"] is False
    t, q = np.loadtxt(IBIF.parent / "ibif_inlet.dat").T
    assert opts.period == pytest.approx(1.1) == pytest.approx(t[-1] - t[0])
    sig = ends["parent.inlet"].signal
    assert sig(0.5 * (t[10] + t[11])) == pytest.approx(0.5 * (q[10] + q[11]), rel=1e-12)
    assert sig(t[10] + opts.period) == pytest.approx(q[10], rel=1e-12)  # periodic


def _ibif_copy(tmp_path, change):
    require(IBIF)
    shutil.copy(IBIF.parent / "ibif_inlet.dat", tmp_path / "ibif_inlet.dat")
    d = yaml.safe_load(IBIF.read_text())
    change(d)
    path = tmp_path / "ibif.yaml"
    path.write_text(yaml.safe_dump(d, sort_keys=False))
    return load_network(path)


def test_ibif_impedance_matching(tmp_path):
    net, _ = _ibif_copy(tmp_path, lambda d: d["network"][1].update(inlet_impedance_matching=True))
    v = net.vessels[1]
    a0 = v.reference_area()[-1:]
    zc = 1060.0 * v.wall.wave_speed(a0, a0, 1060.0)[0] / a0[0]
    wk = by_end(net)["d1.outlet"]
    assert wk.block.R1 == pytest.approx(zc, rel=1e-12)
    assert wk.block.R1 + wk.block.R2 == pytest.approx(6.8123e7 + 3.1013e9, rel=1e-12)
    assert by_end(net)["d2.outlet"].block.R1 == 6.8123e7  # unchanged


def test_ibif_taper_reflection_wk2_and_given_M(tmp_path):
    def change(d):
        p = d["network"][0]
        del p["R0"], p["h0"]
        p.update(Rp=0.008, Rd=0.007, M=40, Pext=500.0, gamma_profile=2)
        d1 = d["network"][1]
        for k in ("R1", "R2", "Cc", "inlet_impedance_matching"):
            d1.pop(k)
        d1.update(outlet="reflection", Rt=0.3)
        d2 = d["network"][2]
        d2.pop("R2")
        d2.pop("inlet_impedance_matching")
        d2.update(outlet="wk2", Pout=1000.0)

    net, _ = _ibif_copy(tmp_path, change)
    v = net.vessels[0]
    assert v.nodes == 40 and v.external_pressure == 500.0 and v.gamma == 2
    assert (v.area_inlet, v.area_outlet) == pytest.approx((math.pi * 0.008 ** 2, math.pi * 0.007 ** 2))
    A0 = v.reference_area()
    r = np.sqrt(A0 / math.pi)
    assert np.allclose(v.wall.beta_at(A0), beta_readme(500e3, openbf_h0(r), A0), rtol=1e-12)
    ends = by_end(net)
    assert isinstance(ends["d1.outlet"], bc.Reflection) and ends["d1.outlet"].gamma == 0.3
    wk2 = ends["d2.outlet"]
    assert (wk2.block.R1, wk2.block.R2, wk2.block.C) == (0.0, 6.8123e7, 3.6664e-10)
    assert wk2.p0(0.0) == 1000.0
