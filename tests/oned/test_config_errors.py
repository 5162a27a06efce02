"""Bad 1D network files give one clear error line (exit status 2), never a traceback.

Every case writes a small network to ``tmp_path`` (a valid two-vessel base, changed in one place),
runs ``venosus oned check`` on it and :func:`load_network` directly, and checks that the message names
the file, the key (or row) and the bad value, and for a misspelt key the nearest valid one.
"""

from __future__ import annotations

import copy
import shutil
import warnings
from pathlib import Path

import pytest
import yaml

from tests.conftest import BENCHMARKS, require
from venosus.cli import main
from venosus.errors import InputError
from venosus.oned.config import load_network

OPENBF = BENCHMARKS
COW = OPENBF / "alastruey2007" / "circle_of_willis.yaml"
IBIF = OPENBF / "boileau2015" / "ibif" / "ibif.yaml"


def base() -> dict:
    """A valid two-vessel network (v1 -> v2), one probe."""
    law = {"laplace": {"beta": 3.0e5}}
    return {
        "blood": {"density": 1000.0},
        "solver": {"t_end": 0.05},
        "vessels": [
            {"name": "v1", "length": 0.02, "nodes": 11, "area": 1.0e-4, "wall": copy.deepcopy(law)},
            {"name": "v2", "length": 0.02, "nodes": 11, "area": 1.0e-4, "wall": copy.deepcopy(law)},
        ],
        "junctions": [["v1.outlet", "v2.inlet"]],
        "boundaries": {"v1.inlet": {"inflow": 1.0e-6}, "v2.outlet": {"reflection": 0.0}},
        "probes": {"P1": "v1@0.5"},
    }


def check_error(path: Path, capsys, *fragments: str, strict: bool = False) -> str:
    """``oned check`` fails with one line naming the file and all ``fragments``; so does load_network."""
    rc = main(["oned", "check", str(path), *(["--strict"] if strict else [])])
    captured = capsys.readouterr()
    err = captured.err
    assert rc == 2, f"exit status {rc}, stderr {err!r}, stdout {captured.out!r}"
    assert "Traceback" not in err
    assert err.count("\n") == 1 and err.startswith("venosus oned: error: "), err
    assert str(path) in err, err
    for f in fragments:
        assert f in err, f"{f!r} not in {err!r}"
    with pytest.raises(InputError) as exc, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        load_network(path, strict=strict)
    assert str(exc.value) in err
    return err


def write(tmp_path: Path, data, name: str = "net.yaml") -> Path:
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data, sort_keys=False))
    return path


def test_base_is_valid(tmp_path, capsys):
    path = write(tmp_path, base())
    assert main(["oned", "check", str(path)]) == 0
    assert "ok: 2 vessels, 22 nodes" in capsys.readouterr().out


# -- cases on the base network: (id, change(d) -> None, fragments of the message) --------------------

def _set(*keys, value):
    """A change that sets d[k1][k2]... = value."""
    def change(d):
        node = d
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value
    return change


def _drop(*keys):
    def change(d):
        node = d
        for k in keys[:-1]:
            node = node[k]
        del node[keys[-1]]
    return change


def _rename(*keys, to):
    def change(d):
        node = d
        for k in keys[:-1]:
            node = node[k]
        node[to] = node.pop(keys[-1])
    return change


def _radius(value):
    """A change that gives vessel 0 a radius instead of its area."""
    def change(d):
        del d["vessels"][0]["area"]
        d["vessels"][0]["radius"] = value
    return change


V0, V1 = ("vessels", 0), ("vessels", 1)
LAW0 = (*V0, "wall", "laplace")

