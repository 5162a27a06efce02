"""The IVC forcing of Eq. 8.22 (venosus.lumped.forcing), shared by the 1D and the 3D model."""

from __future__ import annotations

import numpy as np
import pytest

from venosus.errors import InputError
from venosus.lumped import forcing


def test_builtin_waveform_is_normalised_and_has_its_features_where_documented():
    s, pw = forcing.load()
    assert pw.min() == pytest.approx(0.0, abs=1e-6) and pw.max() == pytest.approx(1.0, abs=1e-6)
    # the deepest trough is the x descent (S), the highest peak the a wave (A): NOTES.md item 6
    assert s[np.argmin(pw)] == pytest.approx(forcing.FEATURE_PHASES["S"], abs=0.02)
    assert s[np.argmax(pw)] == pytest.approx(forcing.FEATURE_PHASES["A"], abs=0.02)
    # the packaged table is the documented construction
    s2, pw2 = forcing.construct()
    assert np.allclose(s, s2, atol=1e-6) and np.allclose(pw, pw2, atol=1e-6)


def test_p0w_is_p0_plus_pa_pw_at_the_table_nodes_and_periodic():
    f = forcing.IVCForcing(P0=200.0, PA=400.0, period=0.43)
    s, pw = forcing.load()
    assert np.allclose(f(s * 0.43), 200.0 + 400.0 * pw, rtol=0, atol=1e-9)
    assert f(0.1) == pytest.approx(f(0.1 + 3 * 0.43), rel=1e-12)
    # the raised A wave adds its unit bump, exactly extra_A at the bump's centre (s = 0.93 is a node)
    g = forcing.IVCForcing(P0=200.0, PA=400.0, period=0.43, extra_A=100.0)
    k = int(round(0.93 * forcing.SAMPLES))
    assert g(s[k] * 0.43) - f(s[k] * 0.43) == pytest.approx(100.0, rel=1e-9)


def test_user_waveform_is_interpolated_linearly(tmp_path):
    path = tmp_path / "pw.csv"
    path.write_text("t_over_T,PW\n0.0,0.0\n0.5,1.0\n0.6,0.5\n0.8,0.2\n")
    f = forcing.IVCForcing(P0=0.0, PA=10.0, period=1.0, waveform=str(path))
    assert f(0.25) == pytest.approx(5.0)         # halfway 0 -> 1
    assert f(0.9) == pytest.approx(1.0)          # halfway 0.2 -> 0 (closing the period)
    path.write_text("t_over_T,PW\n0.0,0.0\n0.5,nope\n")
    forcing.load.cache_clear()
    with pytest.raises(InputError, match="line 3: expected two numbers"):
        forcing.load(str(path))


def test_ramp_and_bad_values():
    assert forcing.ramp(0.0, 0.2) == 0.0 and forcing.ramp(0.1, 0.2) == pytest.approx(0.5)
    assert forcing.ramp(1.0, 0.2) == 1.0 and forcing.ramp(0.05, 0.0) == 1.0
    with pytest.raises(InputError, match="period"):
        forcing.IVCForcing(P0=0.0, PA=1.0, period=0.0)
    with pytest.raises(InputError, match="PA"):
        forcing.IVCForcing(P0=0.0, PA=float("nan"), period=0.43)


def test_bad_rows_are_refused_at_load_with_their_file_line(tmp_path):
    path = tmp_path / "pw.csv"
    for body, expected in (("0.0,0.0\n# a comment\n0.3,nan\n", "line 4: PW = nan"),
                           ("0.0,0.0\n0.3,1.5\n", "line 3: PW = 1.5: expected 0 <= PW <= 1"),
                           ("0.0,0.0\n0.3,0.5\n0.2,0.5\n", "line 4: t_over_T = 0.2 is not after 0.3"),
                           ("0.0,0.0\n1.0,0.5\n", "line 3: t_over_T = 1.0")):
        path.write_text("t_over_T,PW\n" + body)
        forcing.load.cache_clear()
        with pytest.raises(InputError, match=expected):
            forcing.load(str(path))
