"""``venosus fetal sweep``: sweep-file schema, grid expansion, Monte Carlo sampling and the Table 6.1
spread (pure, no runs), then the Dask runner end to end on tiny sweeps (coarse numerics, ~2 s a case):
incremental files, failures recorded, resume after an interruption, a changed sweep file refused."""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from tests.conftest import read_table
from venosus.errors import InputError
from venosus.fetal.case import FetalCase
from venosus import sweep as sw
from venosus.sweep import runner as sr

FAST = {"nodes_per_mm": 2.0, "tolerance_mmHg": 0.05}  # periodic after ~6 cycles, ~2 s a case


def write(tmp_path: Path, data: dict, name: str = "sweep.yaml") -> Path:
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data, sort_keys=False))
    return p


def spec_of(tmp_path, data) -> sw.SweepSpec:
    return sw.load_sweep(write(tmp_path, data))


def grid(**g):
    return {"name": "g", "grid": g}


def mc(parameters=None, samples=8, seed=1, **extra):
    m = {"samples": samples, "seed": seed, **extra}
    if parameters is not None:
        m["parameters"] = parameters
    return {"name": "m", "monte_carlo": m}


# -- Table 6.1 ---------------------------------------------------------------------------------------
def test_embedded_table_6_1_equals_the_spec_table():
    spec_rows = [r for r in read_table("table_6_1_iuv_dv_parameters.csv") if any(r.values())]
    ours = sw.table_6_1()
    assert len(ours) == len(spec_rows) == 12
    for a, b in zip(ours, spec_rows):
        assert a["vessel"] == b["vessel"] and a["sample"] == b["sample"]
        for k in ("Ri_mm", "a1_Pa", "a2_Pa", "a3", "eps_mmHg"):
            assert a[k] == float(b[k]), (a["vessel"], a["sample"], k)


def test_wall_statistics_are_the_mean_and_std_rows():
    assert sw.wall_statistics("IUV") == {"a1": (1320.5, 743.8), "a2": (702.1, 546.1), "a3": (5.55, 5.95)}
    assert sw.wall_statistics("DV") == {"a1": (374.4, 481.2), "a2": (1128.9, 775.9), "a3": (6.16, 5.63)}


def test_table_8_2_mapping_of_the_means_is_the_reference_case():
    """Table 8.2 (the FetalCase defaults) is the Table 6.1 mean with c1 = a1, k1 = a2, k2 = a3 (rounded)."""
    ref = FetalCase()
    for vessel in ("IUV", "DV"):
        st = sw.wall_statistics(vessel)
        c1, k1, k2 = sw.map_wall(st["a1"][0], st["a2"][0], st["a3"][0], "table_8_2")
        f_c1, f_k1, f_k2 = sw.wall_fields(vessel)
        assert c1 == getattr(ref, f_c1)
        assert k1 == pytest.approx(getattr(ref, f_k1), abs=0.15)   # 702.1 vs 702.0
        assert k2 == pytest.approx(getattr(ref, f_k2), abs=0.051)  # 5.55 vs 5.5, 6.16 vs 6.2


def test_energy_mapping_is_the_same_strain_energy():
    """k1 = 2 a2 a3, k2 = a3: Eq. 8.12 with (c1, k1, k2) is Eq. 6.8 with (a1, a2, a3)."""
    from venosus.wall.materials import IsoExp

    a1, a2, a3 = 374.4, 1128.9, 6.16
    c1, k1, k2 = sw.map_wall(a1, a2, a3, "energy")
    assert (c1, k2) == (a1, a3) and k1 == pytest.approx(2 * a2 * a3)
    m = IsoExp.from_ck(c1, float(k1), k2)
    assert (m.a1, m.a2, m.a3) == pytest.approx((a1, a2, a3))
    with pytest.raises(InputError, match="mapping 'bogus'"):
        sw.map_wall(1, 1, 1, "bogus")