CASES = [
    # unknown or misspelt keys: the key is named and the nearest valid key suggested
    ("top-misspelt", _rename("vessels", to="vesels"), ["vesels", "did you mean 'vessels'?"]),
    ("top-unknown", _set("comment", value="x"), ["unknown key 'comment'"]),
    ("top-boundaries-misspelt", _rename("boundaries", to="boundary"), ["'boundary'", "'boundaries'"]),
    ("blood-misspelt", _rename("blood", "density", to="densty"),
     ["blood.densty", "unknown key 'densty'", "did you mean 'density'?"]),
    ("blood-viscosity-misspelt", _set("blood", "viscosty", value=0.0), ["viscosty", "'viscosity'"]),
    ("solver-misspelt", _rename("solver", "t_end", to="t_ned"), ["solver.t_ned", "did you mean 't_end'?"]),
    ("solver-cfl-misspelt", _set("solver", "CFL", value=0.5), ["solver.CFL", "'cfl'"]),
    ("vessel-misspelt", _rename(*V0, "length", to="lenght"),
     ["vessels[0].lenght", "unknown key 'lenght'", "did you mean 'length'?"]),
    ("vessel-nodes-misspelt", _rename(*V1, "nodes", to="node"), ["vessels[1].node", "'nodes'"]),
    ("wall-kind-misspelt", _rename(*V1, "wall", "laplace", to="laplase"),
     ["vessels[1].wall", "laplase", "did you mean 'laplace'?"]),
    ("laplace-misspelt", _rename(*LAW0, "beta", to="bta"),
     ["vessels[0].wall.laplace.bta", "did you mean 'beta'?"]),
    ("boundary-kind-misspelt", _set("boundaries", "v2.outlet", value={"refletion": 0.0}),
     ["boundaries.v2.outlet", "refletion", "did you mean 'reflection'?"]),
    ("boundary-windkessel-misspelt", _set("boundaries", "v2.outlet",
                                          value={"windkesel": {"R1": 1e7, "R2": 1e8, "C": 1e-9}}),
     ["boundaries.v2.outlet", "windkesel", "did you mean 'windkessel'?"]),
    ("boundary-inflow-misspelt", _set("boundaries", "v1.inlet", value={"inflw": 1e-6}),
     ["boundaries.v1.inlet", "inflw", "did you mean 'inflow'?"]),
    ("inflow-reflection-misspelt", _set("boundaries", "v1.inlet", value={"inflow": 1e-6, "refelction": 0.5}),
     ["boundaries.v1.inlet.refelction", "did you mean 'reflection'?"]),
    ("windkessel-key-misspelt", _set("boundaries", "v2.outlet",
                                     value={"windkessel": {"R1": 1e7, "R2": 1e8, "CC": 1e-9}}),
     ["boundaries.v2.outlet.windkessel.CC", "'C'"]),
    ("gaussian-misspelt", _set("boundaries", "v1.inlet",
                               value={"inflow": {"gaussian": {"peak": 1e-6, "t0": 0.01, "sgma": 0.002}}}),
     ["inflow.gaussian.sgma", "did you mean 'sigma'?"]),
    ("signal-kind-misspelt", _set("boundaries", "v1.inlet", value={"inflow": {"gausian": {"peak": 1}}}),
     ["boundaries.v1.inlet.inflow", "gausian", "did you mean 'gaussian'?"]),
    ("end-side-misspelt", _set("junctions", 0, 0, value="v1.outlte"),
     ["junctions[0][0]", "'outlte'", "did you mean 'outlet'?"]),
    ("boundary-side-misspelt", _rename("boundaries", "v2.outlet", to="v2.out"), ["boundaries.v2.out", "'out'"]),
    ("beta-and-E", _set(*LAW0, "E", value=1e6), ["vessels[0].wall.laplace.E", "beta", "not both"]),
    # missing fields
    ("no-vessels", _drop("vessels"), ["vessels: missing (required)"]),
    ("vessel-no-length", _drop(*V0, "length"), ["vessels[0].length: missing (required)"]),
    ("vessel-no-nodes", _drop(*V1, "nodes"), ["vessels[1].nodes: missing (required)"]),
    ("vessel-no-area", _drop(*V0, "area"), ["vessels[0].area: missing (required)"]),
    ("vessel-no-wall", _drop(*V0, "wall"), ["vessels[0].wall: missing (required)"]),
    ("vessel-no-name", _drop(*V1, "name"), ["vessels[1].name: missing (required)"]),
    ("wall-empty", _set(*V0, "wall", value={}), ["vessels[0].wall", "expected exactly one of laplace"]),
    ("laplace-no-h0", _set(*V0, "wall", "laplace", value={"E": 1e6}), ["vessels[0].wall.laplace.h0: missing"]),
    ("windkessel-no-C", _set("boundaries", "v2.outlet", value={"windkessel": {"R1": 1e7, "R2": 1e8}}),
     ["boundaries.v2.outlet.windkessel.C: missing"]),
    ("resistance-no-R", _set("boundaries", "v2.outlet", value={"resistance": {}}),
     ["boundaries.v2.outlet.resistance.R: missing"]),
    ("taper-no-outlet", _set(*V0, "area", value={"inlet": 1e-4}), ["vessels[0].area.outlet: missing"]),
    ("empty-vessel-list", _set("vessels", value=[]), ["vessels", "no vessels"]),
    # non-positive lengths, areas, stiffness (and other ranges)
    ("length-zero", _set(*V0, "length", value=0.0), ["vessels[0].length", "0 [m]", "expected > 0"]),
    ("length-negative", _set(*V1, "length", value=-0.1), ["vessels[1].length", "-0.1", "expected > 0"]),
    ("area-zero", _set(*V0, "area", value=0), ["vessels[0].area", "0 [m^2]", "expected > 0"]),
    ("area-negative", _set(*V1, "area", value=-1e-4), ["vessels[1].area", "-0.0001", "expected > 0"]),
    ("radius-negative", _radius(-0.005), ["vessels[0].radius", "-0.005", "expected > 0"]),
    ("area-and-radius", _set(*V0, "radius", value=0.005), ["vessels[0].radius", "area or radius, not both"]),
    ("taper-outlet-zero", _set(*V0, "area", value={"inlet": 1e-4, "outlet": 0.0}),
     ["vessels[0].area.outlet", "0", "expected > 0"]),
    ("beta-zero", _set(*LAW0, "beta", value=0.0), ["vessels[0].wall.laplace.beta", "0 [Pa/m]", "> 0"]),
    ("beta-negative", _set(*LAW0, "beta", value=-3e5), ["vessels[0].wall.laplace.beta", "-300000", "> 0"]),
    ("E-negative", _set(*V1, "wall", "laplace", value={"E": -1e6, "h0": 1e-3}),
     ["vessels[1].wall.laplace.E", "-1e+06", "> 0"]),
    ("h0-zero", _set(*V1, "wall", "laplace", value={"E": 1e6, "h0": 0}), ["vessels[1].wall.laplace.h0", "> 0"]),
    ("nu-too-large", _set(*V1, "wall", "laplace", value={"E": 1e6, "h0": 1e-3, "nu": 0.7}),
     ["vessels[1].wall.laplace.nu", "0.7", "<= 0.5"]),
    ("exponential-b-zero", _set(*V1, "wall", value={"exponential": {"b": 0}}),
     ["vessels[1].wall.exponential.b", "> 0"]),
    ("nodes-too-few", _set(*V0, "nodes", value=2), ["vessels[0].nodes", "2 is too small", ">= 3"]),
    ("nodes-absurd", _set(*V0, "nodes", value=10 ** 11), ["vessels[0].nodes", "100000000000", "too large"]),
    ("density-zero", _set("blood", "density", value=0), ["blood.density", "> 0"]),
    ("viscosity-negative", _set("blood", "viscosity", value=-1e-3), ["blood.viscosity", "-0.001", ">= 0"]),
    ("flat-profile-viscous", _set("blood", "viscosity", value=4e-3), ["blood.profile", "viscosity 0"]),
    ("windkessel-R2-zero", _set("boundaries", "v2.outlet", value={"windkessel": {"R1": 1e7, "R2": 0, "C": 1e-9}}),
     ["windkessel.R2", "> 0"]),
    ("windkessel-C-negative", _set("boundaries", "v2.outlet",
                                   value={"windkessel": {"R1": 1e7, "R2": 1e8, "C": -1e-9}}),
     ["windkessel.C", "-1e-09", "> 0"]),
    ("gaussian-sigma-zero", _set("boundaries", "v1.inlet",
                                 value={"inflow": {"gaussian": {"peak": 1e-6, "t0": 0.01, "sigma": 0}}}),
     ["inflow.gaussian.sigma", "> 0"]),
    ("cfl-too-large", _set("solver", "cfl", value=1.5), ["solver.cfl", "1.5", "<= 1"]),
    ("cfl-zero", _set("solver", "cfl", value=0.0), ["solver.cfl", "0", "> 0"]),
    ("dt-negative", _set("solver", "dt", value=-1e-4), ["solver.dt", "-0.0001", "> 0"]),
    ("t_end-zero", _set("solver", "t_end", value=0), ["solver.t_end", "> 0"]),
    ("cycles-zero", _set("solver", "cycles", value=0), ["solver.cycles", "0 is too small"]),
    ("output-interval-too-coarse", _set("solver", "output_interval", value=0.01),
     ["solver.output_interval", "0.01", "<= 0.001"]),
    ("reflection-too-large", _set("boundaries", "v2.outlet", "reflection", value=2.0),
     ["boundaries.v2.outlet.reflection", "2", "<= 1"]),
    ("reflection-too-small", _set("boundaries", "v2.outlet", "reflection", value=-1.5),
     ["boundaries.v2.outlet.reflection", "-1.5", ">= -1"]),
    ("inflow-reflection-range", _set("boundaries", "v1.inlet", "reflection", value=3),
     ["boundaries.v1.inlet.reflection", "3", "<= 1"]),
    # wrong types
    ("length-string", _set(*V0, "length", value="long"), ["vessels[0].length", "expected a number", "'long'"]),
    ("length-bool", _set(*V0, "length", value=True), ["vessels[0].length", "expected a number", "True"]),
    ("length-nan", _set(*V0, "length", value=float("nan")), ["vessels[0].length", "finite", "nan"]),
    ("area-inf", _set(*V1, "area", value=float("inf")), ["vessels[1].area", "finite", "inf"]),
    ("length-huge-int", _set(*V0, "length", value=10 ** 400), ["vessels[0].length", "finite", "401 digits"]),
    ("radius-overflow", _radius(1e200), ["vessels[0].radius", "1e+200", "finite"]),
    ("nodes-float", _set(*V0, "nodes", value=10.5), ["vessels[0].nodes", "expected an integer", "10.5"]),
    ("nodes-string", _set(*V0, "nodes", value="many"), ["vessels[0].nodes", "expected an integer", "'many'"]),
    ("name-number", _set(*V0, "name", value=7), ["vessels[0].name", "expected a string", "7"]),
    ("name-bad-chars", _set(*V0, "name", value="v 1"), ["vessels[0].name", "'v 1'", "letters, digits"]),
    ("name-twice", _set(*V1, "name", value="v1"), ["vessels", "'v1' is used twice"]),
    ("vessels-mapping", _set("vessels", value={"v1": {}}), ["vessels", "expected a list", "dict"]),
    ("vessel-not-mapping", _set("vessels", 0, value="v1"), ["vessels[0]", "expected a mapping", "'v1'"]),
    ("wall-list", _set(*V0, "wall", value=["laplace"]), ["vessels[0].wall", "expected a mapping", "list"]),
    ("blood-list", _set("blood", value=[1000]), ["blood", "expected a mapping", "list"]),
    ("junction-not-list", _set("junctions", 0, value="v1.outlet"), ["junctions[0]", "expected a list"]),
    ("junction-end-number", _set("junctions", 0, 1, value=3), ["junctions[0][1]", "NAME.inlet", "3"]),
    ("boundary-number", _set("boundaries", "v2.outlet", value=0.0),
     ["boundaries.v2.outlet", "expected a mapping", "float 0.0"]),
    ("inflow-list", _set("boundaries", "v1.inlet", "inflow", value=[1, 2]),
     ["boundaries.v1.inlet.inflow", "expected a number or a mapping", "[1, 2]"]),
    ("inflow-word", _set("boundaries", "v1.inlet", "inflow", value="lots"),
     ["boundaries.v1.inlet.inflow", "'lots'"]),
    ("fourier-cos-word", _set("boundaries", "v1.inlet", "inflow",
                              value={"fourier": {"period": 1.0, "mean": 1e-6, "cos": [1e-7, "x"]}}),
     ["inflow.fourier.cos[1]", "expected a number", "'x'"]),
    ("profile-word", _set("blood", "profile", value="parabolic"), ["blood.profile", "'parabolic'", "flat"]),
    ("cfl-word", _set("solver", "cfl", value="fast"), ["solver.cfl", "'fast'"]),
    # probes
    ("probe-syntax", _set("probes", "P1", value="v1-0.5"), ["probes.P1", "VESSEL@FRACTION", "'v1-0.5'"]),
    ("probe-number", _set("probes", "P1", value=0.5), ["probes.P1", "VESSEL@FRACTION", "0.5"]),
    ("probe-fraction-bad", _set("probes", "P1", value="v1@0.5.5"), ["probes.P1", "'0.5.5'"]),
    ("probe-fraction-range", _set("probes", "P1", value="v1@1.5"), ["probes.P1", "1.5", "out of range"]),
    ("probe-missing-vessel", _set("probes", "P1", value="v9@0.5"), ["probes.P1", "no vessel named 'v9'"]),
    ("probe-misspelt-vessel", _set("probes", "P1", value="vv2@0.5"),
     ["probes.P1", "no vessel named 'vv2'", "did you mean 'v2'?"]),
    ("probe-name-comma", lambda d: d["probes"].update({"P,2": "v1@0.1"}), ["probes.P,2", "letters, digits"]),
    # graph rules
    ("junction-missing-vessel", _set("junctions", 0, 1, value="v3.inlet"),
     ["junctions[0]", "no vessel named 'v3'"]),
    ("junction-one-end", _set("junctions", 0, value=["v1.outlet"]), ["junctions[0]", "at least two"]),
    ("boundary-missing-vessel", _rename("boundaries", "v2.outlet", to="v5.outlet"),
     ["boundaries.v5.outlet", "no vessel named 'v5'"]),
    ("end-used-twice", _set("boundaries", "v2.inlet", value={"reflection": 0.0}),
     ["boundaries.v2.inlet", "v2.inlet is already used by junctions[0]"]),
    ("end-in-two-junctions", lambda d: d["junctions"].append(["v1.outlet", "v2.outlet"]),
     ["junctions[1]", "v1.outlet is already used by junctions[0]"]),
    ("end-unconnected", _drop("boundaries", "v2.outlet"), ["v2.outlet is not connected"]),
    ("all-unconnected", lambda d: d.pop("junctions") and d.pop("boundaries"), ["v1.inlet is not connected"]),
]


