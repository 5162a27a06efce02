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
    # cases 1-3 share Table 8.4's diameters and angles (PA_IVC 1.5 / 3 / 4.5 mmHg), so share the file
    assert initial_geometry(_write(tmp_path), 1) == initial_geometry(_write(tmp_path), 3) == {"D_IUV": 4.5, "D_DVin": 1.2}
    with pytest.raises(InputError, match="made for case 2, this run is case 4, whose Table 8.4 alpha0_DV_deg is 50, not 0"):
        initial_geometry(_write(tmp_path), 4)
    with pytest.raises(InputError, match="made for case 2, this run is case 9, whose Table 8.4 D_IUV_mm is 4.1, not 6.1"):
        initial_geometry(_write(tmp_path), 9)
    with pytest.raises(InputError, match="case 'two', expected a Table 8.4 case"):
        initial_geometry(_write(tmp_path, case="two"), 2)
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


def test_the_fixed_point_scales_the_notch_with_the_isthmus(monkeypatch):
    """With a constant inflation ratio r (the static analysis replaced), the fixed point lands on
    D_target / r in two iterations, and the notch fillet is scaled by D0_DVin / D_DVin (Table 8.4 case 2:
    D_DVin 1.6 mm, notch 0.3 mm by default): each trial geometry is built with it, and it is in the result."""
    from venosus.threed import mesh as mesh_mod
    from venosus.threed import unloaded
    from venosus.threed.geometry import Bifurcation

    ratio = {"D_IUV": 1.5, "D_LPV": 1.4, "D_DVin": 2.0, "D_DVout": 1.6}
    seen = []
    monkeypatch.setattr(mesh_mod, "calibrated", lambda comm, g: (seen.append(g) or g, None))
    monkeypatch.setattr(unloaded, "loaded_ratios", lambda comm, geom, grid, p, log=None, dL_mm=None: dict(ratio))
    p = DesignPressures(9.8 * MMHG, 9.6 * MMHG, 7.4 * MMHG)
    rep = unloaded.unload(MPI.COMM_WORLD, 2, 1, p)
    base = Bifurcation.from_case(2)
    assert rep.converged and rep.iterations == 2
    for k, r in ratio.items():
        assert rep.D0_mm[k] == pytest.approx(getattr(base, k) / r, rel=1e-12)
    assert rep.D0_mm["notch_radius"] == pytest.approx(base.notch_radius / 2.0, rel=1e-12)
    assert seen[0].notch_radius == pytest.approx(base.notch_radius)          # iteration 1: Table 8.4's
    assert seen[1].notch_radius == pytest.approx(base.notch_radius / 2.0)    # iteration 2: scaled


def test_a_resumed_fixed_point_goes_on_from_the_last_ratios_and_reports_each_iteration(monkeypatch):
    """Resuming from iteration 1's record (ratio r measured at Table 8.4's diameters) starts iteration
    2 at D_target / r, as the uninterrupted run does; with a constant r it then converges at once.
    Every iteration reaches ``on_iteration`` with the history so far."""
    from venosus.threed import mesh as mesh_mod
    from venosus.threed import unloaded
    from venosus.threed.geometry import Bifurcation

    ratio = {"D_IUV": 1.5, "D_LPV": 1.4, "D_DVin": 2.0, "D_DVout": 1.6}
    seen, kept = [], []
    monkeypatch.setattr(mesh_mod, "calibrated", lambda comm, g: (seen.append(g) or g, None))
    monkeypatch.setattr(unloaded, "loaded_ratios", lambda comm, geom, grid, p, log=None, dL_mm=None: dict(ratio))
    p = DesignPressures(9.8 * MMHG, 9.6 * MMHG, 7.4 * MMHG)
    base = Bifurcation.from_case(2)
    first = [{"D0_mm": {k: getattr(base, k) for k in ratio}, "ratio": dict(ratio), "change": 0.5}]
    rep = unloaded.unload(MPI.COMM_WORLD, 2, 1, p, resume=first, on_iteration=lambda h: kept.append(len(h)))
    assert rep.converged and rep.iterations == 2 and len(rep.history) == 2
    assert len(seen) == 1 and seen[0].D_DVin == pytest.approx(base.D_DVin / 2.0, rel=1e-12)
    assert seen[0].notch_radius == pytest.approx(base.notch_radius / 2.0, rel=1e-12)
    assert kept == [2]
    # a record that had already converged is returned as it is, without a static analysis
    done = rep.history[-1:]
    again = unloaded.unload(MPI.COMM_WORLD, 2, 1, p, resume=done)
    assert again.converged and len(seen) == 1
    assert again.D0_mm["D_DVin"] == pytest.approx(base.D_DVin / 2.0, rel=1e-12)
    with pytest.raises(InputError, match="needs 'ratio'"):
        unloaded.unload(MPI.COMM_WORLD, 2, 1, p, resume=[{"D0_mm": {}}])


