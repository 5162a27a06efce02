"""Fuzzing the 1D network loader: whatever the file holds, ``load_network`` returns or raises InputError.

Three sources of input: random YAML-ish structures (with the reader's own key names mixed in so that
the fuzzer gets past the first checks), mutations of valid files (the bifurcation example and openBF's
ibif: keys dropped or renamed, values replaced by 0, negatives, nan, inf, huge numbers, strings, lists,
mappings), and random text (network file and signal table).
"""

from __future__ import annotations

import copy
import math
import os
import shutil
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.conftest import BENCHMARKS, REPO, require
from venosus.errors import InputError
from venosus.oned.config import load_network
from venosus.oned.network import Network, SolverOptions

BIFURCATION = REPO / "examples" / "oned" / "bifurcation.yaml"
IBIF = BENCHMARKS / "boileau2015" / "ibif" / "ibif.yaml"

FUZZ = settings(max_examples=int(os.environ.get("VENOSUS_FUZZ_EXAMPLES", "100")), deadline=None, suppress_health_check=[HealthCheck.too_slow])

#: key names the readers know, so that random mappings look like networks
KEYS = ["blood", "solver", "vessels", "junctions", "boundaries", "probes", "density", "viscosity", "profile",
        "power_law", "cfl", "dt", "t_end", "cycles", "period", "tolerance", "output_interval",
        "initial_pressure", "name", "length", "nodes", "area", "radius", "inlet", "outlet", "wall",
        "external_pressure", "laplace", "exponential", "table", "beta", "E", "h0", "nu", "b", "ps", "file",
        "inflow", "pressure", "reflection", "resistance", "windkessel", "R", "R1", "R2", "C", "p0",
        "constant", "gaussian", "fourier", "peak", "t0", "sigma", "mean", "cos", "sin", "v1.inlet",
        "v1.outlet", "v2.inlet", "v2.outlet", "network", "label", "sn", "tn", "L", "M", "R0", "Rp", "Rd",
        "Cc", "Rt", "Pout", "gamma_profile", "inlet_file", "rho", "mu", "Ccfl"]

numbers = st.one_of(
    st.sampled_from([0, 0.0, -0.0, -1, 1, 2, 3, -1e-4, 1e-4, 0.5, 1.5, 1e300, -1e300, 1e-300, 10 ** 30,
                     10 ** 400, -(10 ** 400), math.nan, math.inf, -math.inf]),
    st.integers(min_value=-10 ** 6, max_value=10 ** 7),
    st.floats(allow_nan=True, allow_infinity=True),
)
strings = st.one_of(
    st.sampled_from(["", "flat", "v1", "v2", "v1@0.5", "v1@1.5", "v9@0.5", "v1.inlet", "v2.outlet",
                     "x.outlte", "wk3", "wk2", "reflection", "1e-4", "nan", "inf", "-1", "q.dat", ".",
                     "/", "a\0b", "../x", "é", "v1@", "@0.5"]),
    st.text(max_size=12),
)
scalars = st.one_of(st.none(), st.booleans(), numbers, strings)
keys = st.one_of(st.sampled_from(KEYS), st.text(max_size=8))


def values(leaves=scalars):
    return st.recursive(leaves, lambda inner: st.one_of(
        st.lists(inner, max_size=4), st.dictionaries(keys, inner, max_size=5)), max_leaves=12)


def dump(data) -> str:
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True)


def assert_loads_or_input_error(path: Path) -> None:
    try:
        net, opts = load_network(path)
    except InputError as exc:
        text = str(exc)
        assert text and "\n" not in text, text  # one line: the CLI prints it as is
        return
    # anything accepted is a validated network with sane numbers
    assert isinstance(net, Network) and isinstance(opts, SolverOptions)
    assert net.vessels
    for v in net.vessels:
        assert v.length > 0 and math.isfinite(v.length)
        assert 3 <= v.nodes <= 10 ** 6
        assert 0 < v.area_inlet < math.inf and 0 < v.area_outlet < math.inf
    assert 0 < opts.cfl <= 1


