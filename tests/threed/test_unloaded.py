"""The initial (unloaded) geometry step: its design pressures, and the files dv fsi reads from it.

The fixed point itself runs the static analysis of the bifurcation's wall (minutes per iteration on
grid 1): its result for case 2 is in docs/coupling.md; here, the inputs and the refusals."""

import json

import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402,F401  (before dolfinx)

from venosus.cli import main  # noqa: E402
from venosus.cli.dv_wall import initial_geometry  # noqa: E402
from venosus.errors import InputError  # noqa: E402
from venosus.threed.unloaded import DesignPressures  # noqa: E402
from venosus.units import MMHG  # noqa: E402


def test_design_pressures_from_a_calibration_record_and_their_range():
    data = {"runs": [{"means": {"P_IUV": 1.0, "P_LPV": 2.0, "P_DV": 3.0}},
                     {"means": {"P_IUV": 1300.0, "P_LPV": 1280.0, "P_DV": 990.0}}]}
    p = DesignPressures.from_calibration(data)  # the last run's
    assert (p.P_IUV, p.P_LPV, p.P_DV) == (1300.0, 1280.0, 990.0)
    with pytest.raises(InputError, match="P_DV = 45 mmHg"):
        DesignPressures(10 * MMHG, 10 * MMHG, 45 * MMHG)


def _write(tmp_path, **kw):
    record = {"case": 2, "grid": 1, "converged": True, "set": {"D_IUV": 4.5, "D_DVin": 1.2}} | kw
    f = tmp_path / "initial_geometry.json"
    f.write_text(json.dumps(record))
    return str(f)


def test_initial_geometry_file_is_read_and_checked(tmp_path):
    assert initial_geometry(_write(tmp_path), 2) == {"D_IUV": 4.5, "D_DVin": 1.2}
    with pytest.raises(InputError, match="made for case 2, this run is case 3"):
        initial_geometry(_write(tmp_path), 3)
    with pytest.raises(InputError, match="did not converge"):
        initial_geometry(_write(tmp_path, converged=False), 2)
    with pytest.raises(InputError, match=r"set.D_IUV = 99"):
        initial_geometry(_write(tmp_path, set={"D_IUV": 99.0}), 2)
    with pytest.raises(InputError, match="a 'set' object"):
        initial_geometry(_write(tmp_path, set=[1]), 2)


def test_unload_refuses_bad_pressures_before_meshing(tmp_path, capsys):
    rc = main(["dv", "unload", "--pressures-mmhg", "9,8", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2 and "expected P_IUV,P_LPV,P_DV" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()