# -- schema errors -----------------------------------------------------------------------------------
@pytest.mark.parametrize("data, match", [
    ({"name": "x", "gird": {"PA_IVC_mmHg": [1]}}, r"unknown key 'gird' \(did you mean 'grid'\?\)"),
    (grid(PA_IVC_mmhg=[1, 2]), r"grid\.PA_IVC_mmhg: unknown parameter \(did you mean 'PA_IVC_mmHg'\?\)"),
    (grid(), r"grid: empty grid"),
    ({"name": "x", "grid": None}, r"grid: empty grid"),
    (grid(PA_IVC_mmHg=[]), r"grid\.PA_IVC_mmHg: empty list"),
    (grid(PA_IVC_mmHg=[1.5, "a"]), r"grid\.PA_IVC_mmHg\[1\]: expected a number"),
    (grid(PA_IVC_mmHg=[1.5, 1.5]), r"grid\.PA_IVC_mmHg\[1\]: 1\.5 is listed twice"),
    (grid(PA_IVC_mmHg=3.0), r"grid\.PA_IVC_mmHg: expected a list of values"),
    (grid(PA_IVC_mmHg={"from": 1, "to": 2, "step": 3}), r"unknown key 'step' \(did you mean 'steps'\?\)"),
    (grid(PA_IVC_mmHg={"from": 1, "to": 2, "steps": 1}), r"steps: 1 is too small"),
    (grid(PA_IVC_mmHg={"from": 1, "to": 1, "steps": 3}), r"equals from"),
    (grid(name=["a", "b"]), r"grid\.name: 'name' cannot be swept"),
    (grid(max_cycles=[10, 2.5]), r"max_cycles\[1\]: expected an integer"),
    ({"name": "x", "grid": {"PA_IVC_mmHg": [1]}, "monte_carlo": {"samples": 2}},
     r"expected exactly one of grid, monte_carlo"),
    ({"name": "x"}, r"expected exactly one of grid, monte_carlo; found name"),
    ({"grid": {"PA_IVC_mmHg": [1]}}, r"name: missing"),
    ({"name": "x", "base": "refrence", "grid": {"PA_IVC_mmHg": [1]}}, r"did you mean 'reference'"),
    ({"name": "x", "parameters": {"PA_IVC_mmHg": 2}, "grid": {"PA_IVC_mmHg": [1]}},
     r"both fixed \(parameters\) and swept"),
    ({"name": "x", "grid": {"PA_IVC_mmHg": [1]}, "outputs": ["PIV_DVinn"]},
     r"outputs\[0\]: unknown output 'PIV_DVinn' \(did you mean 'PIV_DVin'\?\)"),
    ({"name": "x", "grid": {"PA_IVC_mmHg": [1]}, "outputs": []}, r"outputs: empty list"),
    (mc({"c1_DV_Pa": {"gaussian": {"mean": 1, "sd": 1}}}), r"unknown key 'gaussian'"),
    (mc({"c1_DV_Pa": {"normal": {"mean": 1}}}), r"parameters\.c1_DV_Pa\.normal\.sd: missing"),
    (mc({"c1_DV_Pa": {"normal": {"mean": 1, "sd": -2}}}), r"normal\.sd: -2 is out of range"),
    (mc({"c1_DV_Pa": {"normal": {"mean": 1, "sd": 1, "sdd": 1}}}), r"unknown key 'sdd'"),
    (mc({"c1_DV_Pa": {"uniform": {"low": 2, "high": 1}}}), r"uniform\.high: 1 must be above low = 2"),
    (mc({"c1_DV_Pa": {"lognormal": {"median": -1, "sigma": 0.1}}}), r"lognormal\.median: -1 is out of range"),
    (mc({"c1_DV_Pa": {"normal": {"mean": 1, "sd": 1}, "uniform": {"low": 0, "high": 1}}}),
     r"expected exactly one of normal, uniform"),
    (mc({"c1_DV_Pa": {"relative_sd": 0}}), r"relative_sd: 0 is out of range"),
    (mc({"c1_DV_Pa": {"relative_range": 1.5}}), r"relative_range: 1\.5 is out of range"),
    (mc({"A_wave_extra_mmHg": {"relative_sd": 0.1}}), r"needs a non-zero base value"),
    (mc({"c1_DV_Pa": {"normal": {"mean": 1, "sd": 0.1}, "low": 5}}), r"leaves \(almost\) no probability"),
    (mc({"c1_DV_Pa": {"relative_sd": 0.1}, "c1_DV_pa": {"relative_sd": 0.1}}),
     r"parameters\.c1_DV_pa: unknown parameter"),
    (mc({"uv_model": {"relative_sd": 0.1}}), r"'uv_model' cannot be sampled"),
    (mc({"max_cycles": {"relative_sd": 0.1}}), r"'max_cycles' cannot be sampled"),
    (mc(), r"nothing to sample"),
    (mc({"c1_DV_Pa": {"relative_sd": 0.1}}, samples=0), r"samples: 0 is too small"),
    (mc({"c1_DV_Pa": {"relative_sd": 0.1}}, seed=-1), r"seed: -1 is too small"),
    (mc(wall_spread="table_6_2"), r"wall_spread: 'table_6_2' is not one of table_6_1"),
    (mc(wall_spread={"mapping": "energi"}), r"mapping: 'energi' is not one of .*did you mean 'energy'"),
    (mc(wall_spread={"vessels": ["LPV"]}), r"vessels\[0\]: 'LPV' is not one of IUV, DV"),
    (mc({"c1_DV_Pa": {"relative_sd": 0.1}}, wall_spread="table_6_1"), r"c1_DV_Pa: also sampled by wall_spread"),
    ({"name": "m", "monte_carlo": {"sample": 3, "seed": 1, "parameters": {"c1_DV_Pa": {"relative_sd": 0.1}}}},
     r"unknown key 'sample' \(did you mean 'samples'\?\)"),
])
def test_schema_errors_name_the_key(tmp_path, data, match):
    with pytest.raises(InputError, match=match) as exc:
        spec_of(tmp_path, data)
    assert str(tmp_path / "sweep.yaml") in str(exc.value)


