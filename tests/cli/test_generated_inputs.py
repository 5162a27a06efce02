"""Generated nonsense for every command family: a one-line error, exit status 2, in bounded time.

Issue 9: each parameter has a physical range checked where it is parsed, sizes are bounded before
any work starts, and no input gives a traceback, a hang or exit 0. Hypothesis draws the flag and the
value; every draw must be refused at once. (The network-file loader has its own generated-input
test, ``tests/oned/test_fuzz_loader.py``.)
"""

from __future__ import annotations

import contextlib
import io
import math
import re
import tempfile
import time
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.conftest import REPO
from venosus.cli import main

NETWORK = REPO / "examples" / "oned" / "bifurcation.yaml"
LIMIT_S = 30.0  # "bounded time": every refusal comes before any computation
SETTINGS = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])

#: values that are nonsense for any positive physical quantity
BAD_NUMBERS = st.sampled_from(["nan", "inf", "-inf", "-1", "-1e300", "1e300", "1e9", "abc", "", "0x", "1e999"])


def check_refused(argv: list[str]) -> str:
    err = io.StringIO()
    t0 = time.perf_counter()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            rc = main(argv)
        except SystemExit as exc:  # argparse
            rc = exc.code
    text = err.getvalue()
    assert time.perf_counter() - t0 < LIMIT_S, argv
    assert rc == 2, (argv, rc, text)
    assert text.count("\n") == 1 and "Traceback" not in text and "np.float64(" not in text, (argv, text)
    return text


@SETTINGS
@given(flag=st.sampled_from(["--t-end", "--cycles"]), value=BAD_NUMBERS)
def test_oned_run(flag, value):
    with tempfile.TemporaryDirectory() as tmp:
        check_refused(["oned", "run", str(NETWORK), "--out", tmp, flag, value, "--no-progress"])


@SETTINGS
@given(flag=st.sampled_from(["--Ri", "--thickness", "--lambda-z", "--pressures", "--n-elements"]), value=BAD_NUMBERS)
def test_wall_inflate(flag, value):
    if flag == "--pressures" and value == "-1":
        return  # -1 Pa is a valid (slightly negative) transmural pressure
    argv = {"--Ri": "2e-3", "--thickness": "3e-4", "--lambda-z": "1.0", "--pressures": "0:1000:100"}
    argv[flag] = value
    with tempfile.TemporaryDirectory() as tmp:
        check_refused(["wall", "inflate", "--model", "neo-hooke", "--param", "c1=1000",
                 *[x for kv in argv.items() for x in kv], "--out", f"{tmp}/c.csv"])


@SETTINGS
@given(flag=st.sampled_from(["--lambda-z", "--radius-noise", "--a1-min", "--ri-over-h", "--seed", "--bootstrap"]),
       value=BAD_NUMBERS)
def test_wall_fit(flag, value):
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "d.csv"
        data.write_text("p_mmHg,ri_mm\n" + "".join(f"{p},{2 + 0.05 * p}\n" for p in range(13)))
        check_refused(["wall", "fit", str(data), "--model", "iso-exp", "--ri-over-h", "7", flag, value,
                 "--out", f"{tmp}/p.json"])
        assert not (Path(tmp) / "p.json").exists()


def _fetal_fields():
    from venosus.fetal.case import FIELD_RANGES

    return sorted(FIELD_RANGES)


@SETTINGS
@given(field=st.sampled_from(_fetal_fields()), value=st.sampled_from([math.nan, math.inf, -1e300, 1e300, -1.0, 1e9]))
def test_fetal_scenario_values(field, value):
    from venosus.fetal.case import FIELD_RANGES

    lo, hi, _ = FIELD_RANGES[field]
    if lo <= value <= hi:  # -1 or 1e9 may be a valid value of some field: not nonsense there
        return
    with tempfile.TemporaryDirectory() as tmp:
        scen = Path(tmp) / "s.yaml"
        scen.write_text(yaml.safe_dump({"parameters": {field: value}}))
        text = check_refused(["fetal", "run", str(scen), "--out", f"{tmp}/out", "--no-progress"])
        assert field in text


@SETTINGS
@given(address=st.text(min_size=0, max_size=30))
def test_fetal_sweep_scheduler(address):
    # a well-formed tcp address would try to connect: only malformed ones are nonsense here
    if re.fullmatch(r"((tcp|tls)://)?[^:/]+:\d{1,5}", address) or address.startswith("-"):
        return
    with tempfile.TemporaryDirectory() as tmp:
        check_refused(["fetal", "sweep", "ivc_pulsation", "--out", tmp, "--scheduler", address, "--no-progress"])


@SETTINGS
@given(flag=st.sampled_from(["--vmax-cm-s", "--diameter-mm", "--h", "--h-sd", "--diameter-sd-mm", "--period-s",
                             "--monte-carlo", "--seed"]), value=BAD_NUMBERS)
def test_doppler_flow(flag, value):
    argv = {"--vmax-cm-s": "60", "--diameter-mm": "1.6", "--h": "0.7"}
    argv[flag] = value
    check_refused(["doppler", "flow", *[x for kv in argv.items() for x in kv]])


@SETTINGS
@given(name=st.sampled_from(["D_IUV", "D_DVin", "L_DV", "alpha0_DV", "notch_radius", "sample_volume", "beta0", "R0"]),
       value=st.sampled_from(["nan", "inf", "-2", "1e300", "abc", ""]))
def test_dv_geometry(name, value):
    pytest.importorskip("mpi4py")
    if name.startswith("alpha") and value == "-2":
        return  # -2 deg is a valid angle
    with tempfile.TemporaryDirectory() as tmp:
        text = check_refused(["dv", "mesh", "--case", "2", "--grid", "1", "--set", f"{name}={value}", "--out", tmp])
        assert "--set" in text


@SETTINGS
@given(flag=st.sampled_from(["--cycles", "--ramp", "--wave-speed", "--a-wave-extra-mmhg", "--fields-every"]),
       value=BAD_NUMBERS)
def test_dv_cfd(flag, value):
    pytest.importorskip("mpi4py")
    with tempfile.TemporaryDirectory() as tmp:
        check_refused(["dv", "cfd", "--case", "1", "--grid", "1", flag, value, "--out", tmp])
