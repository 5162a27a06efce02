"""Displacement-controlled pressure loads of the static wall (venosus.threed.solid_control) on the
straight tube of tests/threed/test_solid.py, against the thick-walled tube of venosus.wall.tube (a
closed form up to a quadrature through the wall): the bordered Newton solve at a given mean normal
displacement finds the tube's pressure for that radius, and a load followed under displacement control
ends at the tube's radius for the target pressure."""

import numpy as np
import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402

pytest.importorskip("dolfinx")
pytest.importorskip("gmsh")

from venosus.errors import ConvergenceError, InputError  # noqa: E402
from venosus.threed.solid import SolidConfig, WallMaterial  # noqa: E402
from venosus.threed.solid_tube import tube_mesh, tube_solid  # noqa: E402
from venosus.units import MMHG  # noqa: E402
from venosus.wall.materials import IsoExp  # noqa: E402
from venosus.wall.tube import TubeGeometry, inflate, tube_state  # noqa: E402

#: the DV outlet tube of test_solid.py (Table 8.2's DV material, D/H 18)
RI, DH = 1.3e-3, 18.0
H = 2 * RI / DH
#: the tests' tolerance against the tube model (test_solid.py's: 0.5 %)
RTOL = 5e-3


def _wall(config, lambda_z=1.0):
    m = WallMaterial.from_thesis("DV")
    wall = tube_solid(tube_mesh(MPI.COMM_WORLD, RI, H, 3 * H, 1), m, RI, H, 3 * H, lambda_z, config)
    wall.stretch()
    return wall, IsoExp.from_ck(m.c1, m.k1, m.k2)


def test_the_bordered_solve_finds_the_tubes_pressure_for_a_given_radius():
    """At a prescribed mean normal displacement of the lumen surface (for the uniform tube, the inner
    radius less R_i) the pressure is an unknown of the solve: it must be the tube model's p(r_i), here
    across the DV material's soft part and into its stiffening (r_i / R_i 1.2-1.5). Further out the
    pressure grows so steeply with the radius (r_i / R_i 1.6: 113 mmHg) that the mesh's 0.1 % in the
    radius is 2 % in it."""
    from venosus.threed.solid_control import DisplacementControl

    wall, material = _wall(SolidConfig())
    ctl = DisplacementControl(wall)
    assert abs(ctl.control()) < 1e-12  # stretched at zero pressure: the lumen surface has not moved
    geometry = TubeGeometry.from_thickness(RI, H)
    for ratio in (1.2, 1.4, 1.5):
        step = ctl.solve((ratio - 1.0) * RI)
        ri = wall.inner_radius("end")
        assert ri / RI == pytest.approx(ratio, rel=1e-3)  # the control is the radial displacement here
        exact = float(tube_state(material, geometry, 1.0, ri).p)
        assert step.pressure == pytest.approx(exact, rel=RTOL), f"r_i/R_i {ratio}"
        assert step.residual < 1e-9
    assert len(wall.reports) == 4 + 3  # the stretch's four steps, then one per control value


def test_a_load_under_displacement_control_ends_at_the_tubes_radius():
    """``control="displacement"``: the load to 20 mmHg goes by control increments and lands on the
    pressure itself (its last report), at the tube model's radius, as the pressure-controlled load does."""
    P = 20 * MMHG
    disp, material = _wall(SolidConfig(control="displacement"), lambda_z=1.1)
    disp.load(P)
    press, _ = _wall(SolidConfig(control="pressure"), lambda_z=1.1)
    press.load(P)
    exact = float(inflate(material, TubeGeometry.from_thickness(RI, H), 1.1, np.array([P])).ri[0])
    assert disp.reports[-1].pressure == pytest.approx(P, rel=1e-12)
    assert disp.inner_radius("end") == pytest.approx(exact, rel=RTOL)
    assert disp.inner_radius("end") == pytest.approx(press.inner_radius("end"), rel=1e-6)
    assert disp._control is not None and len(disp._control.steps) >= 2