@pytest.mark.parametrize("change, fragments", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_network(tmp_path, capsys, change, fragments):
    d = base()
    change(d)
    check_error(write(tmp_path, d), capsys, *fragments)


def test_case_ids_unique():
    ids = [c[0] for c in CASES]
    assert len(ids) == len(set(ids))


# -- cases on the file's text ---------------------------------------------------------------------

BASE_TEXT = yaml.safe_dump(base(), sort_keys=False)

TEXT_CASES = [
    ("bad-syntax", "vessels: [v1, v2\nblood: {}\n", ["not valid YAML", "line"]),
    ("bad-indent", "blood:\n  density: 1000\n density: 2\n", ["not valid YAML", "line 3"]),
    ("tab-indent", "blood:\n\tdensity: 1000\n", ["not valid YAML"]),
    ("top-list", "- 1\n- 2\n", ["expected a mapping of keys", "list [1, 2]"]),
    ("top-scalar", "hello\n", ["expected a mapping of keys", "'hello'"]),
    ("empty-file", "", ["vessels: missing (required)"]),
    ("non-string-key", BASE_TEXT + "1: 2\n", ["key 1 is not a string"]),
    ("duplicate-top-key", BASE_TEXT + "probes: {P2: v2@0.5}\n", ["key 'probes' is given twice", "line"]),
    ("duplicate-boundary", BASE_TEXT.replace("  v2.outlet:", "  v2.outlet:\n    reflection: 1.0\n  v2.outlet:"),
     ["key 'v2.outlet' is given twice"]),
    ("deep-nesting", "vessels: " + "[" * 3000 + "]" * 3000 + "\n", ["not valid YAML"]),
    ("timestamp-length", BASE_TEXT.replace("length: 0.02", "length: 2001-01-01", 1),
     ["vessels[0].length", "expected a number", "date"]),
]


@pytest.mark.parametrize("text, fragments", [c[1:] for c in TEXT_CASES], ids=[c[0] for c in TEXT_CASES])
def test_bad_text(tmp_path, capsys, text, fragments):
    check_error(write(tmp_path, text), capsys, *fragments)


def test_yaml_merge_keys_are_not_duplicates(tmp_path, capsys):
    text = BASE_TEXT.replace("vessels:", "x-law: &law {laplace: {beta: 3.0e5}}\nvessels:")
    d = yaml.safe_load(text)
    assert d["x-law"]  # the anchor is there; the file has one unknown key only
    text = BASE_TEXT + "solver2: &s {t_end: 0.1}\n"
    check_error(write(tmp_path, text), capsys, "solver2: unknown key 'solver2'")
    merged = BASE_TEXT.replace("solver:\n  t_end: 0.05", "solver:\n  <<: {t_end: 0.05, cfl: 0.5}\n  t_end: 0.04")
    path = write(tmp_path, merged, "merged.yaml")
    _, opts = load_network(path)
    assert opts.t_end == 0.04 and opts.cfl == 0.5


def test_missing_and_binary_network_file(tmp_path, capsys):
    check_error(tmp_path / "nothere.yaml", capsys, "cannot read the network file", "No such file")
    binary = tmp_path / "net.bin"
    binary.write_bytes(b"\xff\xfe\x00\x81" * 8)
    check_error(binary, capsys, "not a text file")
    check_error(tmp_path, capsys, "cannot read the network file")  # a directory


def test_numbers_as_strings_are_read(tmp_path):
    """PyYAML reads 1e-4 (no dot) as a string; the reader takes it as the number it means."""
    text = BASE_TEXT.replace("area: 0.0001", "area: 1e-4").replace("nodes: 11", "nodes: 1e1")
    text = text.replace("inflow: 1.0e-06", "inflow: 1e-6")
    assert "1e-6" in text and "1e1" in text
    net, _ = load_network(write(tmp_path, text))
    assert net.vessels[0].area_inlet == 1e-4 and net.vessels[0].nodes == 10
    assert net.boundaries[0][1].signal(0.0) == pytest.approx(1e-6)


# -- signal and wall tables ---------------------------------------------------------------------------

def _with_table(tmp_path, table_text: str | bytes | None, spec=None, name="q.dat"):
    if table_text is not None:
        f = tmp_path / name
        f.write_bytes(table_text) if isinstance(table_text, bytes) else f.write_text(table_text)
    d = base()
    d["boundaries"]["v1.inlet"] = {"inflow": spec or {"table": name}}
    return write(tmp_path, d)


TABLE_CASES = [
    ("missing-file", None, None, ["boundaries.v1.inlet.inflow.table", "q.dat", "No such file"]),
    ("not-increasing", "t, q\n0 0\n0.5 1e-6\n0.5 0\n1.0 0\n", None,
     ["inflow.table", "q.dat", "line 4", "time must increase", "t=0.5 follows t=0.5"]),
    ("decreasing", "0 0\n0.5 1e-6\n0.2 0\n", None, ["q.dat", "line 3", "t=0.2 follows t=0.5"]),
    ("one-row", "0 1e-6\n", None, ["q.dat", "at least two rows, found 1"]),
    ("empty", "", None, ["q.dat", "found 0"]),
    ("one-column", "0 0\n0.5\n", None, ["q.dat", "line 2", "two columns"]),
    ("text-row", "0 0\n0.5 lots\n", None, ["q.dat", "line 2", "two numbers", "'0.5 lots'"]),
    ("nan-row", "0 0\n0.5 nan\n1 0\n", None, ["q.dat", "line 2", "non-finite"]),
    ("binary", b"\x00\xff\xfe\x81" * 10, None, ["q.dat", "not a text file"]),
    ("period-too-short", "0 0\n0.5 1e-6\n1.0 0\n", {"table": "q.dat", "period": 0.5},
     ["inflow.table", "period 0.5 s is shorter", "span 1"]),
    ("period-zero", "0 0\n1 0\n", {"table": "q.dat", "period": 0}, ["inflow.period", "> 0"]),
    ("table-name-number", "0 0\n1 0\n", {"table": 5}, ["inflow.table", "expected a string"]),
    ("directory", None, {"table": "."}, ["inflow.table", "cannot read signal file"]),
    ("nul-in-name", None, {"table": "a\0b"}, ["inflow.table", "embedded null byte"]),
]


@pytest.mark.parametrize("table, spec, fragments", [c[1:] for c in TABLE_CASES], ids=[c[0] for c in TABLE_CASES])
def test_bad_signal_table(tmp_path, capsys, table, spec, fragments):
    check_error(_with_table(tmp_path, table, spec), capsys, *fragments)


def test_signal_table_reads(tmp_path):
    """A header line, commas, a period given or not: the table is read and wraps with its period."""
    path = _with_table(tmp_path, "# flow\nt,q\n0,0\n0.5,2e-6\n1.0,0\n")
    net, _ = load_network(path)
    sig = dict((str(e), b) for e, b in net.boundaries)["v1.inlet"].signal
    assert sig.period == 1.0
    assert sig(0.25) == pytest.approx(1e-6) and sig(1.25) == pytest.approx(1e-6)
    path = _with_table(tmp_path, "0 0\n0.5 2e-6\n", {"table": "q.dat", "period": 1.0})
    net, _ = load_network(path)
    sig = dict((str(e), b) for e, b in net.boundaries)["v1.inlet"].signal
    assert sig.period == 1.0 and sig(0.75) == pytest.approx(1e-6)


def test_bad_wall_table(tmp_path, capsys):
    d = base()
    d["vessels"][1]["wall"] = {"table": {"file": "law.csv"}}
    path = write(tmp_path, d)
    check_error(path, capsys, "vessels[1].wall.table.file", "law.csv", "No such file")
    (tmp_path / "law.csv").write_text("A,p\n1e-4 -100\n0.9e-4 0\n2e-4 100\n")
    check_error(path, capsys, "law.csv", "line 3", "area must increase", "area=9e-05 follows area=0.0001")
    (tmp_path / "law.csv").write_text("1e-4 100\n2e-4 200\n3e-4 300\n")
    check_error(path, capsys, "vessels[1].wall.table.file", "zero transmural pressure")
    (tmp_path / "law.csv").write_text("1e-4 -100\n2e-4 0\n3e-4 300\n")
    net, _ = load_network(path)
    law = net.vessels[1].wall
    assert law.areas == (1e-4, 2e-4, 3e-4) and law.pressure(2e-4, 2e-4) == pytest.approx(0.0, abs=1e-9)


# -- openBF files -------------------------------------------------------------------------------------

def test_openbf_circle_of_willis_misspelt_key(capsys):
    """openBF ignores 'gamma profile' (users issue): --strict refuses it, naming it and openBF's default."""
    check_error(require(COW), capsys, "network[0].gamma profile", "openBF ignores this key",
                "did you mean 'gamma_profile'?", strict=True)
    assert main(["oned", "check", str(COW)]) == 0  # without --strict: warnings, and it loads
    err = capsys.readouterr().err
    assert "warning:" in err and "gamma profile" in err and "gamma_profile = 2" in err


def test_openbf_circle_of_willis_missing_inlet_file(tmp_path, capsys):
    text = require(COW).read_text()
    path = write(tmp_path, text, "cow.yaml")  # the copy has no inlet .dat beside it
    assert main(["oned", "check", str(path)]) == 2
    lines = capsys.readouterr().err.splitlines()
    assert all(ln.startswith("venosus oned: warning: ") for ln in lines[:-1])  # the keys openBF ignores
    assert lines[-1].startswith("venosus oned: error: ") and "inlet_file (default from project_name)" in lines[-1]
    assert "circle_of_willis_inlet.dat" in lines[-1] and "No such file" in lines[-1]


def _ibif(tmp_path, change) -> Path:
    require(IBIF)
    shutil.copy(IBIF.parent / "ibif_inlet.dat", tmp_path / "ibif_inlet.dat")
    d = yaml.safe_load(IBIF.read_text())
    change(d)
    return write(tmp_path, d, "ibif.yaml")


OPENBF_CASES = [
    ("no-inlet-file", lambda d: (d.pop("inlet_file"), d.pop("project_name", None)),
     ["inlet_file: missing (required, or project_name"]),
    ("inlet-file-absent", lambda d: d.update(inlet_file="gone.dat"), ["inlet_file", "gone.dat", "No such file"]),
    ("solver-misspelt", lambda d: d["solver"].update(Cfl=d["solver"].pop("Ccfl")),
     ["solver.Cfl", "did you mean 'Ccfl'?", "openBF ignores"], True),
    ("blood-misspelt", lambda d: d["blood"].update(muu=d["blood"].pop("mu")), ["blood.muu", "did you mean 'mu'?", "openBF ignores"], True),
    ("segment-misspelt", lambda d: d["network"][0].update(lenght=1), ["network[0].lenght", "openBF ignores"], True),
    ("segment-no-E", lambda d: d["network"][1].pop("E"), ["network[1].E: missing (required)"]),
    ("segment-no-radius", lambda d: d["network"][1].pop("R0"), ["network[1].Rp: missing"]),
    ("radius-negative", lambda d: d["network"][0].update(R0=-0.01), ["network[0].R0", "-0.01", "> 0"]),
    ("length-zero", lambda d: d["network"][0].update(L=0), ["network[0].L", "> 0"]),
    ("R0-and-Rp", lambda d: d["network"][0].update(Rp=0.007), ["network[0].R0", "openBF ignores R0 when Rp is given"], True),
    ("Rt-out-of-range", lambda d: d["network"][1].update(outlet="reflection", Rt=1.5),
     ["network[1].Rt", "1.5", "<= 1"]),
    ("outlet-kind", lambda d: d["network"][1].update(outlet="wk4"), ["network[1].outlet", "openBF ignores this key"], True),
    ("blood-no-rho", lambda d: d["blood"].pop("rho"), ["blood.rho: missing"]),
    ("no-outlet-model", lambda d: [d["network"][1].pop(k) for k in ("R1", "R2", "Cc", "inlet_impedance_matching")],
     ["node 3", "'d1'", "no outlet model"]),
    ("two-inlets", lambda d: d["network"][2].update(sn=7), ["network", "nodes 1, 7", "one inlet"]),
    ("matching-on-reflection", lambda d: d["network"][1].update(outlet="reflection", Rt=0.5),
     ["network[1].Rt", "openBF ignores Rt on a Windkessel outlet"], True),
    ("M-too-small", lambda d: d["network"][0].update(M=2), ["network[0].M", ">= 3"]),
    ("label-twice", lambda d: d["network"][2].update(label="d1"), ["'d1' is used twice"]),
]


@pytest.mark.parametrize("change, fragments, strict", [(c[1], c[2], c[3] if len(c) > 3 else False) for c in OPENBF_CASES],
                         ids=[c[0] for c in OPENBF_CASES])
def test_bad_openbf(tmp_path, capsys, change, fragments, strict):
    """Errors, and (strict) the keys openBF ignores: without --strict those are warnings."""
    check_error(_ibif(tmp_path, change), capsys, *fragments, strict=strict)
