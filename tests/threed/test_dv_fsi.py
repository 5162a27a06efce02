"""The compliant bifurcation's measurements and run pieces (venosus.threed.dv_fsi, dv_fsi_run).

References: closed forms (the diameter of a cylinder of nodes under a uniform radial displacement; the
DPI of a sinusoidal diameter, Eq. 8.9) and hand-built histories. The coupled run of the bifurcation
itself is the slow test at the end (a restart: 4 steps = 2 + 2 steps)."""

import math

import numpy as np
import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402,F401  (before dolfinx)

pytest.importorskip("dolfinx")

from venosus.errors import InputError  # noqa: E402
from venosus.threed.dv_fsi import MIN_DIAMETER_NODES, SectionDiameter  # noqa: E402
from venosus.threed.dv_fsi_run import dpi_columns  # noqa: E402


def _cylinder(R, n_theta=24, zs=(-0.2e-3, 0.0, 0.2e-3)):
    th = np.linspace(0, 2 * np.pi, n_theta, endpoint=False)
    return np.array([[R * math.cos(t), R * math.sin(t), z] for z in zs for t in th])


def test_the_diameter_of_a_cylinder_follows_a_uniform_radial_displacement():
    R, delta = 1.0e-3, 3.0e-5
    X = _cylinder(R)
    # a far ring (another vessel) that must not count: outside 1.5 R
    X = np.vstack([X, _cylinder(2.0 * R, zs=(0.0,))])
    s = SectionDiameter("DVin_0", X, (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), R)
    assert s.reference == pytest.approx(2 * R, rel=1e-12)
    er = np.zeros_like(X)
    r = np.hypot(X[:, 0], X[:, 1])
    er[:, 0], er[:, 1] = X[:, 0] / r, X[:, 1] / r
    # a uniform axial shift changes nothing; the radial displacement adds 2 delta
    d = delta * er + np.array([0.0, 0.0, 1e-4])
    assert s.diameter(d) == pytest.approx(2 * (R + delta), rel=1e-12)


def test_a_vessel_that_moves_sideways_keeps_its_diameter():
    """The ring's in-plane translation is not a widening: a shift of 1.5 R (the DV inlet of dv unload's
    wall moves 1.4-1.6 mm with the junction) leaves the diameter at 2 R, and with a radial displacement
    the diameter is 2 (R + delta), as without the shift. About the fixed axis the shifted ring would read
    twice the mean of |R e_r + s| over the ring (3.34 R here, computed below)."""
    R, delta = 1.0e-3, 3.0e-5
    X = _cylinder(R, n_theta=48)
    s = SectionDiameter("DVin_0", X, (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), R)
    shift = np.array([0.0, -1.5 * R, 0.0])
    assert s.diameter(np.tile(shift, (len(X), 1))) == pytest.approx(2 * R, rel=1e-12)
    r = np.hypot(X[:, 0], X[:, 1])
    er = np.column_stack([X[:, 0] / r, X[:, 1] / r, np.zeros(len(X))])
    assert s.diameter(delta * er + shift) == pytest.approx(2 * (R + delta), rel=1e-12)
    # and the section's own motion (the insertion point of the Delta L calibration) is the shift
    # (the radial part cancels over the ring), plus any axial part
    axial = np.array([0.0, 0.0, 2e-5])
    assert np.allclose(s.shift(delta * er + shift + axial), shift + axial, rtol=0, atol=1e-15)
    # what the fixed axis would read: 2 mean |R e_r + s|, the mean over the 48 ring angles
    th = np.linspace(0, 2 * np.pi, 48, endpoint=False)
    fixed = 2 * np.mean(np.hypot(R * np.cos(th), R * np.sin(th) - 1.5 * R))
    assert fixed > 3.3 * R and abs(s.diameter(np.tile(shift, (len(X), 1))) - fixed) > R


def test_a_section_without_enough_wall_nodes_is_a_one_line_error():
    R = 1.0e-3
    X = _cylinder(R, n_theta=MIN_DIAMETER_NODES - 1, zs=(0.0,))
    with pytest.raises(InputError, match="section DVout: 7 interface nodes"):
        SectionDiameter("DVout", X, (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), R)


