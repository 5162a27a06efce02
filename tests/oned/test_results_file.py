"""results.h5: every vessel's p, q, A along its length at the field times (venosus.oned.results_file).

The file holds what was computed: a node's value equals a probe placed on that node, bit for bit, at
every field time (a subset of the probe output times); sampling the fields does not change the run;
the layout and its units are as documented; a run that fails keeps the times it computed and says so.
"""

from __future__ import annotations

import csv
import json
import re

import h5py
import numpy as np
import pytest
import yaml

import venosus
from tests.oned.helpers import PULSE, V1, V23, build, vessel
from venosus.cli import main
from venosus.errors import InputError
from venosus.oned import fields
from venosus.oned.results_file import FORMAT, ResultsWriter, read


def network(nodes: int = 21) -> dict:
    """zeta -> alpha (names out of alphabetical order), probes on nodes: inlet, middle, outlet."""
    return {
        "vessels": [vessel("zeta", length=0.1, nodes=nodes, **V1), vessel("alpha", length=0.1, nodes=nodes, **V23)],
        "junctions": [["zeta.outlet", "alpha.inlet"]],
        "boundaries": {"zeta.inlet": {"inflow": PULSE}, "alpha.outlet": {"reflection": 0.3}},
        "probes": {"in": "zeta@0", "mid": "zeta@0.5", "out": "alpha@1"},
    }


def run_with_fields(tmp_path, t_end=0.2, interval=0.01, nodes=21, **solver):
    sim = build(network(nodes), **solver)
    with ResultsWriter(tmp_path / "r.h5", sim.net, interval, 1e-3) as w:
        res = sim.run(t_end=t_end, fields=w, field_interval=interval)
    return sim, res, read(tmp_path / "r.h5")