def test_a_missing_sweep_file_and_bad_yaml(tmp_path):
    with pytest.raises(InputError, match="no such sweep file"):
        sw.load_sweep(tmp_path / "nope.yaml")
    p = tmp_path / "bad.yaml"
    p.write_text("name: [unclosed\n")
    with pytest.raises(InputError, match="not valid YAML"):
        sw.load_sweep(p)


# -- grid --------------------------------------------------------------------------------------------
def test_grid_is_a_full_factorial_with_the_last_parameter_fastest(tmp_path):
    spec = spec_of(tmp_path, grid(PA_IVC_mmHg=[1.5, 3.0, 4.5], D_DVout_mm={"from": 1.6, "to": 3.2, "steps": 5}))
    samples = sw.expand(spec)
    assert spec.size == len(samples) == 15
    assert [s.index for s in samples] == list(range(15))
    assert samples[0].parameters == {"PA_IVC_mmHg": 1.5, "D_DVout_mm": 1.6}
    assert samples[1].parameters == {"PA_IVC_mmHg": 1.5, "D_DVout_mm": 2.0}
    assert samples[14].parameters == {"PA_IVC_mmHg": 4.5, "D_DVout_mm": 3.2}
    assert [s.case.D_DVout_mm for s in samples[:5]] == [1.6, 2.0, 2.4, 2.8, 3.2]
    assert all(s.case.D_DVin_mm == FetalCase().D_DVin_mm for s in samples)  # the rest is the base case
    assert len({s.key for s in samples}) == 15
    assert samples[3].case.name == "g #3"


def test_grid_scale_log_spacing_strings_integers_and_fixed_parameters(tmp_path):
    spec = spec_of(tmp_path, {"name": "g", "base": "case6", "parameters": {"nodes_per_mm": 2.0},
                              "grid": {"D_DVin_mm": {"scale": [0.5, 1.0]},
                                       "C_HeR_ml_mmHg": {"from": 1, "to": 100, "steps": 3, "spacing": "log"},
                                       "uv_model": ["compartment", "cord"], "max_cycles": [10, 20.0]}})
    from venosus.sweep.spec import base_case

    base = base_case("case6", None)
    assert spec.base.nodes_per_mm == 2.0 and spec.fixed == (("nodes_per_mm", 2.0),)
    assert dict(spec.grid)["D_DVin_mm"] == (0.5 * base.D_DVin_mm, base.D_DVin_mm)
    assert dict(spec.grid)["C_HeR_ml_mmHg"] == (1.0, 10.0, 100.0)
    assert dict(spec.grid)["max_cycles"] == (10, 20)
    samples = sw.expand(spec)
    assert len(samples) == 2 * 3 * 2 * 2
    assert samples[0].case.D_DVout_mm == base.D_DVout_mm  # case6's narrow outlet is the base
    assert {s.case.uv_model for s in samples} == {"compartment", "cord"}
    assert all(s.case.nodes_per_mm == 2.0 for s in samples)


def test_a_base_scenario_file_relative_to_the_sweep_file(tmp_path):
    (tmp_path / "sc").mkdir()
    (tmp_path / "sc" / "narrow.yaml").write_text("name: narrow\nparameters: {D_DVin_mm: 1.2}\n")
    spec = spec_of(tmp_path, {"name": "g", "base": "sc/narrow.yaml", "grid": {"PA_IVC_mmHg": [2.0]}})
    assert spec.base.D_DVin_mm == 1.2
    with pytest.raises(InputError, match="no such file"):
        spec_of(tmp_path, {"name": "g", "base": "sc/missing.yaml", "grid": {"PA_IVC_mmHg": [2.0]}})