def test_auto_control_takes_over_a_load_that_pressure_increments_cannot_follow():
    """One pressure increment of 20 mmHg from the stretched state fails (the first Newton step
    overshoots into the stiff part); with ``control="pressure"`` and no halving allowed the load fails,
    with ``"auto"`` (the default) the rest of it goes under displacement control after that failure and ends at the
    tube's radius. A later rising load of the same wall goes under displacement control at once (no
    pressure increment is tried), each control step logged, and ends at the tube's radius too."""
    P = 20 * MMHG
    one_go = dict(first_increment=P, max_cuts=0)
    wall, _ = _wall(SolidConfig(control="pressure", **one_go), lambda_z=1.1)
    with pytest.raises(ConvergenceError):
        wall.load(P)
    wall, material = _wall(SolidConfig(**one_go), lambda_z=1.1)
    wall.load(P)
    exact = float(inflate(material, TubeGeometry.from_thickness(RI, H), 1.1, np.array([P])).ri[0])
    assert wall._control is not None
    assert wall.inner_radius("end") == pytest.approx(exact, rel=RTOL)
    told = []
    wall.log = told.append
    steps_before = len(wall._control.steps)
    wall.load(1.25 * P)
    assert not any("did not converge" in m for m in told)
    assert any("displacement control from" in m for m in told)
    assert len(wall._control.steps) > steps_before
    assert sum("wall solid: control " in m for m in told) >= 1
    exact = float(inflate(material, TubeGeometry.from_thickness(RI, H), 1.1, np.array([1.25 * P])).ri[0])
    assert wall.inner_radius("end") == pytest.approx(exact, rel=RTOL)


def test_a_displacement_controlled_failure_raises_with_the_steps_reached():
    """One Newton iteration per solve is too few: the control increments are halved ``max_cuts`` times,
    then the load fails with a one-line error naming the control value, and the states reached so
    far (the stretch) in ``partial``."""
    wall, _ = _wall(SolidConfig(control="displacement", max_iterations=1, max_cuts=1))
    with pytest.raises(ConvergenceError, match=r"displacement-controlled Newton did not converge at mean normal "
                                               r"displacement .* mm \(1 iterations") as err:
        wall.load(20 * MMHG)
    assert len(err.value.partial) == 4 and err.value.residual > 0
    assert float(wall.P.value) == 0.0  # the state is the last converged one


def test_an_unknown_control_is_refused():
    with pytest.raises(InputError, match="control"):
        SolidConfig(control="arc")


def test_close_destroys_the_walls_petsc_objects_at_once():
    """``StaticWall.close`` destroys the solve's PETSc objects and the control's, on the spot (a
    collective destroy left to the garbage collector deadlocked two ranks in dv unload)."""
    wall, _ = _wall(SolidConfig(control="displacement"))
    wall.load(2 * MMHG)
    control = wall._control
    assert control is not None and control.ksp.handle != 0
    wall.close()
    assert wall._control is None and control.ksp.handle == 0 and control.g.handle == 0
    assert wall.problem.solver.handle == 0 and wall.problem.A.handle == 0


def test_a_landing_whose_solve_fails_moves_towards_the_current_state(monkeypatch):
    """The landing's first control value fails (a stand-in for the NaN residual met in dv fsi's
    quasi-static start): it is moved halfway towards the current state and the load still lands on the
    tube model's radius; the retry is logged."""
    from venosus.threed import solid_control

    wall, material = _wall(SolidConfig(control="displacement"), lambda_z=1.1)
    real, calls = solid_control.DisplacementControl.solve, {"landing": 0}

    def solve(self, target):
        import inspect

        if inspect.stack()[1].function == "_land":
            calls["landing"] += 1
            if calls["landing"] == 1:
                raise ConvergenceError("stand-in failure", iterations=3, residual=float("nan"))
        return real(self, target)

    monkeypatch.setattr(solid_control.DisplacementControl, "solve", solve)
    told = []
    wall.log = told.append
    P = 20 * MMHG
    wall.load(P)
    exact = float(inflate(material, TubeGeometry.from_thickness(RI, H), 1.1, np.array([P])).ri[0])
    assert calls["landing"] >= 2 and any("landing: the control" in m for m in told)
    assert wall.inner_radius("end") == pytest.approx(exact, rel=RTOL)


def _field(wall, P0, gradient):
    """A P1 lumen pressure P0 + gradient * z (Pa) on the wall's mesh (the tube's axis is z)."""
    from dolfinx import fem

    f = fem.Function(fem.functionspace(wall.mesh, ("Lagrange", 1)))
    f.interpolate(lambda x: P0 + gradient * x[2])
    return f


