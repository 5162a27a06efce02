"""Reading openBF's YAML networks: graph counts, tapers, wall stiffness, outlets, inflow and period;
keys that openBF ignores (a warning, or an error with ``strict``), ``write_results``, ``to_save`` and
added probes.

Expected values are computed here from the raw YAML (and the README's formulas), independently of
the reader; what openBF does with each key is openBF's source (docs/oned.md, "openBF networks").
"""

from __future__ import annotations

import math
import shutil
import warnings

import numpy as np
import pytest
import yaml

from tests.conftest import BENCHMARKS, require
from venosus.errors import InputError
from venosus.oned import boundaries as bc
from venosus.oned.config import load_network, read_network_file
from venosus.oned.openbf import OpenBFWarning, openbf_h0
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
    with pytest.warns(OpenBFWarning, match=r"network\[5\]\.outlet: openBF ignores this key .*\(and in 30 more"):
        loaded = load_network(ADAN56)  # its 31 'outlet: wk3' lines (openBF picks the outlet from R1/R2/Cc)
    return loaded, yaml.safe_load(ADAN56.read_text())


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


def test_ibif_impedance_matching(tmp_path):
    net, _ = _ibif_copy(tmp_path, lambda d: d["network"][1].update(inlet_impedance_matching=True))
    v = net.vessels[1]
    a0 = v.reference_area()[-1:]
    zc = 1060.0 * v.wall.wave_speed(a0, a0, 1060.0)[0] / a0[0]
    wk = by_end(net)["d1.outlet"]
    assert wk.block.R1 == pytest.approx(zc, rel=1e-12)
    assert wk.block.R1 + wk.block.R2 == pytest.approx(6.8123e7 + 3.1013e9, rel=1e-12)
    assert by_end(net)["d2.outlet"].block.R1 == 6.8123e7  # unchanged


def _ibif_copy(tmp_path, change, strict=False, probes=None, file=False):
    """A changed copy of ibif.yaml (with its inlet file) read back; ``file``: the whole NetworkFile."""
    require(IBIF)
    shutil.copy(IBIF.parent / "ibif_inlet.dat", tmp_path / "ibif_inlet.dat")
    d = yaml.safe_load(IBIF.read_text())
    change(d)
    path = tmp_path / "ibif.yaml"
    path.write_text(yaml.safe_dump(d, sort_keys=False))
    f = read_network_file(path, strict=strict, probes=probes)
    return f if file else (f.network, f.options)


