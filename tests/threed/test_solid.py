"""The static wall solid (venosus.threed.solid) against the thick-walled tube of venosus.wall.tube:
a straight tube of each Table 8.2 material under 0-20 mmHg, with and without axial stretch; the end
constraints' penalty; a Newton failure; the bifurcation's material regions."""

import numpy as np
import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402

pytest.importorskip("dolfinx")
pytest.importorskip("gmsh")

from venosus.errors import ConvergenceError  # noqa: E402
from venosus.threed.solid import SolidConfig, WallMaterial  # noqa: E402
from venosus.threed.solid_tube import tube_mesh, tube_solid  # noqa: E402
from venosus.units import MMHG  # noqa: E402
from venosus.wall.materials import IsoExp  # noqa: E402
from venosus.wall.tube import TubeGeometry, inflate  # noqa: E402

#: (Table 8.2 material, inner radius m, D/H of Sec. 8.2.2): the DV outlet and the LPV
TUBES = {"DV": ("DV", 1.3e-3, 18.0), "LPV": ("LPV_IUV", 1.75e-3, 11.0)}
PRESSURES_MMHG = (0.5, 2.0, 5.0, 10.0, 20.0)
#: the issue's acceptance: pressure-radius within 0.5 % of the tube model over 0-20 mmHg
RTOL = 5e-3


def tube(name, layers=1):
    mat, Ri, DH = TUBES[name]
    H = 2 * Ri / DH
    L = 3 * H  # the solution is uniform along the tube: a short piece suffices
    return WallMaterial.from_thesis(mat), Ri, H, L, tube_mesh(MPI.COMM_WORLD, Ri, H, L, layers)


def radii(name, lambda_z, layers=1, config=None):
    m, Ri, H, L, data = tube(name, layers)
    wall = tube_solid(data, m, Ri, H, L, lambda_z, config)
    wall.stretch()
    got, area = [], []
    for P in PRESSURES_MMHG:
        wall.load(P * MMHG)
        got.append(wall.inner_radius("end"))
        area.append(wall.lumen_area("end"))
    exact = inflate(IsoExp.from_ck(m.c1, m.k1, m.k2), TubeGeometry.from_thickness(Ri, H), lambda_z,
                    np.asarray(PRESSURES_MMHG) * MMHG).ri
    return np.asarray(got), np.asarray(area), np.asarray(exact), wall


@pytest.mark.parametrize("name, lambda_z", [("DV", 1.0), ("LPV", 1.0),
                                             pytest.param("DV", 1.1, marks=pytest.mark.slow),
                                             pytest.param("LPV", 1.1, marks=pytest.mark.slow)])
def test_tube_pressure_radius_matches_the_thick_walled_tube(name, lambda_z):
    got, area, exact, wall = radii(name, lambda_z)
    err = got / exact - 1
    assert np.all(np.abs(err) < RTOL), f"{name} lambda_z {lambda_z}: relative radius errors {err}"
    # the lumen area of the deformed inner edge is the circle's of that radius
    assert np.allclose(area, np.pi * got ** 2, rtol=2e-3)
    # the wall inflates a lot over 0-20 mmHg (the test is not on a near-rigid tube)
    assert got[-1] / TUBES[name][1] > 1.3 / lambda_z ** 0.5
    # every load step converged with a small residual, and the reports say so
    assert wall.reports and all(r.iterations >= 1 and r.residual < 1e-8 for r in wall.reports[-len(PRESSURES_MMHG):])


@pytest.mark.slow
def test_the_end_constraint_penalty_barely_matters():
    """The weakly imposed end constraints: a 10x stiffer penalty moves the radius by < 0.05 %."""
    a, _, _, _ = radii("DV", 1.1, config=SolidConfig(penalty_factor=1e6))
    b, _, _, _ = radii("DV", 1.1, config=SolidConfig(penalty_factor=1e7))
    assert np.max(np.abs(a / b - 1)) < 5e-4


@pytest.mark.slow
def test_tube_mesh_convergence():
    """Two and three P2 layers through the wall: the error stays below 0.1 % (measured 1.5e-4 .. 8e-4)."""
    errs = []
    for layers in (1, 2):
        got, _, exact, _ = radii("DV", 1.0, layers)
        errs.append(np.max(np.abs(got / exact - 1)))
    assert max(errs) < 1e-3
    assert abs(errs[1] - errs[0]) < 5e-4


def test_a_newton_failure_raises_with_the_steps_reached():
    m, Ri, H, L, data = tube("DV")
    wall = tube_solid(data, m, Ri, H, L, 1.0, SolidConfig(max_iterations=2, max_cuts=1, control="pressure"))
    with pytest.raises(ConvergenceError, match=r"Newton failed at P = .* halvings") as err:
        wall.load(20 * MMHG)
    assert isinstance(err.value.partial, list) and err.value.iterations == 2 and err.value.residual > 0


def test_the_dv_wall_is_told_from_the_main_vessel():
    from venosus.threed.geometry import Bifurcation
    from venosus.threed.wall_static import is_dv_wall

    g = Bifurcation.from_case(2)
    H = g.wall_thickness()
    d = g.dv_direction
    e = np.cross(d, [0.0, 0.0, 1.0])
    e /= np.linalg.norm(e)
    s_mid = g.s_in + 0.5 * g.L_DV
    dv_point = s_mid * d + (g.dv_radius(s_mid) + 0.5 * H["DV_outlet"]) * e   # in the DV wall, half way
    iuv_point = np.array([-20.0, 0.0, g.D_IUV / 2 + 0.5 * H["IUV"]])         # in the IUV wall
    lpv_c, lpv_n, lpv_r = g.faces()["LPV"]
    lpv_point = lpv_c - 1.0 * lpv_n + np.array([0.0, 0.0, lpv_r + 0.5 * H["LPV"]])
    assert is_dv_wall(g, np.array([dv_point, iuv_point, lpv_point])).tolist() == [True, False, False]


@pytest.mark.slow
def test_the_bifurcation_static_analysis_writes_tables_dv_cfd_can_read(tmp_path):
    """Case 2 grid 1 at 0, 1, 2 mmHg: every face's lumen grows with pressure; at zero pressure the axial
    pre-stretch of the incompressible wall (Delta L of Sec. 8.2.2) has narrowed each lumen below the
    unloaded pi R^2; the tables read back for dv cfd, with Zc = rho c / A."""
    from venosus.lumped.wave_speed import read_tables
    from venosus.threed.geometry import Bifurcation
    from venosus.threed.wall_static import run
    from venosus.units import MM

    geom = Bifurcation.from_case(2)
    summary = run(MPI.COMM_WORLD, geom, 1, [0.0, 1.0, 2.0], tmp_path, log=lambda m: None)
    assert summary["newton"]["converged"] and summary["newton"]["max_residual"] < 1e-8
    tables = read_tables(tmp_path)
    for face, (_, _, r_mm) in geom.faces().items():
        t = tables[face]
        assert np.all(np.diff(t.A) > 0) and np.all(t.c > 0)
        assert 0.7 * np.pi * (r_mm * MM) ** 2 < t.A[0] < np.pi * (r_mm * MM) ** 2
    assert (tmp_path / "zc.png").stat().st_size > 10_000
