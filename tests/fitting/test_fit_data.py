"""The strict inflation CSV reader: units, metadata, and errors that name line and column."""

import numpy as np
import pytest

from venosus.errors import InputError
from venosus.fitting.data import InflationData, read_inflation_csv, write_inflation_csv
from venosus.units import MMHG
from venosus.fitting.geometry import subtract_unloaded_offset, thickness_geometry, unloaded_radius


def _write(tmp_path, text, name="d.csv"):
    f = tmp_path / name
    f.write_text(text)
    return f


def test_units_and_metadata(tmp_path):
    f = _write(tmp_path, "# a comment: not metadata\n# lambda_z = 1.18\n# A0_mm2 = 22.8\n"
                         "p_mmHg,di_mm,Fz_mN\n10,3.6,1.0\n5,3.4,5.0\n0,3.0,9.0\n")
    d = read_inflation_csv(f)
    assert np.allclose(d.p, [10 * MMHG, 5 * MMHG, 0.0])
    assert np.allclose(d.ri, [1.8e-3, 1.7e-3, 1.5e-3])  # diameters halved
    assert np.allclose(d.Fz, [1e-3, 5e-3, 9e-3])
    assert d.meta == pytest.approx({"lambda_z": 1.18, "A0": 22.8e-6})
    assert d.lines == (5, 6, 7)
    g = thickness_geometry(d, unloaded_radius(d))
    assert g.Ri == pytest.approx(1.5e-3) and g.wall_area == pytest.approx(22.8e-6)


def test_round_trip_writer(tmp_path):
    d = InflationData(p=[0.0, 500.0, 1000.0], ri=[1e-3, 1.2e-3, 1.3e-3], Fz=[3e-3, 2e-3, 1e-3],
                      meta={"lambda_z": 1.2, "Ri": 1e-3, "H": 0.2e-3})
    write_inflation_csv(tmp_path / "w.csv", d)
    e = read_inflation_csv(tmp_path / "w.csv")
    assert np.allclose(e.p, d.p) and np.allclose(e.ri, d.ri) and np.allclose(e.Fz, d.Fz)
    assert e.meta == pytest.approx(d.meta)


@pytest.mark.parametrize("text, match", [
    ("p_mmHg,Fz_mN\n1,2\n2,3\n", r"missing radius"),
    ("ri_mm\n1\n2\n", r"missing pressure"),
    ("p_psi,ri_mm\n1,2\n2,3\n", r"column 'p_psi': unknown unit 'psi'.*Pa, kPa, mmHg"),
    ("p_mmHg,rr_mm\n1,2\n2,3\n", r"column 'rr_mm': unknown column"),
    ("p_mmHg,ri_mm\n0,2\n5,2.2\n3,2.3\n", r"line 4, column 'p'.*out of order"),
    ("p_mmHg,ri_mm\n0,2\n-1,2.2\n", r"line 3, column 'p'.*negative"),
    ("p_mmHg,ri_mm\n0,2\n5,2.5\n10,2.2\n", r"line 4, column 'ri'.*shrinks"),
    ("p_mmHg,ri_mm\n0,2\n5,abc\n", r"line 3, column 'ri_mm': 'abc' is not a number"),
    ("p_mmHg,ri_mm\n0,2\n5\n", r"line 3: 1 values, expected 2"),
    ("# lambda = 1.2\np_mmHg,ri_mm\n0,2\n5,2.2\n", r"line 1, metadata 'lambda'.*lambda_z"),
    ("p_mmHg,ri_mm,di_mm\n0,2,4\n5,2.2,4.4\n", r"given twice"),
    ("p_mmHg,ri_mm\n0,2\n", r"1 data point"),
])
def test_bad_data_errors_name_line_and_column(tmp_path, text, match):
    f = _write(tmp_path, text)
    with pytest.raises(InputError, match=match) as exc:
        read_inflation_csv(f)
    assert str(f) in str(exc.value)


def test_decreasing_steps_and_noise_are_fine(tmp_path):
    d = read_inflation_csv(_write(tmp_path, "p_Pa,ri_m\n1000,2.3e-3\n500,2.305e-3\n0,2.0e-3\n"))
    assert d.n == 3  # 0.005 mm drop is within the 1 % noise allowance


def test_unloaded_radius_rules(tmp_path):
    d = read_inflation_csv(_write(tmp_path, "p_mmHg,ri_mm\n0.7,2.0\n5,2.5\n10,2.6\n"))
    assert unloaded_radius(d) == pytest.approx(2.0e-3)
    assert np.min(subtract_unloaded_offset(d).p) == 0.0
    far = read_inflation_csv(_write(tmp_path, "p_mmHg,ri_mm\n3,2.0\n5,2.5\n", "far.csv"))
    with pytest.raises(InputError, match="zero pressure"):
        unloaded_radius(far)
    assert unloaded_radius(far, 1.9e-3) == 1.9e-3
    with pytest.raises(InputError, match="exactly one"):
        thickness_geometry(d, 2e-3, H=1e-4, ri_over_h=7.0)
