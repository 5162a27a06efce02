"""The ``venosus wall`` command line through venosus.cli.main."""

import csv
import json

import numpy as np
import pytest

from venosus.cli import main
from venosus.cli.wall import parse_pressures
from venosus.errors import InputError

ISO = ["--model", "iso-exp", "--param", "a1=2423.3", "--param", "a2=460.8", "--param", "a3=5.90"]


def _read(path):
    with open(path) as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


def test_parse_pressures():
    assert np.allclose(parse_pressures("0:2000:100"), np.arange(0, 2001, 100))
    assert np.allclose(parse_pressures("0,50,75"), [0, 50, 75])
    with pytest.raises(InputError, match="step"):
        parse_pressures("0:100:-1")
    with pytest.raises(InputError, match="start:stop:step"):
        parse_pressures("0:x:1")


def test_inflate_fit_inflate_round_trip(tmp_path):
    curve = tmp_path / "curve.csv"
    assert main(["wall", "inflate", *ISO, "--Ri", "2.14e-3", "--thickness", "0.3057e-3", "--lambda-z", "1.0",
                 "--pressures", "0:2000:100", "--out", str(curve)]) == 0
    head, data = _read(curve)
    assert head == ["p_Pa", "ri_m", "ro_m", "Fz_N"] and data.shape == (21, 4)
    assert data[0, 1] == pytest.approx(2.14e-3) and np.all(np.diff(data[:, 1]) > 0)
    params = tmp_path / "params.json"
    plot = tmp_path / "fit.png"
    assert main(["wall", "fit", str(curve), "--model", "iso-exp", "--thickness", "0.3057e-3", "--out", str(params),
                 "--plot", str(plot), "--bootstrap", "20"]) == 0
    js = json.loads(params.read_text())
    assert js["model"] == "iso-exp" and js["converged"] is True
    assert js["params"]["a1"] == pytest.approx(2423.3, rel=1e-3)
    assert js["params"]["a3"] == pytest.approx(5.90, rel=1e-3)
    assert js["geometry"]["Ri"] == pytest.approx(2.14e-3) and js["lambda_z"] == 1.0
    assert js["rms_pressure_Pa"] < 0.01 and "a1" in js["uncertainty"]["params"]
    assert plot.stat().st_size > 1000
    again = tmp_path / "again.csv"
    assert main(["wall", "inflate", "--params-file", str(params), "--pressures", "0:2000:100",
                 "--out", str(again)]) == 0
    assert np.allclose(_read(again)[1][:, 1], data[:, 1], rtol=1e-5)


def test_fiber_incompressible_and_penalty(tmp_path):
    fib = ["--model", "fiber", "--param", "c1=420", "--param", "k1=2435", "--param", "k2=6.8",
           "--param", "alpha_deg=4.3", "--Ri", "1.48e-3", "--Ro", "3.75e-3", "--lambda-z", "1.18",
           "--pressures", "0,700,1400"]
    inc, fe = tmp_path / "inc.csv", tmp_path / "fe.csv"
    assert main(["wall", "inflate", *fib, "--out", str(inc)]) == 0
    assert main(["wall", "inflate", *fib, "--param", "kappa=4.2e8", "--out", str(fe)]) == 0
    a, b = _read(inc)[1], _read(fe)[1]
    assert np.allclose(a[:, 1], b[:, 1], rtol=1e-5) and not np.array_equal(a, b)


def test_fit_fiber_from_csv_with_metadata(tmp_path):
    from venosus.fitting.data import InflationData, write_inflation_csv
    from venosus.wall.materials import FiberDispersion
    from venosus.wall.tube import TubeGeometry, inflate

    m = FiberDispersion(c1=357.0, k1=1434.0, k2=11.4, alpha=np.radians(16.4))
    g = TubeGeometry.from_wall_area(3.33e-3, 36.5e-6)
    p = np.linspace(11, 0, 12) * 133.322387415
    s = inflate(m, g, 1.30, p)
    f = tmp_path / "ie.csv"
    write_inflation_csv(f, InflationData(p=p, ri=s.ri, Fz=s.Fz, meta={"lambda_z": 1.30, "A0": 36.5e-6}))
    out = tmp_path / "fiber.json"
    assert main(["wall", "fit", str(f), "--model", "fiber", "--out", str(out), "--plot", str(tmp_path / "f.png")]) == 0
    js = json.loads(out.read_text())
    assert js["lambda_z"] == pytest.approx(1.30)
    assert js["geometry"]["Ri"] == pytest.approx(3.33e-3, rel=2e-3)
    assert js["fit"]["eps_r"] < 1e-4 and "omega" in js["fit"]