def test_a_sample_making_an_invalid_case_names_its_index_and_parameter(tmp_path):
    spec = spec_of(tmp_path, grid(PA_IVC_mmHg=[2.0, 3.0], D_DVin_mm=[1.6, -1.0]))
    with pytest.raises(InputError, match=r"sample 1 \(PA_IVC_mmHg=2, D_DVin_mm=-1\).*D_DVin_mm: -1 is out of range"):
        sw.expand(spec)
    spec = spec_of(tmp_path, grid(Q_HeL_ml_min=[100.0, 300.0]))
    with pytest.raises(InputError, match=r"sample 1 .*Q_HeL_ml_min = 300 must be below Q_UV_ml_min"):
        sw.expand(spec)
    spec = spec_of(tmp_path, mc({"D_DVin_mm": {"normal": {"mean": 0.2, "sd": 1.0}}}, samples=50))
    with pytest.raises(InputError, match=r"sample \d+ .*D_DVin_mm: -[\d.e-]+ is out of range"):
        sw.expand(spec)


# -- Monte Carlo -------------------------------------------------------------------------------------
P3 = {"c1_DV_Pa": {"normal": {"mean": 374.4, "sd": 50.0}},
      "D_DVin_mm": {"relative_sd": 0.05},
      "Rc_HeR_mmHg_s_ml": {"uniform": {"low": 0.1, "high": 0.3}}}


def test_monte_carlo_is_reproducible_and_prefix_stable(tmp_path):
    a = sw.draw(spec_of(tmp_path, mc(P3, samples=20, seed=7)))
    b = sw.draw(spec_of(tmp_path, mc(P3, samples=20, seed=7)))
    c = sw.draw(spec_of(tmp_path, mc(P3, samples=20, seed=8)))
    longer = sw.draw(spec_of(tmp_path, mc(P3, samples=40, seed=7)))
    fewer = sw.draw(spec_of(tmp_path, mc({"D_DVin_mm": P3["D_DVin_mm"]}, samples=20, seed=7)))
    for k in P3:
        assert np.array_equal(a[k], b[k])
        assert not np.allclose(a[k], c[k])
        assert np.array_equal(longer[k][:20], a[k])   # more samples keep the first ones
    assert np.array_equal(fewer["D_DVin_mm"], a["D_DVin_mm"])  # other parameters do not shift a stream
    samples = sw.expand(spec_of(tmp_path, mc(P3, samples=20, seed=7)))
    assert [s.parameters["c1_DV_Pa"] for s in samples] == pytest.approx(list(a["c1_DV_Pa"]), rel=0, abs=0)
    assert samples[4].case.c1_DV_Pa == a["c1_DV_Pa"][4] and samples[4].case.k1_DV_Pa == FetalCase().k1_DV_Pa


def test_distribution_moments(tmp_path):
    from scipy.stats import truncnorm

    n = 200_000
    base = FetalCase()
    spec = spec_of(tmp_path, mc({
        "c1_DV_Pa": {"normal": {"mean": 374.4, "sd": 50.0}},
        "D_DVin_mm": {"relative_sd": 0.05},
        "D_DVout_mm": {"relative_range": 0.05},
        "Rc_HeR_mmHg_s_ml": {"uniform": {"low": 0.1, "high": 0.3}},
        "C_HeR_ml_mmHg": {"lognormal": {"median": 3.0, "sigma": 0.2}},
        "Rc_IVC_mmHg_s_ml": {"normal": {"mean": 0.04, "sd": 0.02}, "low": 0.02, "high": 0.1},
    }, samples=n))
    v = sw.draw(spec)
    se = 4 / math.sqrt(n)  # ~4 standard errors in units of the sd
    assert v["c1_DV_Pa"].mean() == pytest.approx(374.4, abs=50 * se)
    assert v["c1_DV_Pa"].std() == pytest.approx(50.0, rel=2 * se)
    assert v["D_DVin_mm"].mean() == pytest.approx(base.D_DVin_mm, abs=0.05 * base.D_DVin_mm * se)
    assert v["D_DVin_mm"].std() / base.D_DVin_mm == pytest.approx(0.05, rel=2 * se)
    d = v["D_DVout_mm"]
    assert d.min() >= 0.95 * base.D_DVout_mm and d.max() <= 1.05 * base.D_DVout_mm
    assert d.std() == pytest.approx(0.1 * base.D_DVout_mm / math.sqrt(12), rel=2 * se)
    r = v["Rc_HeR_mmHg_s_ml"]
    assert r.min() >= 0.1 and r.max() <= 0.3 and r.mean() == pytest.approx(0.2, abs=0.2 / math.sqrt(12) * se)
    c = v["C_HeR_ml_mmHg"]
    assert np.median(c) == pytest.approx(3.0, rel=0.2 * 2 * se)
    assert np.log(c).std() == pytest.approx(0.2, rel=2 * se)
    t = v["Rc_IVC_mmHg_s_ml"]
    tn = truncnorm((0.02 - 0.04) / 0.02, (0.1 - 0.04) / 0.02, loc=0.04, scale=0.02)
    assert t.min() >= 0.02 and t.max() <= 0.1
    assert t.mean() == pytest.approx(tn.mean(), abs=tn.std() * se)
    assert t.std() == pytest.approx(tn.std(), rel=2 * se)