def test_dpi_of_a_sinusoidal_diameter_is_eq_8_9():
    T, a, D0 = 0.43, 0.04, 2.0
    t = np.linspace(0.0, 2 * T, 2 * 86 + 1)
    hist = {"t_s": list(t)}
    for k, amp in (("DVin_0", a), ("DVin_1", 2 * a), ("DVin_2", 3 * a), ("DVout", a)):
        hist[f"D_{k}_mm"] = list(D0 * (1 + amp * np.sin(2 * np.pi * t / T)))
    out = dpi_columns(hist, last_start=87)  # the last cycle: rows 86..172
    exact = lambda amp: (1 + amp) / (1 - amp) - 1  # max D / min D - 1
    assert out["DPI_DVout"] == pytest.approx(exact(a), rel=1e-4)
    assert out["DPI_DVin"] == pytest.approx(np.mean([exact(a), exact(2 * a), exact(3 * a)]), rel=1e-4)


@pytest.mark.slow
def test_the_bifurcation_restarts_4_steps_equal_2_plus_2(tmp_path):
    """``venosus dv fsi`` on case 2, grid 1: 4 steps in one run, and 2 steps, then ``--resume`` to 4 from
    the checkpoint, give the same history. Not bit for bit: the resumed run starts a fresh LU where the
    uninterrupted one reuses its lagged factorisation, so their GMRES solves differ at their own
    tolerance (1e-8), the flow's Newton iterations stop at slightly different points (tolerance 1e-5)
    and the coupling at a relative residual of 1e-3. So the two histories must agree to the coupling
    tolerance times each column's change per step (measured at steps 3-4: Q_IUV, P_IUV and Vmax on
    DVin_0 differ by 2e-7, 1e-5 and 6e-5 of it), and their coupling iterations per step by at most one; a state
    missing from the checkpoint shows at the size of a step's change itself (Q_IUV grows 50-300 % per
    step here). The coupling converged in every step, and the summary of a truncated run holds the counts
    but no Table 8.4 columns. About 5 minutes (8 with another job)."""
    import csv

    from venosus.cli import main

    common = ["dv", "fsi", "--case", "2", "--grid", "1", "--uncalibrated"]
    assert main([*common, "--steps", "4", "--out", str(tmp_path / "a")]) == 0
    assert main([*common, "--steps", "2", "--checkpoint-every", "2", "--out", str(tmp_path / "b")]) == 0
    assert main([*common, "--steps", "4", "--checkpoint-every", "2", "--resume", "--out", str(tmp_path / "b")]) == 0

    def rows(name):
        with open(tmp_path / name / "history.csv") as fh:
            r = list(csv.DictReader(fh))
        return r

    a, b = rows("a"), rows("b")
    assert len(a) == len(b) == 4
    for key in ("Q_IUV_ml_min", "P_IUV_mmHg", "Q_DV_ml_min", "D_DVin_0_mm", "D_DVout_mm", "DVin_0_Vmax"):
        x, y = (np.array([float(r[key]) for r in rows_]) for rows_ in (a, b))
        per_step = np.abs(np.diff(x)).max()  # the column's largest change from one step to the next
        assert np.abs(x - y).max() <= 1e-3 * per_step, (key, np.abs(x - y).max() / per_step)
    import json

    s = json.loads((tmp_path / "b" / "summary.json").read_text())
    s_a = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert all(abs(i - j) <= 1 for i, j in zip(s["coupling_iterations_per_step"], s_a["coupling_iterations_per_step"]))
    assert s["status"] == "ok" and s["steps"] == 4 and s["truncated"] and "h_DVin" not in s
    assert all(1 <= n <= 50 for n in s["coupling_iterations_per_step"])