def _warned(tmp_path, change, **kw):
    """The NetworkFile of a changed ibif copy and the OpenBFWarning lines it gave (checked against
    ``.warnings``: one line each, naming the file)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        f = _ibif_copy(tmp_path, change, file=True, **kw)
    lines = [str(w.message) for w in caught if issubclass(w.category, OpenBFWarning)]
    assert tuple(lines) == f.warnings
    for line in lines:
        assert "\n" not in line and line.startswith(f"{tmp_path / 'ibif.yaml'}: "), line
    return f, lines


def _zc(vessel, rho=1060.0):
    a0 = vessel.reference_area()[-1:]
    return float(rho * vessel.wall.wave_speed(a0, a0, rho)[0] / a0[0])


def test_ibif_taper_reflection_derived_R2_and_given_M(tmp_path):
    def change(d):
        p = d["network"][0]
        del p["R0"], p["h0"]
        p.update(Rp=0.008, Rd=0.007, M=40, Pext=500.0, gamma_profile=2)
        d1 = d["network"][1]
        for k in ("R1", "R2", "Cc", "inlet_impedance_matching"):
            d1.pop(k)
        d1.update(Rt=0.3)
        d2 = d["network"][2]
        d2.pop("R2")
        d2.pop("inlet_impedance_matching")
        d2.update(R1=2.0e8, Pout=1000.0)

    f, lines = _warned(tmp_path, change)
    assert lines == []  # nothing here that openBF ignores
    net = f.network
    v = net.vessels[0]
    assert v.nodes == 40 and v.external_pressure == 500.0 and v.gamma == 2
    assert (v.area_inlet, v.area_outlet) == pytest.approx((math.pi * 0.008 ** 2, math.pi * 0.007 ** 2))
    A0 = v.reference_area()
    r = np.sqrt(A0 / math.pi)
    assert np.allclose(v.wall.beta_at(A0), beta_readme(500e3, openbf_h0(r), A0), rtol=1e-12)
    ends = by_end(net)
    assert isinstance(ends["d1.outlet"], bc.Reflection) and ends["d1.outlet"].gamma == 0.3
    # R1 and Cc without R2: openBF's R2 = R1 - rho c0 / A0 with R1 in series (vessel.jl:223-225)
    wk = ends["d2.outlet"]
    zc = _zc(net.vessels[2])
    assert 1e7 < zc < 2.0e8
    assert (wk.block.R1, wk.block.C) == (2.0e8, 3.6664e-10)
    assert wk.block.R2 == pytest.approx(2.0e8 - zc, rel=1e-12)
    assert wk.p0(0.0) == 1000.0
    # R2: 0 is openBF's "absent" too
    net, _ = _ibif_copy(tmp_path, lambda d: d["network"][2].update(R1=2.0e8, R2=0))
    assert by_end(net)["d2.outlet"].block.R2 == pytest.approx(2.0e8 - zc, rel=1e-12)


def test_derived_R2_must_be_positive_and_Cc_is_required(tmp_path):
    def low_R1(d):
        d["network"][1].pop("R2")
        d["network"][1]["R1"] = 1.0e6

    with pytest.raises(InputError, match=r"network\[1\]\.R1: R2 is absent, and openBF's R2 = R1 - rho c0/A0 = "
                       r"1e\+06 - .* is not positive: give R2$"):
        _ibif_copy(tmp_path, low_R1)
    with pytest.raises(InputError, match=r"network\[2\]\.Cc: missing \(required by the Windkessel outlet"):
        _ibif_copy(tmp_path, lambda d: d["network"][2].pop("Cc"))


def test_gamma_profile_default_is_openbfs(tmp_path):
    net, _ = _ibif_copy(tmp_path, lambda d: d["network"][1].pop("gamma_profile"))
    assert [v.gamma for v in net.vessels] == [9, 2, 9]  # openBF's default 2 (vessel.jl:255)


IGNORED = [
    # (change, key path as written, fragments of what openBF does)
    ("top-level", lambda d: d.update(comment="from the paper"), "comment",
     ["openBF ignores this key; venosus ignores it too"]),
    ("solver", lambda d: d["solver"].update(Cfl=d["solver"].pop("Ccfl")), "solver.Cfl",
     ["did you mean 'Ccfl'?", "solver.Ccfl is required (venosus uses Ccfl = 0.9)"]),
    ("blood", lambda d: d["blood"].update(muu=d["blood"].pop("mu")), "blood.muu",
     ["did you mean 'mu'?", "venosus uses mu = 0"]),
    ("segment", lambda d: d["network"][0].update(lenght=1), "network[0].lenght", ["openBF ignores this key"]),
    ("gamma", lambda d: d["network"][1].update({"gamma profile": d["network"][1].pop("gamma_profile")}),
     "network[1].gamma profile", ["did you mean 'gamma_profile'?", "default gamma_profile = 2"]),
    ("R0-and-Rp", lambda d: d["network"][0].update(Rp=0.007), "network[0].R0",
     ["ignores R0 when Rp is given"]),
    ("initial_pressure", lambda d: d["network"][0].update(initial_pressure=1e4), "network[0].initial_pressure",
     ["reads it but never uses it"]),
    ("outlet-on-junction", lambda d: d["network"][0].update(R1=1e7), "network[0].R1",
     ["tn starts another segment", "no outlet"]),
    ("outlet-key", lambda d: d["network"][1].update(outlet="wk2"), "network[1].outlet",
     ["picks the outlet from R1/R2/Cc/Rt", "R1 + (R2 || Cc)"]),
    ("Rt-on-windkessel", lambda d: d["network"][1].update(Rt=0.5), "network[1].Rt",
     ["ignores Rt on a Windkessel outlet"]),
    ("write_results", lambda d: d.update(write_results=["P", "p"]), "write_results[1]",
     ["openBF writes only P, Q, u and A", "did you mean 'P'?"]),
]


@pytest.mark.parametrize("change, where, fragments", [c[1:] for c in IGNORED], ids=[c[0] for c in IGNORED])
def test_ignored_key_warns_and_strict_refuses(tmp_path, change, where, fragments):
    f, lines = _warned(tmp_path, change)
    assert len(lines) == 1, lines
    head = f"{tmp_path / 'ibif.yaml'}: {where}: "
    assert lines[0].startswith(head), lines[0]
    for frag in fragments:
        assert frag in lines[0], (frag, lines[0])
    with pytest.raises(InputError) as exc:
        _ibif_copy(tmp_path, change, strict=True)
    text = str(exc.value)
    assert text.startswith(head) and "strict" in text and "\n" not in text, text
    assert text.startswith(lines[0].split(" (and in ")[0])


def test_ignored_keys_keep_openbfs_values(tmp_path):
    def change(d):
        d["solver"].update(Cfl=d["solver"].pop("Ccfl"))
        d["blood"].update(muu=d["blood"].pop("mu"))
        d["network"][0].update(Rp=0.007, initial_pressure=1e4)
        d["network"][1].update(Rt=0.5, outlet="reflection")

    f, lines = _warned(tmp_path, change)
    assert len(lines) == 6
    assert f.options.cfl == 0.9 and f.network.blood.viscosity == 0.0
    v = f.network.vessels[0]
    assert v.area_inlet == v.area_outlet == pytest.approx(math.pi * 0.007 ** 2)  # Rp, Rd = Rp
    assert isinstance(by_end(f.network)["d1.outlet"], bc.WindkesselEnd)  # R1, R2, Cc win over Rt and outlet


def test_same_key_in_many_segments_is_one_line(tmp_path):
    def change(d):
        for seg in d["network"]:
            seg["gamma profile"] = seg.pop("gamma_profile")

    _, lines = _warned(tmp_path, change)
    assert len(lines) == 1
    assert lines[0].startswith(f"{tmp_path / 'ibif.yaml'}: network[0].gamma profile: openBF ignores this key")
    assert lines[0].endswith("(and in 2 more segments)")


def test_features_venosus_does_not_model_stay_errors(tmp_path):
    _ibif_copy(tmp_path, lambda d: d["network"][0].update({"initial_flow": 0.0, "visco-elastic": False}))
    with pytest.raises(InputError, match=r"network\[0\]\.initial_flow: a nonzero initial flow is not supported"):
        _ibif_copy(tmp_path, lambda d: d["network"][0].update(initial_flow=1e-6))
    with pytest.raises(InputError, match=r"network\[0\]\.visco-elastic: openBF's visco-elastic wall is not"):
        _ibif_copy(tmp_path, lambda d: d["network"][0].update({"visco-elastic": True}))
    with pytest.raises(InputError, match=r"network\[0\]\.tn: sn and tn are both 1"):
        _ibif_copy(tmp_path, lambda d: d["network"][0].update(tn=1))
    with pytest.raises(InputError, match=r"write_results: expected a list of quantities among P, Q, u, A"):
        _ibif_copy(tmp_path, lambda d: d.update(write_results="P"))
    with pytest.raises(InputError, match=r"network\[1\]\.Rt: 1\.5 is out of range"):
        _ibif_copy(tmp_path, lambda d: d["network"][1].update(Rt=1.5))


def test_inlet_file_defaults_to_project_name(tmp_path):
    net, opts = _ibif_copy(tmp_path, lambda d: d.pop("inlet_file"))  # project_name: ibif
    assert opts.period == pytest.approx(1.1)
    with pytest.raises(InputError, match=r"ibif\.yaml: inlet_file: missing \(required, or project_name"):
        _ibif_copy(tmp_path, lambda d: [d.pop("inlet_file"), d.pop("project_name")])


def test_inlet_rows_out_of_order_are_sorted_with_a_warning(tmp_path):
    t, q = np.loadtxt(require(IBIF.parent / "ibif_inlet.dat")).T
    rows = list(zip(t, q))
    rows[10], rows[11] = rows[11], rows[10]
    (tmp_path / "swapped.dat").write_text("".join(f"{float(a)!r} {float(b)!r}\n" for a, b in rows))
    f, lines = _warned(tmp_path, lambda d: d.update(inlet_file="swapped.dat"))
    assert len(lines) == 1 and lines[0].startswith(f"{tmp_path / 'ibif.yaml'}: inlet_file: the times of "
                                                   f"swapped.dat go back at line 12; openBF reads")
    sig = by_end(f.network)["parent.inlet"].signal
    assert sig.t == tuple(t) and sig.values == tuple(q)
    with pytest.raises(InputError, match="strict"):
        _ibif_copy(tmp_path, lambda d: d.update(inlet_file="swapped.dat"), strict=True)
    rows[11] = (rows[10][0], rows[11][1])  # a time given twice: no order fixes it
    (tmp_path / "swapped.dat").write_text("".join(f"{float(a)!r} {float(b)!r}\n" for a, b in rows))
    with pytest.raises(InputError, match="time must increase"):
        _ibif_copy(tmp_path, lambda d: d.update(inlet_file="swapped.dat"))


def test_write_results_and_to_save_select_columns(tmp_path):
    f = _ibif_copy(tmp_path, lambda d: None, file=True)
    assert f.columns.quantities == ("p", "q", "A", "u")  # ibif: ["P", "Q", "A", "u"]
    assert f.columns.header(["d1"]) == ["t", "d1.p", "d1.q", "d1.A", "d1.u"]
    f = _ibif_copy(tmp_path, lambda d: d.update(write_results=["u", "P"]), file=True)
    assert f.columns.quantities == ("p", "u")  # column order is venosus' p, q, A, u
    f = _ibif_copy(tmp_path, lambda d: d.pop("write_results"), file=True)
    assert f.columns.quantities == ("p", "q", "A")  # absent: venosus' default
    f = _ibif_copy(tmp_path, lambda d: d.update(write_results=[]), file=True)
    assert f.columns.header(["parent", "d1", "d2"]) == ["t"]  # openBF writes no waveforms
    f = _ibif_copy(tmp_path, lambda d: d["network"][1].update(to_save=False), file=True)
    assert [p.name for p in f.network.probes] == ["parent", "d1", "d2"]  # still sampled (periodic stop)
    assert f.columns.header(["parent", "d1", "d2"]) == ["t"] + [f"{n}.{q}" for n in ("parent", "d2")
                                                                for q in ("p", "q", "A", "u")]


def test_probes_in_the_file_and_as_arguments(tmp_path):
    def change(d):
        d["probes"] = {"d1_early": "d1@0.25", "parent_in": "parent @ 0"}

    net, _ = _ibif_copy(tmp_path, change, probes=["late=d2@0.8"])
    assert [(p.name, p.vessel, p.fraction) for p in net.probes][3:] == [
        ("d1_early", "d1", 0.25), ("parent_in", "parent", 0.0), ("late", "d2", 0.8)]
    net, _ = _ibif_copy(tmp_path, lambda d: None, probes={"late": "d2@1"})
    assert net.probes[-1].name == "late" and net.probes[-1].fraction == 1.0


PROBE_ERRORS = [
    ({"x": "d9@0.5"}, None, r"ibif\.yaml: probes\.x: no vessel named 'd9' \(did you mean 'd[12]'\?\)$"),
    ({"x": "d1@1.5"}, None, r"probes\.x: fraction 1\.5 is out of range \(expected 0\.\.1"),
    ({"x": "d1@-0.1"}, None, r"probes\.x: fraction -0\.1 is out of range"),
    ({"x": "d1@half"}, None, r"probes\.x: 'half' is not a number"),
    ({"x": "d1"}, None, r"probes\.x: expected 'VESSEL@FRACTION'"),
    ({"d1": "d2@0.5"}, None, r"probes\.d1: the probe name 'd1' is already used by the midpoint probe of vessel"),
    ({"a b": "d2@0.5"}, None, r"probes\.a b: the probe name 'a b' may only contain"),
    (["d1@0.5"], None, r"probes: expected a mapping of probe names"),
    (None, ["x=d9@0.5"], r"ibif\.yaml: --probe x=d9@0\.5: no vessel named 'd9'"),
    (None, ["x=d1@2"], r"--probe x=d1@2: fraction 2 is out of range"),
    (None, ["x=d1@0.5", "x=d2@0.5"], r"--probe x=d2@0\.5: the probe name 'x' is already used by --probe x=d1@0\.5"),
    (None, ["d2=d1@0.5"], r"--probe d2=d1@0\.5: the probe name 'd2' is already used by the probe d2 of"),
    (None, ["d1@0.5"], r"--probe d1@0\.5: expected NAME=VESSEL@FRACTION"),
    ({"x": "d1@0.5"}, ["x=d2@0.5"], r"--probe x=d2@0\.5: the probe name 'x' is already used"),
]


@pytest.mark.parametrize("in_file, given, message", PROBE_ERRORS)
def test_bad_probes_are_one_line_errors_naming_the_key(tmp_path, in_file, given, message):
    def change(d):
        if in_file is not None:
            d["probes"] = in_file

    with pytest.raises(InputError, match=message) as exc:
        _ibif_copy(tmp_path, change, probes=given)
    assert "\n" not in str(exc.value)