def test_a_pressure_field_that_fails_at_once_goes_along_the_proportional_path(monkeypatch):
    """``load_field``: the non-uniform part at once and the mean in increments; should that fail, from
    the state before along ``P_old(x) + t (P_new(x) - P_old(x))``, halved on failure. With the first way
    made to fail, and the first Newton solve of the second too, the field goes in halves and ends in the
    state that the first way reaches (the same equilibrium, to the Newton tolerance); with every solve
    failing, a one-line error names the proportional path and the load is left as it was."""
    from venosus.threed.solid import StaticWall

    P0, grad = 5 * MMHG, 2e5  # Pa, Pa/m: about 60 Pa over the tube
    ref, _ = _wall(SolidConfig())
    ref.load(P0)
    ref.load_field(_field(ref, P0, grad))
    wall, _ = _wall(SolidConfig())
    wall.load(P0)
    real_go, real_newton, seen = StaticWall._go, StaticWall._newton, {"go": 0, "newton": 0}

    def go_failing_once(self, P, s):
        seen["go"] += 1
        if seen["go"] == 1:
            raise ConvergenceError("stand-in failure", iterations=30, residual=1.0)
        return real_go(self, P, s)

    def newton_failing_once(self):
        import inspect

        if "_proportional" in [f.function for f in inspect.stack()[1:4]]:  # (through solid_increments.walk)
            seen["newton"] += 1
            if seen["newton"] == 1:
                return False, 30, 1.0
        return real_newton(self)

    monkeypatch.setattr(StaticWall, "_go", go_failing_once)
    monkeypatch.setattr(StaticWall, "_newton", newton_failing_once)
    told = []
    wall.log = told.append
    wall.load_field(_field(wall, P0, grad))
    assert seen["newton"] >= 3 and any("proportional path 0.500" in m for m in told)
    x, y = wall.w.sub(0).collapse().x.array, ref.w.sub(0).collapse().x.array
    assert np.linalg.norm(x - y) <= 1e-6 * np.linalg.norm(y)
    assert float(wall.P.value) == pytest.approx(float(ref.P.value), rel=1e-12)
    # the next field of this wall goes along the proportional path at once (the first way not tried)
    calls_before, told[:] = seen["go"], []
    wall.load_field(_field(wall, 1.2 * P0, grad))
    assert seen["go"] == calls_before and any("proportional path 1.000" in m for m in told)

    def go_failing(self, P, s):
        raise ConvergenceError("stand-in failure", iterations=30, residual=1.0)

    monkeypatch.setattr(StaticWall, "_go", go_failing)
    monkeypatch.setattr(StaticWall, "_newton", lambda self: (False, 30, 1.0))
    before, P_before = wall.P_field.x.array.copy(), float(wall.P.value)
    with pytest.raises(ConvergenceError, match="proportional path"):
        wall.load_field(_field(wall, 2 * P0, -grad))
    assert wall._proportional_first
    assert np.array_equal(wall.P_field.x.array, before) and float(wall.P.value) == P_before


def test_a_rise_below_the_landing_tolerance_is_a_pressure_newton_not_control_steps():
    """A rising load smaller than ``LANDING_RTOL`` of its target goes straight to the pressure-controlled
    Newton (no control step), and ends at the tube model's radius (dv fsi's quasi-static start met such a
    rise at full load: its control steps were met before any iteration and did not move the pressure)."""
    from venosus.threed.solid_control import LANDING_RTOL

    P = 10 * MMHG
    wall, material = _wall(SolidConfig(control="displacement"), lambda_z=1.1)
    wall.load(P)
    steps = len(wall._control.steps)
    target = P * (1 + 0.1 * LANDING_RTOL)
    wall.load(target)
    assert len(wall._control.steps) == steps
    assert wall.reports[-1].pressure == pytest.approx(target, rel=1e-12)
    exact = float(inflate(material, TubeGeometry.from_thickness(RI, H), 1.1, np.array([target])).ri[0])
    assert wall.inner_radius("end") == pytest.approx(exact, rel=RTOL)


def test_a_stalled_displacement_controlled_load_raises(monkeypatch):
    """A control step that converges without moving the pressure (a stand-in for the stall) cannot loop
    for ever: after ``MAX_CONTROL_STEPS`` the load raises a one-line error naming the pressures."""
    from venosus.threed import solid_control

    wall, _ = _wall(SolidConfig(control="displacement"), lambda_z=1.1)
    wall.load(2 * MMHG)
    P_now = float(wall.P.value)
    monkeypatch.setattr(solid_control.DisplacementControl, "solve",
                        lambda self, c: solid_control.ControlStep(c, P_now, 0, 0.0))
    monkeypatch.setattr(solid_control, "MAX_CONTROL_STEPS", 5)
    with pytest.raises(ConvergenceError, match=r"stalled at P = .* Pa after 5 control steps"):
        wall.load(4 * MMHG)