def test_pwv(tmp_path):
    out, png = tmp_path / "pwv.csv", tmp_path / "pwv.png"
    assert main(["wall", "pwv", *ISO, "--Ri", "2.14e-3", "--ri-over-h", "7.0", "--pressures", "100:1500:100",
                 "--out", str(out), "--plot", str(png)]) == 0
    head, d = _read(out)
    assert head == ["p_Pa", "A_m2", "C_m2_per_Pa", "c_m_per_s"] and d[-1, 3] > 2 * d[0, 3]
    assert np.all(np.diff(d[2:, 3]) > 0)  # the Neo-Hookean part softens slightly below ~2 mmHg
    assert png.exists()


@pytest.mark.parametrize("argv, match", [
    (["wall", "inflate", "--model", "iso-exp", "--param", "a1=1", "--param", "a2=1", "--param", "a4=1",
      "--Ri", "1e-3", "--thickness", "1e-4", "--pressures", "0:10:5", "--out", "x.csv"], "unknown parameter 'a4'.*did you mean"),
    (["wall", "inflate", *ISO, "--Ri", "1e-3", "--pressures", "0:10:5", "--out", "x.csv"], "wall thickness"),
    (["wall", "inflate", "--model", "mooney", "--Ri", "1e-3", "--thickness", "1e-4", "--pressures", "0", "--out", "x.csv"],
     "unknown model"),
])
def test_cli_errors_are_one_line_messages(tmp_path, capsys, monkeypatch, argv, match):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    import re
    assert re.search(match, err), err


def test_fit_bad_data_names_line(tmp_path, capsys):
    f = tmp_path / "bad.csv"
    f.write_text("p_mmHg,ri_mm\n0,2.0\n5,2.5\n3,2.6\n")
    assert main(["wall", "fit", str(f), "--model", "iso-exp", "--ri-over-h", "7", "--out", str(tmp_path / "o.json")]) == 2
    assert "line 4, column 'p'" in capsys.readouterr().err


def test_fit_subtract_offset_and_noise_allowance(tmp_path, capsys):
    """Sec. 6.2.1: the ~0.7 mmHg of the unloaded state is subtracted; a 3 % radius dip needs --radius-noise."""
    from venosus.wall.materials import IsoExp
    from venosus.wall.tube import TubeGeometry, inflate

    g = TubeGeometry.from_ratio(1.41e-3, 7.0)
    p = np.linspace(0, 12, 13) * 133.322387415
    ri = inflate(IsoExp(a1=1113.2, a2=792.9, a3=0.60), g, 1.0, p).ri
    f = tmp_path / "off.csv"
    f.write_text("p_mmHg,ri_mm\n" + "".join(f"{q / 133.322387415 + 0.7:.6f},{r * 1e3:.6f}\n" for q, r in zip(p, ri)))
    out = tmp_path / "o.json"
    assert main(["wall", "fit", str(f), "--model", "iso-exp", "--ri-over-h", "7.0", "--subtract-p0",
                 "--out", str(out)]) == 0
    js = json.loads(out.read_text())
    assert js["params"]["a1"] == pytest.approx(1113.2, rel=1e-3) and js["rms_pressure_Pa"] < 0.1
    lines = f.read_text().splitlines()
    k = 9
    pk, rk = lines[k].split(",")
    lines[k] = f"{pk},{float(rk) * 0.97:.6f}"  # 0.039 mm below the previous point
    f.write_text("\n".join(lines) + "\n")
    assert main(["wall", "fit", str(f), "--model", "iso-exp", "--ri-over-h", "7.0", "--out", str(out)]) == 2
    assert f"line {k + 1}, column 'ri'" in capsys.readouterr().err
    assert main(["wall", "fit", str(f), "--model", "iso-exp", "--ri-over-h", "7.0", "--subtract-p0",
                 "--radius-noise", "0.05", "--out", str(out)]) == 0


def test_renamed_flag_keeps_its_old_spelling_for_one_release(tmp_path, capsys):
    """--H (a thickness, easily confused with doppler's --h) is now --thickness; --H still works, with a warning."""
    argv = ["wall", "inflate", "--model", "neo-hooke", "--param", "c1=1000", "--Ri", "2e-3", "--pressures", "0:100:50"]
    assert main([*argv, "--thickness", "3e-4", "--out", str(tmp_path / "a.csv")]) == 0
    assert main([*argv, "--H", "3e-4", "--out", str(tmp_path / "b.csv")]) == 0
    err = capsys.readouterr().err
    assert "--H is deprecated" in err and "use --thickness" in err
    assert (tmp_path / "a.csv").read_text() == (tmp_path / "b.csv").read_text()