def test_resume_refuses_a_file_made_for_another_problem(tmp_path, capsys):
    f = tmp_path / "old.json"
    f.write_text(json.dumps({"case": 2, "grid": 1, "dv_cells_across": 0.0,
                             "design_pressures_mmHg": {"P_IUV": 9.8, "P_LPV": 9.6, "P_DV": 7.4},
                             "history": [{"ratio": {}, "change": 1.0}]}))
    base = ["dv", "unload", "--pressures-mmhg", "9.8,9.6,7.4", "--resume", str(f)]
    rc = main(base + ["--dv-cells", "3", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2 and "made with dv_cells_across 0.0, this run has 3.0" in err and len(err.strip().splitlines()) == 1
    rc = main(["dv", "unload", "--pressures-mmhg", "9.8,9.6,7.5", "--resume", str(f), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2 and "made at P_DV = 7.4 mmHg, this run has 7.5 mmHg" in err
    # a file made on the thesis' end displacements does not resume a run on others
    rc = main(base + ["--delta-l-mm", "1.2,1.6,0.6", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2 and "made with delta_L_mm None, this run has {'IUV': 1.2, 'DV': 1.6, 'LPV': 0.6}" in err


def test_the_end_displacements_an_initial_geometry_was_made_with():
    """dv fsi takes the wall's end displacements from the dv unload file when --delta-l-mm is not given
    (the unloaded geometry belongs to them); none recorded: the thesis'."""
    import tempfile

    from venosus.cli.dv_wall import initial_delta_l
    from venosus.threed.wall_static import DELTA_L_MM

    with tempfile.TemporaryDirectory() as d:
        from pathlib import Path

        assert initial_delta_l(_write(Path(d))) is None
        assert initial_delta_l(_write(Path(d), delta_L_mm={"DV": 1.1})) == {**DELTA_L_MM, "DV": 1.1}
        with pytest.raises(InputError, match=r"delta_L_mm: LPV = -1 mm"):
            initial_delta_l(_write(Path(d), delta_L_mm={"LPV": -1}))


def test_the_secant_update_reaches_the_fixed_point_in_fewer_iterations(monkeypatch):
    """A stand-in whose DV-inlet ratio grows with its own D0, r(D) = 1.2 + 0.33 D / mm (about what dv
    unload measured: 1.37 at 0.70 mm, 1.53 at 1.17), the others constant: the fixed point D = T / r(D)
    is the root of 0.33 D^2 + 1.2 D - T = 0 (T = 1.6 mm). The plain update contracts by
    |d(T / r)/dD| = 0.33 T / r^2 = 0.24 per iteration there; the safeguarded secant step converges
    superlinearly. Both land on the root (to the tolerance), the secant in fewer iterations."""
    import math

    from venosus.threed import mesh as mesh_mod
    from venosus.threed import unloaded

    def ratios(comm, geom, grid, p, log=None, dL_mm=None):
        return {"D_IUV": 1.47, "D_LPV": 1.46, "D_DVin": 1.2 + 0.33 * float(geom.D_DVin), "D_DVout": 1.43}

    monkeypatch.setattr(mesh_mod, "calibrated", lambda comm, g: (g, None))
    monkeypatch.setattr(unloaded, "loaded_ratios", ratios)
    p = DesignPressures(9.8 * MMHG, 9.6 * MMHG, 7.4 * MMHG)
    root = (-1.2 + math.sqrt(1.2 ** 2 + 4 * 0.33 * 1.6)) / (2 * 0.33)
    runs = {u: unloaded.unload(MPI.COMM_WORLD, 2, 1, p, rtol=1e-6, max_iter=20, update=u) for u in ("plain", "secant")}
    for rep in runs.values():
        assert rep.converged and rep.D0_mm["D_DVin"] == pytest.approx(root, rel=5e-6)
        assert rep.D0_mm["D_IUV"] == pytest.approx(6.1 / 1.47, rel=1e-12)
    assert runs["secant"].iterations <= runs["plain"].iterations - 3
    with pytest.raises(InputError, match="update 'newton'"):
        unloaded.next_diameters(runs["plain"].history, {k: 1.0 for k in unloaded.DIAMETERS}, "newton")


def test_a_fixed_point_started_from_another_grids_diameters_analyses_them_first(monkeypatch, tmp_path, capsys):
    """``start`` (dv unload --start-from FILE: another grid's result) is the first geometry analysed;
    with constant ratios the result is D_target / r all the same. The CLI refuses a file made at other
    pressures, and --start-from with --resume."""
    from venosus.threed import mesh as mesh_mod
    from venosus.threed import unloaded
    from venosus.threed.geometry import Bifurcation

    ratio = {"D_IUV": 1.5, "D_LPV": 1.4, "D_DVin": 2.0, "D_DVout": 1.6}
    seen = []
    monkeypatch.setattr(mesh_mod, "calibrated", lambda comm, g: (seen.append(g) or g, None))
    monkeypatch.setattr(unloaded, "loaded_ratios", lambda comm, geom, grid, p, log=None, dL_mm=None: dict(ratio))
    p = DesignPressures(9.8 * MMHG, 9.6 * MMHG, 7.4 * MMHG)
    start = {"D_IUV": 4.1, "D_LPV": 2.4, "D_DVin": 1.06, "D_DVout": 1.78}
    rep = unloaded.unload(MPI.COMM_WORLD, 2, 1, p, start=start)
    assert {k: getattr(seen[0], k) for k in start} == pytest.approx(start, rel=1e-12)
    base = Bifurcation.from_case(2)
    assert rep.converged and all(rep.D0_mm[k] == pytest.approx(getattr(base, k) / r, rel=1e-12) for k, r in ratio.items())
    f = tmp_path / "n3.json"
    f.write_text(json.dumps({"case": 2, "grid": 1, "dv_cells_across": 3.0,
                             "design_pressures_mmHg": {"P_IUV": 9.8, "P_LPV": 9.6, "P_DV": 7.4},
                             "history": [{"D0_mm": start, "ratio": ratio, "change": 0.01}]}))
    rc = main(["dv", "unload", "--pressures-mmhg", "9.8,9.6,7.5", "--start-from", str(f), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2 and "--start-from" in err and "made at P_DV = 7.4 mmHg, this run has 7.5 mmHg" in err
    rc = main(["dv", "unload", "--pressures-mmhg", "9.8,9.6,7.4", "--start-from", str(f), "--resume", str(f),
               "--dv-cells", "3", "--out", str(tmp_path / "o")])
    assert rc == 2 and "give one" in capsys.readouterr().err