@pytest.mark.parametrize("mapping", ["table_8_2", "energy"])
def test_table_6_1_wall_spread(tmp_path, mapping):
    """a1, a2, a3 ~ normal(Table 6.1 mean, std) truncated to > 0, mapped per sample to c1, k1, k2."""
    from scipy.stats import truncnorm

    n = 100_000
    v = sw.draw(spec_of(tmp_path, mc(samples=n, wall_spread={"table": "table_6_1", "mapping": mapping})))
    assert set(v) == {"c1_IUV_Pa", "k1_IUV_Pa", "k2_IUV", "c1_DV_Pa", "k1_DV_Pa", "k2_DV"}
    se = 4 / math.sqrt(n)
    for vessel in ("IUV", "DV"):
        st = sw.wall_statistics(vessel)
        c1, k1, k2 = (v[f] for f in sw.wall_fields(vessel))
        assert (c1 > 0).all() and (k1 > 0).all() and (k2 > 0).all()
        for x, (m, s) in ((c1, st["a1"]), (k2, st["a3"])):
            tn = truncnorm(-m / s, np.inf, loc=m, scale=s)
            assert x.mean() == pytest.approx(tn.mean(), abs=tn.std() * se)
            assert x.std() == pytest.approx(tn.std(), rel=3 * se)
        m2, s2 = st["a2"]
        tn2 = truncnorm(-m2 / s2, np.inf, loc=m2, scale=s2)
        a2 = k1 if mapping == "table_8_2" else k1 / (2 * k2)   # recover a2 per sample
        assert a2.mean() == pytest.approx(tn2.mean(), abs=tn2.std() * se)
        assert abs(np.corrcoef(a2, k2)[0, 1]) < 0.02  # a2 and a3 drawn independently
    # the default mapping is the one of the string shortcut
    d = sw.draw(spec_of(tmp_path, mc(samples=50, wall_spread="table_6_1")))
    e = sw.draw(spec_of(tmp_path, mc(samples=50, wall_spread={"mapping": sw.DEFAULT_WALL_MAPPING})))
    assert all(np.array_equal(d[k], e[k]) for k in d)


def test_shipped_sweeps_parse_and_expand():
    names = sw.builtin_sweeps()
    assert {"ivc_pulsation", "wall_uncertainty"} <= set(names)
    ivc = sw.load_sweep(sw.builtin_sweep_path("ivc_pulsation"))
    assert ivc.kind == "grid" and dict(ivc.grid)["PA_IVC_mmHg"][0] == 1.5 and dict(ivc.grid)["PA_IVC_mmHg"][-1] == 4.5
    wall = sw.load_sweep(sw.builtin_sweep_path("wall_uncertainty"))
    samples = sw.expand(wall)
    assert wall.kind == "monte_carlo" and len(samples) == 32 and wall.wall is not None
    assert {"D_DVin_mm", "Rc_HeR_mmHg_s_ml", "k1_DV_Pa"} <= set(samples[0].parameters)
    d = np.array([s.case.D_DVin_mm for s in samples]) / FetalCase().D_DVin_mm
    assert d.min() >= 0.95 and d.max() <= 1.05
    with pytest.raises(InputError, match="did you mean 'ivc_pulsation'"):
        sw.builtin_sweep_path("ivc_pulsaton")


# -- runner logic without a cluster ------------------------------------------------------------------
def fake_record(s: sw.Sample, status="ok", **outputs) -> dict:
    return {"index": s.index, "key": s.key, "status": status, "parameters": s.parameters,
            "outputs": outputs, "features": {}, "error": None if status == "ok" else "ConvergenceError: x"}


def test_read_results_drops_a_cut_last_line_and_rejects_damage(tmp_path, capsys):
    p = tmp_path / "results.jsonl"
    p.write_text(json.dumps({"index": 0, "key": "a", "status": "ok"}) + "\n" + '{"index": 1, "ke')
    recs = sr.read_results(p)
    assert list(recs) == [0] and p.read_text().count("\n") == 1
    assert "incomplete" in capsys.readouterr().err
    p.write_text('garbage\n' + json.dumps({"index": 0, "key": "a", "status": "ok"}) + "\n")
    with pytest.raises(InputError, match="line 1: not a JSON record"):
        sr.read_results(p)
    p.write_text(json.dumps({"index": 0, "key": "a", "status": "maybe"}) + "\n")
    with pytest.raises(InputError, match="line 1: not a sweep record"):
        sr.read_results(p)


