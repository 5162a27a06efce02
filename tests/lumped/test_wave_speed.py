"""Wave-speed tables c(P) (venosus.lumped.wave_speed): Bramwell-Hill from areas against closed forms,
the file round trip, and one-line errors naming the file and line."""

import numpy as np
import pytest

from venosus.errors import InputError
from venosus.lumped import wave_speed as ws
from venosus.units import MM, MMHG

RHO = 1060.0


def test_bramwell_hill_is_exact_for_a_quadratic_area_law():
    # A = a + b P + c P^2: dA/dP = b + 2 c P, and second-order differences are exact for it
    P = np.array([0.0, 0.3, 1.0, 2.5, 4.0, 8.0, 20.0]) * MMHG
    a, b, c = 5e-6, 2e-9, -3e-14
    A = a + b * P + c * P ** 2
    expected = np.sqrt(A / (RHO * (b + 2 * c * P)))
    assert np.allclose(ws.bramwell_hill(P, A, RHO), expected, rtol=1e-12)


def test_bramwell_hill_of_an_exponential_law_converges_to_sqrt_K_over_rho():
    # A = A0 exp(P / K): c = sqrt(K / rho) at every pressure
    K = 4000.0
    for n, tol in ((21, 2e-3), (81, 1.5e-4)):
        P = np.linspace(0, 20, n) * MMHG
        c = ws.bramwell_hill(P, 5e-6 * np.exp(P / K), RHO)
        assert np.max(np.abs(c / np.sqrt(K / RHO) - 1)) < tol


def test_a_table_round_trips_through_its_file(tmp_path):
    P = np.array([0.0, 1.0, 2.0, 4.0]) * MMHG
    A = np.array([5.0, 6.0, 6.6, 7.0]) * MM ** 2
    t = ws.WaveSpeedTable.from_areas("DV", P, A, RHO)
    for face in ws.FACES:
        ws.WaveSpeedTable(face, t.P, t.A, t.c).write(tmp_path, RHO)
    back = ws.read_tables(tmp_path)
    assert set(back) == set(ws.FACES)
    assert np.allclose(back["DV"].P, P, rtol=1e-7) and np.allclose(back["DV"].c, t.c, rtol=1e-7)
    # interpolation between rows, held outside
    assert back["DV"].wave_speed(1.5 * MMHG) == pytest.approx(0.5 * (t.c[1] + t.c[2]), rel=1e-7)
    assert back["DV"].wave_speed(50 * MMHG) == pytest.approx(t.c[-1], rel=1e-7)
    # the Zc column is rho c / A in mmHg s/ml
    row = (tmp_path / "wave_speed_DV.csv").read_text().splitlines()[3].split(",")
    assert float(row[3]) == pytest.approx(RHO * t.c[1] / A[1] / (MMHG / 1e-6), rel=1e-6)


@pytest.mark.parametrize("body, message", [
    ("P,A\n", r"line 2: expected the header 'P_mmHg,A_mm2,c_m_s,Zc_mmHg_s_per_ml'"),
    ("P_mmHg,A_mm2,c_m_s,Zc_mmHg_s_per_ml\n0,5,1,0.1\n1,x,1,1\n", r"line 4: expected 4 finite numbers"),
    ("P_mmHg,A_mm2,c_m_s,Zc_mmHg_s_per_ml\n0,5,1,0.1\n1,5,0,1\n2,5,1,1\n", r"line 4: A_mm2 = 5, c_m_s = 0: expected > 0"),
    ("P_mmHg,A_mm2,c_m_s,Zc_mmHg_s_per_ml\n0,5,1,0.1\n0,5,1,1\n2,5,1,1\n", r"line 4: P_mmHg = 0 is not above 0"),
    ("P_mmHg,A_mm2,c_m_s,Zc_mmHg_s_per_ml\n0,5,1,0.1\n", r"1 rows; expected at least 3"),
])
def test_bad_tables_are_refused_naming_the_file_and_line(tmp_path, body, message):
    path = tmp_path / "wave_speed_IUV.csv"
    path.write_text("# comment\n" + body)
    with pytest.raises(InputError, match=message) as err:
        ws.read_table(path, "IUV")
    assert str(path) in str(err.value) and "\n" not in str(err.value)


def test_a_folder_without_every_face_is_refused(tmp_path):
    with pytest.raises(InputError, match=r"--wave-speed-table .*missing wave_speed_IUV.csv, wave_speed_DV.csv"):
        ws.read_tables(tmp_path)
    with pytest.raises(InputError, match="not a folder"):
        ws.read_tables(tmp_path / "nope")


def test_an_area_that_does_not_grow_is_refused():
    with pytest.raises(InputError, match=r"does not grow with pressure at P = 3.00 mmHg"):
        ws.bramwell_hill(np.array([0, 1, 2, 3.0]) * MMHG, np.array([1, 2, 2.5, 2.4]) * MM ** 2, RHO)