class _Fakes:
    """Just enough of a DVFSI for dv_fsi_run.run: a coupled solver that fails at step ``fail_at``."""

    def __init__(self, fail_at):
        from types import SimpleNamespace as NS

        from venosus.coupling.coupled import StepRecord
        from venosus.errors import ConvergenceError

        class Comm:
            rank, size = 0, 1

            def Barrier(self):
                pass

            def allgather(self, x):
                return [x]

        class Coupled:
            n, time, x = 0, 0.0, {"displacement": np.zeros((1, 3))}

            def initialise(self, solvers=True):
                self.solvers = solvers

            def step(self):
                if self.n + 1 == fail_at:
                    raise ConvergenceError("coupling step 3: 50 iterations, residual 1e-6", iterations=50,
                                           residual=1e-6)
                self.n += 1
                ns.t = self.n * 0.005
                return StepRecord(step=self.n, time=ns.t, converged=True, iterations=4, residual=1e-9,
                                  residuals=(1e-6, 1e-9))

            def save_checkpoint(self):
                return {"n": self.n}

            def restore_checkpoint(self, state):
                self.n = state["n"]
                ns.t = self.n * 0.005

        class Sampler:
            def measure(self, u):
                return {"Q": 1e-6, "A": 1e-6, "Vmax": 2.0, "Vmean": 1.0, "h": 0.5}

            def normal_velocity(self, u):
                return np.zeros(3)

        class Motion:
            inside = False  # the mesh at its reference coordinates

            def reference(self):
                import contextlib

                @contextlib.contextmanager
                def ctx():
                    Motion.inside = True
                    try:
                        yield
                    finally:
                        Motion.inside = False
                return ctx()

        # a face flow on the reference mesh is half the current one (the inflated faces are wider)
        ns = NS(t=0.0, linear_iterations=3, face_pressure={"IUV": 600.0, "DV": 500.0, "LPV": 500.0}, u_n=None,
                flow=lambda k: 0.5e-6 if Motion.inside else 1e-6)
        self.comm, self.coupled, self.ns, self.motion = Comm(), Coupled(), ns, Motion()
        self.samplers = {k: Sampler() for k in ("DVin_0", "DVin_1", "DVin_2", "DVout", "IUV", "LPV")}
        self.diameters = {"DVin_0": None}
        self.wall = NS(reports=[], jacobians=1, rescued=[0.01], tries={"first": 2, "retry": 0, "full Newton": 1}, rho_inf=0.9)
        self.delta_l_mm = {"IUV": 1.6, "DV": 1.2, "LPV": 0.6}
        self.fluid = NS(solve=lambda x: x, flow_iterations=[3, 2])
        self.solid = NS(solve=lambda x: x)
        self.ecfg = NS(period=0.43, Q0_ml_min=96.7)
        self.dofs = {"fluid": 1, "solid": 1, "interface_displacement_nodes": 1}
        self.facts, self.t_setup, self.ends = {"cells": 1}, 0.0, {}
        self.start_fails = False

    def diameter_columns(self, x):
        return {"D_DVin_0_mm": 1.6}

    def quasi_static(self, start, log=None):
        from venosus.errors import ConvergenceError

        if self.start_fails:
            raise ConvergenceError("quasi-static start: the interface still changed by 2.00e-02 of its norm after "
                                   "10 steps at full load", iterations=18, residual=0.02)
        return {"converged": True, "iterations": 9, "residual": 5e-5, "seconds": 1.0,
                "face_pressures_mmHg": {"IUV": 9.8}, "diameters_mm": {"DVin_0": 3.3}}


def test_a_failed_step_keeps_the_steps_done_and_says_so(tmp_path, monkeypatch):
    from venosus.errors import ConvergenceError
    from venosus.threed import dv_fsi_run
    from venosus.threed.cfd import CFDConfig

    monkeypatch.setattr(dv_fsi_run, "_write_wall", lambda model, path, done: None)
    cfg = CFDConfig(case=2, grid=1, max_steps=6)
    with pytest.raises(ConvergenceError, match=r"failed at step 3 of 6: coupling step 3.*the 2 steps done are in"):
        dv_fsi_run.run(_Fakes(fail_at=3), cfg, tmp_path, checkpoint_every=0, log=lambda m: None)
    import csv
    import json

    rows = list(csv.DictReader(open(tmp_path / "history.csv")))
    assert [float(r["t_s"]) for r in rows] == [0.005, 0.01]
    assert [int(r["coupling_iterations"]) for r in rows] == [4, 4]
    # the face flows are measured on the current mesh (1e-6 m^3/s = 60 ml/min), not the reference one
    assert [float(r["Q_DV_ml_min"]) for r in rows] == pytest.approx([60.0, 60.0], rel=1e-9)
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["status"] == "failed" and not s["converged"] and s["steps"] == 2 and "coupling step 3" in s["error"]
    # the wall solves that full Newton rescued (the stand-in wall says one, ending at 10 ms)
    assert s["timing"]["solid_rescues"] == 1 and s["timing"]["solid_rescued_t_s"] == [0.01]
    assert s["timing"]["solid_tries"] == {"first": 2, "retry": 0, "full Newton": 1}
    assert s["wall"]["delta_L_mm"] == {"IUV": 1.6, "DV": 1.2, "LPV": 0.6}