def test_resume_check_accepts_more_samples_and_refuses_changed_ones(tmp_path):
    old = sw.expand(spec_of(tmp_path, mc(P3, samples=4)))
    records = {s.index: fake_record(s) for s in old[:3]}
    more = spec_of(tmp_path, mc(P3, samples=10))
    sr.check_resume(records, sw.expand(more), more, tmp_path / "r.jsonl")  # prefix-stable: fine
    reseeded = spec_of(tmp_path, mc(P3, samples=4, seed=2))
    with pytest.raises(InputError, match=r"sample 0 was run with other inputs .*c1_DV_Pa: .* then, .* now"):
        sr.check_resume(records, sw.expand(reseeded), reseeded, tmp_path / "r.jsonl")
    fewer = spec_of(tmp_path, mc(P3, samples=2))
    with pytest.raises(InputError, match=r"sample 2 was run, but .* now defines samples 0..1"):
        sr.check_resume(records, sw.expand(fewer), fewer, tmp_path / "r.jsonl")
    other_base = spec_of(tmp_path, {**mc(P3, samples=4), "parameters": {"PA_IVC_mmHg": 2.0}})
    with pytest.raises(InputError, match="the base case or the fixed parameters differ"):
        sr.check_resume(records, sw.expand(other_base), other_base, tmp_path / "r.jsonl")


def test_statistics_and_summary_files_from_records(tmp_path):
    spec = spec_of(tmp_path, {**mc(P3, samples=5), "outputs": ["PIV_DVin", "S_cm_s"]})
    samples = sw.expand(spec)
    records = {s.index: fake_record(s, PIV_DVin=0.1 * (s.index + 1)) for s in samples[:4]}
    records[4] = fake_record(samples[4], status="failed")
    for r, s in zip(records.values(), [1.0, 2.0, 3.0, 4.0, None]):
        r["features"] = {"S_cm_s": s} if s is not None else {}
    summary = sr.write_summary(tmp_path, spec, records, 5)
    st = summary["statistics"]["PIV_DVin"]
    assert st["n"] == 4 and st["mean"] == pytest.approx(0.25) and st["std"] == pytest.approx(np.std([.1, .2, .3, .4], ddof=1))
    assert (st["min"], st["p50"], st["max"]) == pytest.approx((0.1, 0.25, 0.4))
    assert st["p5"] == pytest.approx(np.percentile([.1, .2, .3, .4], 5))
    assert summary["statistics"]["S_cm_s"]["mean"] == pytest.approx(2.5)
    assert summary["ok"] == 4 and summary["failed"] == 1 and summary["failed_samples"][0]["index"] == 4
    rows = list(csv.DictReader((tmp_path / "summary.csv").open()))
    assert [r["output"] for r in rows] == ["PIV_DVin", "S_cm_s"] and float(rows[0]["p95"]) == pytest.approx(st["p95"])
    assert json.loads((tmp_path / "summary.json").read_text())["statistics"]["PIV_DVin"]["n"] == 4


def test_cli_arguments_are_checked_before_any_run(tmp_path):
    parser = argparse.ArgumentParser()
    sr.register_sweep(parser.add_subparsers())
    p = write(tmp_path, grid(PA_IVC_mmHg=[2.0]))
    for argv, match in ((["--workers", "0"], "--workers 0"), (["--workers", "2", "--scheduler", "tcp://x:1"], "give one"),
                        (["--limit", "0"], "--limit 0")):
        args = parser.parse_args(["sweep", str(p), "--out", str(tmp_path / "o"), *argv])
        with pytest.raises(InputError, match=match):
            args.func(args)
    args = parser.parse_args(["sweep", "no_such_sweep", "--out", str(tmp_path / "o")])
    with pytest.raises(InputError, match="no such built-in sweep"):
        args.func(args)
    assert not (tmp_path / "o").exists()