@pytest.fixture(scope="module")
def workdir(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("fuzz")
    if IBIF.exists():  # the openBF mutations need its inlet table; the other fuzzers do not
        shutil.copy(IBIF.parent / "ibif_inlet.dat", d / "ibif_inlet.dat")
    (d / "q.dat").write_text("0 0\n0.5 1e-6\n1.0 0\n")
    return d


# -- random structures ------------------------------------------------------------------------------

@FUZZ
@given(data=values())
def test_random_structures(workdir, data):
    path = workdir / "random.yaml"
    path.write_text(dump(data))
    assert_loads_or_input_error(path)


@FUZZ
@given(data=st.fixed_dictionaries(
    {"vessels": st.lists(st.dictionaries(keys, values(), max_size=8), max_size=3)},
    optional={k: values() for k in ("blood", "solver", "junctions", "boundaries", "probes")}))
def test_random_native_shapes(workdir, data):
    path = workdir / "native.yaml"
    path.write_text(dump(data))
    assert_loads_or_input_error(path)


@FUZZ
@given(data=st.fixed_dictionaries(
    {"network": st.lists(st.dictionaries(keys, values(), max_size=10), max_size=3)},
    optional={k: values() for k in ("blood", "solver", "inlet_file", "project_name")}))
def test_random_openbf_shapes(workdir, data):
    path = workdir / "openbf.yaml"
    path.write_text(dump(data))
    assert_loads_or_input_error(path)


@FUZZ
@given(text=st.one_of(st.text(max_size=200),
                      st.text(alphabet="{}[]:,-&*!|>'\"#%@` \n\tab1.e", max_size=120)))
def test_random_text(workdir, text):
    path = workdir / "text.yaml"
    path.write_text(text)
    assert_loads_or_input_error(path)


@FUZZ
@given(raw=st.binary(max_size=64))
def test_random_bytes(workdir, raw):
    path = workdir / "bytes.yaml"
    path.write_bytes(raw)
    assert_loads_or_input_error(path)


# -- mutations of valid files -------------------------------------------------------------------------

def _paths(node, prefix=()):
    """Every (container path, key) in a nested structure."""
    out = []
    if isinstance(node, dict):
        for k, v in node.items():
            out.append(prefix + (k,))
            out += _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out.append(prefix + (i,))
            out += _paths(v, prefix + (i,))
    return out


def _get(node, path):
    for k in path:
        node = node[k]
    return node


def misspell(key):
    return st.one_of(
        st.just(str(key)[:-1]), st.just(str(key) + "s"), st.just(str(key).upper()),
        st.just(str(key).replace("_", " ")), st.just(str(key)[::-1]), st.text(min_size=1, max_size=6))


@st.composite
def mutated(draw, original: dict, rounds: int = 3):
    data = copy.deepcopy(original)
    for _ in range(draw(st.integers(1, rounds))):
        paths = _paths(data)
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent, key = _get(data, path[:-1]), path[-1]
        action = draw(st.sampled_from(["drop", "rename", "number", "scale", "value", "duplicate"]))
        if action == "drop":
            del parent[key]
        elif action == "rename" and isinstance(parent, dict):
            new = draw(misspell(key))
            parent[new] = parent.pop(key)
        elif action == "scale" and isinstance(parent[key], (int, float)) and not isinstance(parent[key], bool):
            factor = draw(st.sampled_from([0, -1, 1e-12, 1e12, 1e308, math.nan, math.inf]))
            try:
                parent[key] = parent[key] * factor
            except OverflowError:  # a huge int times a float: the harness, not the loader
                parent[key] = math.inf
        elif action == "number":
            parent[key] = draw(numbers)
        elif action == "duplicate" and isinstance(parent, list):
            parent.append(copy.deepcopy(parent[key]))
        else:
            parent[key] = draw(values())
    return data


BIF_DATA = yaml.safe_load(BIFURCATION.read_text())
IBIF_DATA = yaml.safe_load(IBIF.read_text()) if IBIF.exists() else {}  # absent: its tests skip


def test_originals_load(workdir):
    require(IBIF)
    for name, data in (("bif.yaml", BIF_DATA), ("ibif.yaml", IBIF_DATA)):
        path = workdir / name
        path.write_text(dump(data))
        net, _ = load_network(path)
        assert len(net.vessels) == 3


@FUZZ
@given(data=mutated(BIF_DATA))
def test_mutated_bifurcation(workdir, data):
    path = workdir / "bif_mut.yaml"
    path.write_text(dump(data))
    assert_loads_or_input_error(path)


@pytest.mark.skipif(not IBIF.exists(), reason=f"openBF benchmark {IBIF} not found (shared folder absent)")
@FUZZ
@given(data=mutated(IBIF_DATA))
def test_mutated_openbf(workdir, data):
    path = workdir / "ibif_mut.yaml"
    path.write_text(dump(data))
    assert_loads_or_input_error(path)


@FUZZ
@given(table=st.one_of(
    st.text(max_size=120),
    st.lists(st.tuples(numbers, numbers), max_size=6).map(
        lambda rows: "\n".join(f"{a!r} {b!r}" for a, b in rows))),
    period=st.one_of(st.none(), numbers))
def test_random_signal_table(workdir, table, period):
    (workdir / "fuzz_q.dat").write_text(table)
    data = copy.deepcopy(BIF_DATA)
    spec = {"table": "fuzz_q.dat"} if period is None else {"table": "fuzz_q.dat", "period": period}
    data["boundaries"]["v1.inlet"] = {"inflow": spec}
    path = workdir / "bif_table.yaml"
    path.write_text(dump(data))
    assert_loads_or_input_error(path)
