"""``venosus wall``: data that cannot be fitted, nonsense flags and output places (issue 9)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from venosus.cli import main


def _data(tmp_path, ri_mm, name="d.csv"):
    p = np.linspace(0, 12, len(ri_mm))
    path = tmp_path / name
    path.write_text("p_mmHg,ri_mm\n" + "".join(f"{a:g},{b:g}\n" for a, b in zip(p, ri_mm)))
    return path


def _fit(tmp_path, data, *extra):
    return main(["wall", "fit", str(data), "--model", "iso-exp", "--ri-over-h", "7", "--out",
                 str(tmp_path / "params.json"), *extra])


@pytest.mark.parametrize("ri", [[2.0] * 13, list(np.linspace(2.1, 2.0, 13))], ids=["constant", "falling"])
def test_data_that_do_not_rise_are_refused_before_fitting(tmp_path, capsys, ri):
    rc = _fit(tmp_path, _data(tmp_path, ri))
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "do not rise with pressure" in err
    assert not (tmp_path / "params.json").exists()


def test_a_fit_that_does_not_describe_the_data_fails_with_converged_false(tmp_path, capsys):
    # a radius that jumps up at once and then stays: the exponential law cannot follow a step;
    # by hand, the best smooth curve misses half the pressure range near the jump
    ri = [2.0] + [2.6] * 12
    rc = _fit(tmp_path, _data(tmp_path, ri))
    err = capsys.readouterr().err
    assert rc == 3 and "does not describe the data" in err and '"converged": false' in err
    saved = json.loads((tmp_path / "params.json").read_text())
    assert saved["converged"] is False
    assert saved["rms_pressure_Pa"] > 0.2 * 12 * 133.322387415  # above the accepted 20 % of the range


def test_a_good_fit_passes_the_same_check(tmp_path, capsys):
    from venosus.fitting.synthetic import table61_case

    row = {"vessel": "IUV", "sample": "1", "Ri_mm": "2.14", "a1_Pa": "2423.3", "a2_Pa": "460.8", "a3": "5.90"}
    _, _, d = table61_case(row)
    path = tmp_path / "good.csv"
    path.write_text("p_Pa,ri_m\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(d.p, d.ri)))
    assert _fit(tmp_path, path) == 0
    saved = json.loads((tmp_path / "params.json").read_text())
    assert saved["converged"] is True


@pytest.mark.parametrize("flags, named", [
    (["--lambda-z", "-1"], "--lambda-z"), (["--lambda-z", "0"], "--lambda-z"),
    (["--radius-noise", "nan"], "--radius-noise"), (["--a1-min", "nan"], "--a1-min"),
    (["--seed", "-1"], "--seed"), (["--bootstrap", "1000000000"], "--bootstrap"),
])
def test_nonsense_fit_flags_are_one_line_errors(tmp_path, capsys, flags, named):
    rc = _fit(tmp_path, _data(tmp_path, list(np.linspace(2.0, 2.6, 13))), *flags)
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and named in err and "Traceback" not in err
    assert not (tmp_path / "params.json").exists()


@pytest.mark.parametrize("pressures", ["", "0:1e15:1", "0:inf:1", "nan", "1,,x", "0:100"])
def test_pressures_are_checked(tmp_path, capsys, pressures):
    rc = main(["wall", "inflate", "--model", "neo-hooke", "--param", "c1=1000", "--Ri", "2e-3", "--thickness", "3e-4",
               "--pressures", pressures, "--out", str(tmp_path / "c.csv")])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "--pressures" in err


def test_fit_out_in_an_unwritable_place_is_refused_first(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    data = _data(tmp_path, list(np.linspace(2.0, 2.6, 13)))
    rc = main(["wall", "fit", str(data), "--model", "iso-exp", "--ri-over-h", "7", "--out", str(blocker / "p.json")])
    err = capsys.readouterr().err
    assert rc == 2 and "--out" in err and "cannot" in err