# -- on a Dask cluster -------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0")
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_end_to_end_grid_through_the_command_handler(tmp_path, capsys):
    """The handler with its own LocalCluster (2 workers): 4 samples, 2 fail (too few cycles) and are recorded."""
    sweep = write(tmp_path, {"name": "tiny grid", "parameters": FAST,
                             "grid": {"PA_IVC_mmHg": [1.5, 3.0], "max_cycles": [2, 20]},
                             "outputs": ["Qsplit_DV_IUV", "PIV_DVin", "S_cm_s"]})
    out = tmp_path / "out"
    parser = argparse.ArgumentParser()
    sr.register_sweep(parser.add_subparsers())
    args = parser.parse_args(["sweep", str(sweep), "--out", str(out), "--workers", "2", "--no-progress"])
    assert args.func(args) == 0
    text = capsys.readouterr().out
    assert "4 samples (4 run now, 0 from an earlier run; 2 ok, 2 failed)" in text
    lines = [json.loads(x) for x in (out / "results.jsonl").read_text().splitlines()]
    assert sorted(r["index"] for r in lines) == [0, 1, 2, 3]
    by = {r["index"]: r for r in lines}
    for i in (0, 2):
        assert by[i]["status"] == "failed" and by[i]["error"].startswith("ConvergenceError: ")
        assert "no periodic state within 2 cycles" in by[i]["error"] and by[i]["outputs"] == {}
    for i in (1, 3):
        r = by[i]
        assert r["status"] == "ok" and r["error"] is None and r["parameters"]["max_cycles"] == 20
        assert set(sw.OUTPUT_NAMES) <= set(r["outputs"]) and set(sw.FEATURE_NAMES) <= set(r["features"])
        assert 0.3 < r["outputs"]["Qsplit_DV_IUV"] < 0.6 and r["outputs"]["periodic"] is True
    # a larger IVC pulsation raises the DV-inlet pulsatility (Sec. 8.3)
    assert by[3]["outputs"]["PIV_DVin"] > by[1]["outputs"]["PIV_DVin"]
    table = list(csv.DictReader((out / "results.csv").open()))
    assert [r["index"] for r in table] == ["0", "1", "2", "3"]
    assert [r["status"] for r in table] == ["failed", "ok", "failed", "ok"]
    assert float(table[1]["PA_IVC_mmHg"]) == 1.5 and float(table[3]["PIV_DVin"]) == pytest.approx(by[3]["outputs"]["PIV_DVin"])
    summary = json.loads((out / "summary.json").read_text())
    assert summary["kind"] == "grid" and summary["complete"] and summary["ok"] == 2 and summary["failed"] == 2
    assert [p["index"] for p in summary["points"]] == [0, 1, 2, 3]
    assert summary["points"][3]["PIV_DVin"] == pytest.approx(by[3]["outputs"]["PIV_DVin"])
    assert summary["statistics"]["PIV_DVin"]["n"] == 2
    srows = list(csv.DictReader((out / "summary.csv").open()))
    assert list(srows[0]) == ["index", "PA_IVC_mmHg", "max_cycles", "status", "Qsplit_DV_IUV", "PIV_DVin", "S_cm_s"]
    assert (out / "sweep.png").stat().st_size > 10_000
    assert json.loads((out / "sweep.json").read_text())["samples"] == 4
    # run again: nothing to do, the files stay
    assert args.func(args) == 0
    assert "(0 run now, 4 from an earlier run; 2 ok, 2 failed)" in capsys.readouterr().out
    assert len((out / "results.jsonl").read_text().splitlines()) == 4


class Stop(Exception):
    pass


def test_an_interrupted_monte_carlo_sweep_resumes_without_redoing(tmp_path, client):
    """Stopped after the first result (as by Ctrl-C), the second call runs only the two missing samples."""
    sweep = write(tmp_path, {"name": "tiny mc", "parameters": FAST, "monte_carlo": {
        "samples": 3, "seed": 3, "parameters": {"PA_IVC_mmHg": {"uniform": {"low": 1.5, "high": 4.5}}}}})
    out = tmp_path / "out"
    seen = []

    def interrupt(rec):
        seen.append(rec["index"])
        raise Stop  # as a Ctrl-C after the first result

    with pytest.raises(Stop):
        sr.run_sweep(sweep, out, client=client, on_record=interrupt)
    first = [json.loads(x) for x in (out / "results.jsonl").read_text().splitlines()]
    assert [r["index"] for r in first] == seen and len(first) == 1
    assert len(list(csv.DictReader((out / "results.csv").open()))) == 1
    assert not (out / "summary.json").exists()

    ran = []  # resume through an existing scheduler (the --scheduler path: a Client of its own)
    run = sr.run_sweep(sweep, out, scheduler=client.scheduler.address, on_record=lambda r: ran.append(r["index"]))
    assert run.reused == 1 and run.ran == 2 and sorted(ran) == sorted({0, 1, 2} - set(seen))
    lines = [json.loads(x) for x in (out / "results.jsonl").read_text().splitlines()]
    assert sorted(r["index"] for r in lines) == [0, 1, 2]
    assert lines[0] == first[0]  # the finished sample was kept, not redone
    table = list(csv.DictReader((out / "results.csv").open()))
    assert [r["index"] for r in table] == ["0", "1", "2"] and all(r["status"] == "ok" for r in table)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["kind"] == "monte_carlo" and summary["complete"] and summary["ok"] == 3
    q = [r["outputs"]["Qsplit_DV_IUV"] for r in lines]
    st = summary["statistics"]["Qsplit_DV_IUV"]
    assert st["n"] == 3 and st["mean"] == pytest.approx(np.mean(q)) and st["min"] == pytest.approx(min(q))
    assert st["p5"] <= st["p50"] <= st["p95"] and st["std"] == pytest.approx(np.std(q, ddof=1))

    # a changed sweep file is refused, before anything runs
    data = yaml.safe_load(sweep.read_text())
    data["monte_carlo"]["seed"] = 4
    sweep.write_text(yaml.safe_dump(data))
    with pytest.raises(InputError, match=r"sample 0 was run with other inputs .*PA_IVC_mmHg.*changed incompatibly"):
        sr.run_sweep(sweep, out, client=client)
    assert len((out / "results.jsonl").read_text().splitlines()) == 3