def test_a_quasi_static_start_runs_before_the_steps_and_is_reported(tmp_path, monkeypatch):
    import json

    from venosus.coupling.quasi_static import QuasiStatic
    from venosus.errors import ConvergenceError
    from venosus.threed import dv_fsi_run
    from venosus.threed.cfd import CFDConfig

    monkeypatch.setattr(dv_fsi_run, "_write_wall", lambda model, path, done: None)
    cfg = CFDConfig(case=2, grid=1, max_steps=6, t_ramp=0.0)
    model = _Fakes(fail_at=3)
    (tmp_path / "a").mkdir()
    with pytest.raises(ConvergenceError):
        dv_fsi_run.run(model, cfg, tmp_path / "a", checkpoint_every=0, start=QuasiStatic(), log=lambda m: None)
    assert model.coupled.solvers is False  # the time steps start from the started solvers, not from rest
    s = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert s["start"] == "quasi-static" and s["initialisation"]["iterations"] == 9 and s["steps"] == 2
    # a start that fails: no step runs, summary.json says so, the message names the file
    model = _Fakes(fail_at=99)
    model.start_fails = True
    (tmp_path / "b").mkdir()
    with pytest.raises(ConvergenceError, match=r"after 10 steps at full load; no time step ran: .*summary.json"):
        dv_fsi_run.run(model, cfg, tmp_path / "b", checkpoint_every=0, start=QuasiStatic(), log=lambda m: None)
    s = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert s["status"] == "failed" and s["steps"] == 0 and s["initialisation"] == {
        "converged": False, "iterations": 18, "residual": 0.02}


def test_the_quasi_static_starts_state_is_checkpointed_and_a_resume_reports_it(tmp_path, monkeypatch):
    """The start took the longest (30 min for the unloaded bifurcation): its state is written to
    checkpoint/ before the first step, so a run that fails at step 3 (no other checkpoint: every 10
    steps) resumes from it, runs all six steps and reports the start's initialisation and the wall solves
    of both processes."""
    import json

    from venosus.coupling.quasi_static import QuasiStatic
    from venosus.errors import ConvergenceError
    from venosus.threed import dv_fsi_run
    from venosus.threed.cfd import CFDConfig

    monkeypatch.setattr(dv_fsi_run, "_write_wall", lambda model, path, done: None)
    cfg = CFDConfig(case=2, grid=1, max_steps=6, t_ramp=0.0)
    with pytest.raises(ConvergenceError):
        dv_fsi_run.run(_Fakes(fail_at=3), cfg, tmp_path, checkpoint_every=10, start=QuasiStatic(),
                       log=lambda m: None)
    assert (tmp_path / "checkpoint").is_dir()
    model = _Fakes(fail_at=99)
    told = []
    dv_fsi_run.run(model, cfg, tmp_path, checkpoint_every=10, resume=True, log=told.append)
    assert any("resumed after step 0" in m for m in told)
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["status"] == "ok" and s["steps"] == 6 and s["initialisation"]["iterations"] == 9
    # the wall's record counts both processes: each stand-in wall reports 2 first tries and one rescue
    # by full Newton ending at 10 ms, so the resumed run's summary has 4 and 2, at the one time
    assert s["timing"]["solid_tries"] == {"first": 4, "retry": 0, "full Newton": 2}
    assert s["timing"]["solid_rescues"] == 2 and s["timing"]["solid_rescued_t_s"] == [0.01]
