"""Every openBF model of the shared folder loads unchanged and runs.

A few milliseconds of each (ADAN56 included) run by default; one full cardiac cycle of each is
``slow``. The keys openBF ignores give a warning naming the file, the key and what openBF does
(``gamma profile`` in circle_of_willis and invitro_model), and ``strict=True`` refuses them;
``write_results`` changes the columns written; probes added to an openBF network read the
interpolated node values.
"""

from __future__ import annotations

import csv
import math
import shutil
import warnings

import numpy as np
import pytest
import yaml

from tests.conftest import BENCHMARKS, require
from venosus.errors import InputError
from venosus.io.results import CsvRowWriter
from venosus.oned.config import load_network, read_network_file
from venosus.oned.openbf import OpenBFWarning
from venosus.oned.simulation import Simulation
from venosus.units import MMHG

MODELS = sorted(BENCHMARKS.rglob("*.yaml")) if BENCHMARKS.is_dir() else []
COW = BENCHMARKS / "alastruey2007" / "circle_of_willis.yaml"
INVITRO = BENCHMARKS / "matthys2007" / "invitro_model.yaml"
IBIF = BENCHMARKS / "boileau2015" / "ibif" / "ibif.yaml"
CCA = BENCHMARKS / "boileau2015" / "cca" / "cca.yaml"
SHORT = 0.005  #: s simulated per model by default (ADAN56: about 0.1 s of wall time)

each_model = pytest.mark.parametrize(
    "path", MODELS or [pytest.param(None, marks=pytest.mark.skip(
        reason=f"no openBF models under {BENCHMARKS} (the shared folder is not in this checkout)"))],
    ids=[str(p.relative_to(BENCHMARKS)) for p in MODELS] or ["absent"])


