"""The static wall's automatic load incrementation (``venosus.threed.solid_increments.walk`` as
``StaticWall._go`` drives it), on a stand-in for the Newton solve
whose convergence radius is known: no DOLFINx needed."""

from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from venosus.errors import ConvergenceError
from venosus.threed.solid import SolidConfig, StaticWall
from venosus.units import MMHG


class Wall:
    """A wall whose Newton solve converges when the pressure moved by at most ``radius`` (Pa) from
    the last converged state, in 3 iterations within half of it and in 9 beyond; its state ``w`` is
    the pressure it converged to, and ``tries`` every pressure a solve was tried at. Pressure
    increments only (``control="pressure"``): the displacement control that ``"auto"`` hands a hard load
    to needs the DOLFINx wall (tests/threed/test_solid_control.py)."""

    def __init__(self, radius, config, P=0.0):
        self.config, self.radius = replace(config, control="pressure"), radius
        self.P, self.s = SimpleNamespace(value=P), SimpleNamespace(value=0.0)
        self.w = SimpleNamespace(x=SimpleNamespace(array=np.array([P]), scatter_forward=lambda: None))
        self.reports, self.log, self.tries = [], None, []
        self._increment = 0.0

    def _newton(self):
        last, P = float(self.w.x.array[0]), float(self.P.value)
        r = self.radius(last) if callable(self.radius) else self.radius
        self.tries.append(P)
        if abs(P - last) > r:
            self.w.x.array[:] = np.nan  # a failed solve leaves garbage; _go must restore the state
            return False, 30, 1.0
        self.w.x.array[:] = P
        return True, 3 if abs(P - last) <= r / 2 else 9, 1e-12

    go = StaticWall._go
    record = StaticWall.record


def increments(wall):
    P = [0.0] + [r.pressure for r in wall.reports]
    return np.diff(P)


def test_the_first_increment_is_the_configured_one_and_easy_increments_double():
    cfg = SolidConfig()
    wall = Wall(1e9, cfg)
    wall.go(7.0 * MMHG, 0.0)
    d = increments(wall)
    first = cfg.first_increment
    # hand calculation: 0.25, 0.5, 1, 2 mmHg, then the remaining 3.25 mmHg (less than the next 4)
    assert d[:4] == pytest.approx(first * np.array([1, 2, 4, 8]), rel=1e-12)
    assert d[-1] == pytest.approx(7.0 * MMHG - 15 * first, rel=1e-12)
    assert len(d) == 5 and wall.reports[-1].pressure == pytest.approx(7.0 * MMHG, rel=1e-14)


def test_an_increment_that_needs_many_iterations_is_kept_not_doubled():
    cfg = SolidConfig(first_increment=100.0)
    wall = Wall(150.0, cfg)  # 100 Pa is beyond half the radius: 9 iterations, > fast_iterations
    wall.go(500.0, 0.0)
    assert increments(wall) == pytest.approx([100.0] * 5)
    assert all(r.iterations == 9 for r in wall.reports)


def test_a_failed_increment_is_halved_and_the_state_restored():
    cfg = SolidConfig(first_increment=100.0)
    wall = Wall(30.0, cfg)  # 100 fails, 50 fails, 25 converges (in 9), and stays
    wall.go(200.0, 0.0)
    assert wall.tries[:3] == pytest.approx([100.0, 50.0, 25.0])
    assert increments(wall) == pytest.approx([25.0] * 8)
    assert np.isfinite(wall.w.x.array).all() and wall.w.x.array[0] == pytest.approx(200.0)


def test_halvings_count_in_a_row_so_two_hard_places_pass_with_one_cut_each():
    # the convergence radius shrinks at 100 Pa and again at 150 Pa: a halving at each place
    cfg = SolidConfig(first_increment=50.0, max_cuts=1)
    wall = Wall(lambda P: 60.0 if P < 99.0 else (30.0 if P < 149.0 else 14.0), cfg)
    wall.go(200.0, 0.0)
    assert [r.pressure for r in wall.reports] == pytest.approx([50, 100, 125, 150, 162.5, 175, 187.5, 200])
    assert wall.tries.count(150.0) == 2 and 175.0 in wall.tries[:6]  # 150 failed once, 175 once


def test_more_halvings_in_a_row_than_allowed_raise_with_the_converged_steps():
    cfg = SolidConfig(first_increment=100.0, max_cuts=2)
    wall = Wall(lambda P: 210.0 if P < 150.0 else 1.0, cfg)  # stiff beyond 150 Pa: 3 cuts do not reach
    with pytest.raises(ConvergenceError, match=r"halvings of the load increment in a row") as err:
        wall.go(500.0, 0.0)
    # 100 (easy: doubled), 300 (9 iterations: kept), then 500, 400 and 350 fail
    assert [r.pressure for r in err.value.partial] == pytest.approx([100.0, 300.0])
    assert wall.tries[-3:] == pytest.approx([500.0, 400.0, 350.0])
    assert wall.P.value == pytest.approx(300.0) and wall.w.x.array[0] == pytest.approx(300.0)


def test_a_stretch_alone_is_one_increment():
    wall = Wall(1e9, SolidConfig())
    wall.go(0.0, 0.25)
    assert len(wall.reports) == 1 and wall.reports[0].stretch == pytest.approx(0.25)


def test_a_later_load_starts_with_the_increment_the_last_one_ended_with():
    cfg = SolidConfig()
    wall = Wall(1e9, cfg)
    wall.go(7.0 * MMHG, 0.0)  # ends with a 3.25 mmHg increment in 3 iterations: 6.5 mmHg next
    wall.go(12.0 * MMHG, 0.0)  # 5 mmHg: one increment
    assert len(wall.reports) == 6 and increments(wall)[-1] == pytest.approx(5.0 * MMHG, rel=1e-12)
    wall.go(20.0 * MMHG, 0.0)  # 8 mmHg: within the 10 mmHg (twice the easy 5 mmHg) it ended with
    assert len(wall.reports) == 7


def test_after_a_halving_the_next_load_starts_with_the_halved_increment():
    cfg = SolidConfig(first_increment=100.0)
    wall = Wall(30.0, cfg)
    wall.go(50.0, 0.0)   # 50 fails, 25 converges in 9 iterations (kept), then 50
    wall.go(100.0, 0.0)  # starts with 25
    assert wall.tries[:3] == pytest.approx([50.0, 25.0, 50.0])
    assert increments(wall) == pytest.approx([25.0] * 4)


def test_a_walk_handed_over_stops_at_the_last_converged_state_with_the_halved_increment():
    """``walk`` with a handover after the first failure: it returns at the last converged fraction of
    the path (hand calculation: radius 30 Pa on a 0 -> 200 Pa path in 50 Pa increments, the first
    fails), the load set back there, the state restored and the next increment halved."""
    from venosus.threed.solid_increments import walk

    wall = Wall(30.0, SolidConfig(first_increment=50.0))

    def apply(t):
        wall.P.value = 200.0 * t

    end = walk(wall, apply, 0.25, told=lambda t, i, s: None, failed=lambda t, i, r: None,
               error=lambda d, s, i, r: "unreachable", handover=lambda cuts: cuts >= 1)
    assert end.done == 0.0 and end.frac == pytest.approx(0.125)
    assert wall.P.value == 0.0 and wall.w.x.array[0] == 0.0 and wall.tries == [50.0]