def test_limit_retry_failed_and_bugs_with_a_fake_model_in_process(tmp_path, monkeypatch):
    """Runner logic on an in-process (threads) cluster with run_case replaced: --limit, failures
    recorded, --retry-failed, and a non-model exception stops the sweep keeping what finished."""
    from types import SimpleNamespace

    from dask.distributed import Client, LocalCluster

    from venosus.errors import ConvergenceError, StabilityError
    from venosus.fetal import run as run_mod

    mode = {"fail": {1}, "bug": set()}

    def fake_run_case(case):
        if case.PA_IVC_mmHg in mode["bug"]:
            raise RuntimeError("a bug")
        if case.PA_IVC_mmHg in mode["fail"]:
            raise StabilityError(f"CFL > 1 at PA {case.PA_IVC_mmHg}")
        if case.PA_IVC_mmHg == 4.0:
            raise ConvergenceError("no periodic state")
        return SimpleNamespace(outputs={"PIV_DVin": 0.2 * case.PA_IVC_mmHg, "periodic": True,
                                        "PIV_DVout": float("nan")},
                               features={"S_cm_s": 50.0 + case.PA_IVC_mmHg})

    monkeypatch.setattr(run_mod, "run_case", fake_run_case)
    sweep = write(tmp_path, {"name": "fake", "grid": {"PA_IVC_mmHg": [0.5, 1.0, 2.0, 3.0, 4.0]},
                             "outputs": ["PIV_DVin", "PIV_DVout", "S_cm_s"]})
    out = tmp_path / "out"
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=":0") as cl, \
            Client(cl) as client:
        run = sr.run_sweep(sweep, out, client=client, limit=2)
        assert run.ran == 2 and sorted(run.records) == [0, 1]
        assert run.records[1]["status"] == "failed" and run.records[1]["error"] == "StabilityError: CFL > 1 at PA 1.0"
        assert run.records[0]["outputs"]["PIV_DVout"] is None  # NaN -> null
        s = json.loads((out / "summary.json").read_text())
        assert not s["complete"] and s["finished"] == 2 and s["samples"] == 5

        mode["bug"] = {3.0}
        with pytest.raises(RuntimeError, match="a bug"):
            sr.run_sweep(sweep, out, client=client)
        recs = sr.read_results(out / "results.jsonl")
        assert 3 not in recs and len(recs) >= 2

        mode["bug"] = set()
        run = sr.run_sweep(sweep, out, client=client)
        assert sorted(run.records) == [0, 1, 2, 3, 4] and run.failed == 2  # sample 1 is not retried
        assert run.records[4]["error"] == "ConvergenceError: no periodic state"

        mode["fail"] = set()
        run = sr.run_sweep(sweep, out, client=client, retry_failed=True)
        assert run.ran == 2 and run.records[1]["status"] == "ok" and run.records[4]["status"] == "failed"
    table = list(csv.DictReader((out / "results.csv").open()))
    assert [r["status"] for r in table] == ["ok", "ok", "ok", "ok", "failed"]
    assert table[1]["PIV_DVin"] == "0.2" and table[1]["error"] == ""
    s = json.loads((out / "summary.json").read_text())
    assert s["complete"] and s["ok"] == 4 and s["statistics"]["PIV_DVin"]["max"] == pytest.approx(0.6)
    assert s["statistics"]["PIV_DVout"]["n"] == 0 and s["statistics"]["PIV_DVout"]["mean"] is None