def read(path, **kw):
    """The NetworkFile of ``path`` and the OpenBFWarning lines it gave (the same as ``.warnings``)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        f = read_network_file(path, **kw)
    lines = [str(w.message) for w in caught if issubclass(w.category, OpenBFWarning)]
    assert tuple(lines) == f.warnings
    return f, lines


def check_run(f, result, sim):
    """Finite probe histories, and the volume balance of the run (in - out = stored)."""
    for name, d in result.probes.items():
        for q in ("p", "q", "A"):
            assert np.all(np.isfinite(d[q])), (name, q)
        assert np.all(d["A"] > 0), name
    s = result.summary
    volume = sum(v.length * 0.5 * (v.area_inlet + v.area_outlet) for v in f.network.vessels)
    assert abs(s["net_volume_in_m3"] - s["stored_volume_change_m3"]) < 1e-9 * volume
    assert s["junction_residual_max"] <= 1e-10


@each_model
def test_model_loads_unchanged_and_runs(path):
    f, lines = read(path)
    raw = yaml.safe_load(path.read_text())
    assert f.format == "openbf"
    assert [v.name for v in f.network.vessels] == [s["label"] for s in raw["network"]]
    for line in lines:  # one line each: the file, the key path as written, what openBF does
        assert "\n" not in line and line.startswith(f"{path}: ") and "openBF" in line, line
    sim = Simulation(f.network, f.options)
    result = sim.run(t_end=SHORT)
    assert result.t[-1] == pytest.approx(SHORT)
    check_run(f, result, sim)


@pytest.mark.slow
@each_model
def test_model_runs_a_full_cycle(path):
    f, _ = read(path)
    sim = Simulation(f.network, f.options)
    result = sim.run(cycles=1)
    check_run(f, result, sim)
    assert result.summary["cycles"] == 1
    p = np.array([d["p"] for d in result.probes.values()])
    assert -5 * MMHG < p.min() and p.max() < 300 * MMHG


@pytest.mark.parametrize("path", [COW, INVITRO], ids=["circle_of_willis", "invitro_model"])
def test_gamma_profile_warning_names_the_key_and_openbfs_default(path):
    require(path)
    f, lines = read(path)
    gamma = [line for line in lines if "gamma profile" in line]
    n = len(f.network.vessels)
    assert gamma == [f"{path}: network[0].gamma profile: openBF ignores this key (did you mean 'gamma_profile'?) "
                     f"and uses its default gamma_profile = 2, as venosus does (and in {n - 1} more segments)"]
    assert all(v.gamma == 2 for v in f.network.vessels)
    with pytest.raises(InputError) as exc:
        load_network(path, strict=True)
    text = str(exc.value)
    assert text.startswith(f"{path}: network[0].gamma profile: openBF ignores this key") and "strict" in text
    assert "\n" not in text


def test_strict_accepts_the_models_without_ignored_keys():
    for name in ("cca", "uta", "ibif"):
        path = require(BENCHMARKS / "boileau2015" / name / f"{name}.yaml")
        f, lines = read(path, strict=True)
        assert lines == [] and f.warnings == ()


def _run_to_csv(f, path, t_end=SHORT):
    """What ``venosus oned run`` writes as probes.csv (the column selection of the file), and the run."""
    sim = Simulation(f.network, f.options)
    names = list(sim.sample())
    writer = f.columns.writer(CsvRowWriter(path, f.columns.header(names)), names)
    result = sim.run(t_end=t_end, writer=writer)
    writer.close()
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float), result, sim


def test_write_results_changes_what_is_written(tmp_path):
    f, _ = read(require(INVITRO))  # write_results: ["P", "Q"]
    header, data, result, _ = _run_to_csv(f, tmp_path / "invitro.csv")
    names = [p.name for p in f.network.probes]
    assert header == ["t"] + [f"{n}.{q}" for n in names for q in ("p", "q")]
    assert np.allclose(data[:, 1], result.probes[names[0]]["p"], rtol=1e-8, atol=0)
    assert np.allclose(data[:, 2], result.probes[names[0]]["q"], rtol=1e-8, atol=1e-20)

    f, _ = read(require(CCA))  # write_results: ["P", "Q", "A", "u"]
    header, data, result, _ = _run_to_csv(f, tmp_path / "cca.csv")
    assert header == ["t"] + [f"common_carotid_artery.{q}" for q in ("p", "q", "A", "u")]
    d = result.probes["common_carotid_artery"]
    assert np.allclose(data[:, 4], d["q"] / d["A"], rtol=1e-8, atol=1e-15)  # u = q / A at the probe
    assert np.allclose(data[:, 3], d["A"], rtol=1e-8, atol=0)

    require(IBIF)  # the same network with another write_results: another file
    shutil.copy(IBIF.parent / "ibif_inlet.dat", tmp_path / "ibif_inlet.dat")
    raw = yaml.safe_load(IBIF.read_text())
    for wanted, columns in ((["A"], ("A",)), (None, ("p", "q", "A"))):
        if wanted is None:
            raw.pop("write_results")  # absent: venosus' default columns
        else:
            raw["write_results"] = wanted
        (tmp_path / "ibif.yaml").write_text(yaml.safe_dump(raw))
        f, _ = read(tmp_path / "ibif.yaml")
        header, data, _, _ = _run_to_csv(f, tmp_path / "ibif.csv")
        assert header == ["t"] + [f"{n}.{q}" for n in ("parent", "d1", "d2") for q in columns]
        assert data.shape[1] == len(header)


def test_probes_added_to_an_openbf_network_read_the_interpolated_nodes(tmp_path):
    require(IBIF)
    shutil.copy(IBIF.parent / "ibif_inlet.dat", tmp_path / "ibif_inlet.dat")
    raw = yaml.safe_load(IBIF.read_text())
    raw["probes"] = {"d1_a": "d1@0.3", "parent_in": "parent@0"}
    (tmp_path / "ibif.yaml").write_text(yaml.safe_dump(raw))
    f, _ = read(tmp_path / "ibif.yaml", probes=["d2_b=d2@0.77", "d1_end=d1@1"])
    assert [p.name for p in f.network.probes] == ["parent", "d1", "d2", "d1_a", "parent_in", "d2_b", "d1_end"]
    header, data, result, sim = _run_to_csv(f, tmp_path / "probes.csv", t_end=0.02)
    assert "d2_b.u" in header and "d1_end.p" in header
    state = {v.name: sim.vessel_state(v.name) for v in f.network.vessels}
    sample = sim.sample()
    for probe in f.network.probes:
        s = state[probe.vessel]
        z = probe.fraction * f.network.vessels[[v.name for v in f.network.vessels].index(probe.vessel)].length
        for k, q in enumerate(("p", "q", "A")):
            assert sample[probe.name][k] == pytest.approx(float(np.interp(z, s["z"], s[q])), rel=1e-12, abs=1e-18)
    assert sample["d1_end"][0] == state["d1"]["p"][-1]
    assert sample["parent_in"][1] == state["parent"]["q"][0]
    # the probe columns written are the probe histories
    j = header.index("d1_a.p")
    assert np.allclose(data[:, j], result.probes["d1_a"]["p"], rtol=1e-8, atol=0)
    assert math.isfinite(data[-1, header.index("d2_b.u")])