@pytest.mark.parametrize("nodes, interval", [(21, 0.01), (21, 1e-3), (21, 0.037), (201, 0.01), (201, 1e-3)])
def test_a_node_equals_the_probe_on_it_bit_for_bit(tmp_path, nodes, interval):
    # 21 nodes: steps of 3.7 ms, longer than the 1 ms output interval; 201 nodes: 0.37 ms
    _, res, f = run_with_fields(tmp_path, interval=interval, nodes=nodes)
    k = np.searchsorted(res.t, f.t)
    assert np.array_equal(res.t[k], f.t)          # the field times are probe output times
    assert len(f.t) == len(range(0, 200, round(interval / 1e-3))) + 1 and res.summary["field_times_missed"] == 0
    zeta, alpha = f.vessel("zeta"), f.vessel("alpha")
    for probe, arr, node in (("in", zeta, 0), ("mid", zeta, nodes // 2), ("out", alpha, nodes - 1)):
        for key in ("p", "q", "A"):
            assert np.array_equal(getattr(arr, key)[:, node], res.probes[probe][key][k]), (probe, key)
    assert np.ptp(zeta.p[:, nodes // 2]) > 1.0    # the pulse went by: not a trivial comparison
    assert np.array_equal(zeta.at(0.5)[1], res.probes["mid"]["p"][k])


def test_a_field_time_a_step_jumps_over_is_nan_and_counted(tmp_path, monkeypatch):
    """No lead: a field time is passed by a plain call unless the previous one ended within a step of it."""
    monkeypatch.setattr(fields, "LEAD", 0.0)
    _, res, f = run_with_fields(tmp_path, t_end=0.05)
    p = f.vessel("zeta").p
    lost = np.isnan(p).all(axis=1)
    assert len(f.t) == 6 and res.summary["field_times_missed"] == lost.sum() >= 3 and not lost[0]
    assert not np.isnan(p[~lost]).any()
    k = np.searchsorted(res.t, f.t[~lost])
    assert np.array_equal(p[~lost, 10], res.probes["mid"]["p"][k])  # those sampled are still exact
    assert np.all(np.isfinite(res.probes["mid"]["p"])) and res.summary["probe_rows_missed"] == 0  # whole


def test_a_probe_row_a_step_jumps_over_is_nan_and_the_run_goes_on(tmp_path, monkeypatch):
    """The window of output times of the extended call is cut to nothing beyond the field time (the
    headroom is for steps 16 times the mean): the rows the last step passes stay NaN, the run ends."""
    monkeypatch.setattr(fields, "HEADROOM", -1e9)  # no output time after t_f in the window
    _, res, f = run_with_fields(tmp_path, t_end=0.05)
    lost = res.summary["probe_rows_missed"]
    assert lost > 0 and np.isnan(res.probes["mid"]["p"]).sum() == lost and res.t[-1] == pytest.approx(0.05)
    assert res.summary["field_times_missed"] == 0 and np.all(np.isfinite(f.vessel("zeta").p))


def test_sampling_the_fields_does_not_change_the_run(tmp_path):
    plain = build(network())
    r0 = plain.run(t_end=0.2)
    sim, r1, _ = run_with_fields(tmp_path, interval=1e-3)  # a field row at every output time
    assert sim.t == plain.t and sim.status.steps == plain.status.steps
    assert np.array_equal(sim.A, plain.A) and np.array_equal(sim.q, plain.q)
    for name in r0.probes:
        for key in ("p", "q", "A"):
            assert np.array_equal(r0.probes[name][key], r1.probes[name][key])


def test_field_times_every_interval_and_the_last(tmp_path):
    _, res, f = run_with_fields(tmp_path, t_end=0.0455, interval=0.01)
    # 46 output rows of 0.989 ms; every 10th and the last
    assert len(res.t) == 47 and np.array_equal(f.t, res.t[[0, 10, 20, 30, 40, 46]])
    assert res.summary["field_times"] == 6
    assert res.summary["field_interval_s"] == pytest.approx(10 * 0.0455 / 46)
    # rounded to a multiple of the output interval
    assert fields.field_indices(100, 1e-3, 0.0034).tolist()[:3] == [0, 3, 6]
    for n in (99, 100, 101, 102):
        assert fields.field_count(n, 1e-3, 0.0034) == len(fields.field_indices(n, 1e-3, 0.0034))


def test_periodic_run_fields_at_the_same_phase_every_cycle(tmp_path):
    doc = network()
    doc["boundaries"]["zeta.inlet"] = {"inflow": {"fourier": {"period": 0.05, "mean": 1e-7, "sin": [5e-8]}}}
    sim = build(doc)
    with ResultsWriter(tmp_path / "r.h5", sim.net, 0.01, 1e-3, period=0.05) as w:
        res = sim.run(cycles=3, fields=w, field_interval=0.01)
    f = read(tmp_path / "r.h5")
    assert len(f.t) == 16 and f.t[-1] == res.t[-1] == pytest.approx(0.15)
    assert np.allclose(f.t % 0.05 / 0.01, np.round(f.t % 0.05 / 0.01), atol=1e-9)
    assert f.attrs["period_s"] == 0.05


def test_layout_and_units(tmp_path):
    sim, _, f = run_with_fields(tmp_path)
    with h5py.File(tmp_path / "r.h5", "r") as h:
        a = h.attrs
        assert a["format"] == FORMAT and a["format_version"] == 1 and a["venosus_version"] == venosus.__version__
        assert a["network"] == str(sim.net.source) and a["status"] == "ok" and a["error"] == ""
        assert a["field_interval_s"] == 0.01 and a["output_interval_s"] == 1e-3
        assert h["t"].attrs["units"] == "s" and h["t"].shape == (21,)
        assert list(h["vessels"]) == ["zeta", "alpha"]  # the network's order, not alphabetical
        for i, v in enumerate(sim.net.vessels):
            g = h["vessels"][v.name]
            assert g.attrs["index"] == i and g.attrs["nodes"] == v.nodes and g.attrs["length_m"] == v.length
            assert g["z"].attrs["units"] == "m" and np.array_equal(g["z"][()], v.z())
            for key, unit in (("p", "Pa"), ("q", "m^3/s"), ("A", "m^2")):
                assert g[key].shape == (21, v.nodes) and g[key].attrs["units"] == unit
                assert g[key].attrs["long_name"]
    assert f.vessels == ("zeta", "alpha") and f.status == "ok"
    # SI values: areas near the reference area, the pulse's flow (peak 3.9e-7 m^3/s)
    assert np.allclose(f.vessel("zeta").A, 78.5e-6, rtol=0.05)
    assert 1e-7 < np.max(f.vessel("zeta").q) < 1e-6


def test_the_file_beside_probes_csv_holds_the_same_numbers(tmp_path, capsys):
    path = tmp_path / "net.yaml"
    doc = network()
    doc["solver"] = {"t_end": 0.1}
    path.write_text(yaml.safe_dump(doc))
    assert main(["oned", "run", str(path), "--out", str(tmp_path / "o"), "--no-progress"]) == 0
    assert "11 field times in results.h5" in capsys.readouterr().out
    with (tmp_path / "o" / "probes.csv").open() as fh:
        rows = list(csv.reader(fh))
    col = rows[0].index("mid.p")
    f = read(tmp_path / "o" / "results.h5")
    by_t = {r[0]: r[col] for r in rows[1:]}
    p = f.vessel("zeta").p[:, 10]
    assert [by_t[f"{t:.9g}"] for t in f.t] == [f"{x:.9g}" for x in p]  # the same digits at every common time
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["field_times"] == 11 and s["field_interval_s"] == pytest.approx(0.01)


def test_a_failed_run_keeps_its_fields_and_says_so(tmp_path, capsys):
    doc = network()
    doc["solver"] = {"t_end": 0.3}
    doc["boundaries"]["zeta.inlet"] = {"inflow": {"gaussian": {"peak": 5e-3, "t0": 0.1, "sigma": 0.02}}}
    path = tmp_path / "net.yaml"
    path.write_text(yaml.safe_dump(doc))
    out = tmp_path / "o"
    rc = main(["oned", "run", str(path), "--out", str(out), "--no-progress", "--field-interval", "0.005"])
    err = capsys.readouterr().err
    assert rc == 3 and err.count("\n") == 1
    t_fail = float(re.search(r"at t = ([0-9.e+-]+) s", err).group(1))
    f = read(out / "results.h5")
    claimed = re.search(r"results\.h5 holds every vessel's p, q, A at (\d+) field times t = 0 \.\.\. ([0-9.e+-]+) s",
                        err)
    assert claimed and int(claimed.group(1)) == len(f.t) and float(claimed.group(2)) == float(f"{f.t[-1]:.6g}")
    assert len(f.t) >= 3 and f.t[-1] <= t_fail < f.t[-1] + 0.005 * (1 + 1e-9)  # every field time before it
    assert f.status == "failed" and "t = " in f.error
    zeta = f.vessel("zeta")
    assert np.all(np.isfinite(zeta.p)) and zeta.p.shape == (len(f.t), 21)
    s = json.loads((out / "summary.json").read_text())
    assert s["results_h5_times"] == len(f.t) and s["results_h5_last_t"] == f.t[-1]


def test_too_much_field_data_is_refused_before_any_file(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(fields, "MAX_FIELD_BYTES", 1e4)  # 10 kB: 42 nodes x 24 B is 1 kB per field time
    path = tmp_path / "net.yaml"
    doc = network()
    doc["solver"] = {"t_end": 0.2}
    path.write_text(yaml.safe_dump(doc))
    rc = main(["oned", "run", str(path), "--out", str(tmp_path / "o"), "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "--field-interval" in err and "21 states of 42 nodes" in err
    assert not (tmp_path / "o" / "results.h5").exists() and not (tmp_path / "o" / "probes.csv").exists()
    assert main(["oned", "run", str(path), "--out", str(tmp_path / "o"), "--no-progress",
                 "--field-interval", "0.05"]) == 0  # 5 field times fit


@pytest.mark.parametrize("value", ["0", "-0.01", "nan", "inf", "1e-5"])
def test_bad_field_interval_is_one_line(tmp_path, capsys, value):
    path = tmp_path / "net.yaml"
    path.write_text(yaml.safe_dump({**network(), "solver": {"t_end": 0.01}}))
    rc = main(["oned", "run", str(path), "--out", str(tmp_path / "o"), "--no-progress", "--field-interval", value])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "--field-interval" in err


def test_reader_refuses_what_is_not_a_results_file(tmp_path):
    (tmp_path / "x.h5").write_text("not hdf5")
    with h5py.File(tmp_path / "other.h5", "w") as h:
        h.attrs["format"] = "something else"
    for path, words in ((tmp_path / "missing.h5", "no such file"), (tmp_path / "x.h5", "not a readable HDF5"),
                        (tmp_path / "other.h5", "not a venosus 1D results file"), (tmp_path, "is not a file")):
        with pytest.raises(InputError, match=words) as e:
            read(path)
        assert "\n" not in str(e.value)
    _, _, f = run_with_fields(tmp_path, t_end=0.02)
    with pytest.raises(InputError, match=r"no vessel 'zetta' \(did you mean 'zeta'\?\)"):
        f.vessel("zetta")


def test_results_are_frozen(tmp_path):
    _, _, f = run_with_fields(tmp_path, t_end=0.02)
    with pytest.raises(AttributeError):
        f.status = "ok"  # type: ignore[misc]
    v = f.vessel("alpha")
    assert v.p.shape == v.q.shape == v.A.shape == (len(f.t), len(v.z))
