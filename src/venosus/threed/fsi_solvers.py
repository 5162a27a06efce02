"""The DOLFINx fluid and solid behind the coupling protocol of :mod:`venosus.coupling.solver`.

Dirichlet-Neumann partitioning (Sec. 3.2.3, Eqs. 3.18-3.19), interface data replicated on every
rank in the canonical node order of :mod:`venosus.threed.fsi_interface`:

* :class:`FluidSolver` (``tau = F(D)``): takes ``{"displacement": (n_u, 3)}`` (m, total from the
  reference configuration, at the interface's P2 nodes), moves the fluid mesh to its harmonic
  extension (:class:`~venosus.threed.mesh_motion.MeshMotion`, which also sets the grid velocity and
  the wall velocity of the no-slip condition), solves the flow step
  (:class:`~venosus.threed.fluid.NavierStokes`) and gives ``{"pressure": (n_p,)}`` (Pa, at the
  interface's P1 nodes). The load on the wall is the fluid pressure; the viscous traction, about
  ``mu U / R ~ 1e-3`` of it in the flexible tube, is left out.
* the fluid's end faces follow a *face law*: :class:`PrescribedPressures` (the flexible tube: a
  pressure per face as a function of time) or :class:`LumpedFaces` (the lumped blocks of
  :class:`venosus.threed.coupling.LumpedEnd` on the faces, Eqs. 8.17-8.18: coupled implicitly in
  every flow iteration with the current face area ``A**`` and mean pressure ``P*``, their states
  advanced once per time step with the converged flow, as in the Appendix / Fig. 8.6);
* :class:`SolidSolver` (``D = S(tau)``): takes the pressure as the follower load of the lumen surface
  of a generalised-alpha wall (:class:`~venosus.threed.solid_alpha.AlphaWall`: the elastic tube wall
  or the Eq. 8.12 wall) and gives its interface displacement.

Each ``solve`` starts from the state at the beginning of the step (the protocol's rule): the fluid
restores its velocity levels, face pressures and mesh-motion levels; the solid restores ``u, v, a``.
``save_checkpoint`` returns numpy arrays only (picklable), so a coupled run can be written to disk
and resumed.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from venosus.coupling.interface import Interface
from venosus.threed.fsi_interface import InterfaceNodes

if TYPE_CHECKING:  # the DOLFINx classes, for the annotations only (no import at run time)
    from venosus.threed.fluid import NavierStokes
    from venosus.threed.mesh_motion import MeshMotion
    from venosus.threed.solid_alpha import AlphaWall

#: the NavierStokes attributes a fluid checkpoint copies (arrays and numbers)
_NS_ARRAYS = ("u_n", "u_k", "p_k", "w_h")
_NS_STATE = ("_u_nm1", "_P_nm1", "_p_nm1", "_dt_old", "face_pressure", "t", "last_iterations", "_steps_since_G")
_MOTION_STATE = ("_d_prev", "_d_prev2", "_dt_prev", "steps")


class PrescribedPressures:
    """A face law of given pressures: ``pressures`` maps face name -> ``p(t)`` (Pa); no state."""

    def __init__(self, pressures: dict[str, Callable[[float], float]]):
        self.pressures = dict(pressures)

    def coefficients(self, t: float, dt: float, fluid) -> Callable:
        values = {k: (float(p(t)), 0.0) for k, p in self.pressures.items()}
        return lambda Q, P3: values

    def accept(self, t: float, dt: float, fluid) -> None:
        """Nothing to advance."""

    def checkpoint(self) -> None:
        return None

    def restore(self, state) -> None:
        """Nothing to restore."""


class LumpedFaces:
    """A face law of lumped blocks: ``ends`` maps face name -> :class:`venosus.threed.coupling.LumpedEnd`.

    ``coefficients`` gives ``P = a + b Q`` at the new level from the latest ``P*`` and the face's
    current area ``A**`` (:meth:`NavierStokes.area`, re-assembled when the mesh moves); ``accept``
    advances each block with the converged outward flow."""

    def __init__(self, ends: dict):
        self.ends = dict(ends)

    def coefficients(self, t: float, dt: float, fluid) -> Callable:
        return lambda Q, P3: {k: e.coefficients(t, dt, P3[k], fluid.area(k)) for k, e in self.ends.items()}

    def accept(self, t: float, dt: float, fluid) -> None:
        for k, e in self.ends.items():
            e.accept(fluid.flow(k), t, dt, fluid.mean_pressure(k), fluid.area(k))

    def checkpoint(self) -> dict:
        return {k: e.state for k, e in self.ends.items()}  # the states are frozen dataclasses

    def restore(self, state: dict) -> None:
        for k, e in self.ends.items():
            e.state = state[k]


class FluidSolver:
    """The flow on a moving mesh as a coupling :class:`~venosus.coupling.solver.Solver`.

    Args:
        fluid: the :class:`NavierStokes` on the fluid mesh.
        motion: its :class:`MeshMotion` (constructed with ``fluid=fluid``).
        nodes_u: the interface's displacement nodes on ``motion.V``.
        nodes_p: the interface's pressure nodes on ``fluid.Q``.
        law: the face law of the end faces (:class:`PrescribedPressures`, :class:`LumpedFaces`).
    """

    def __init__(self, fluid: NavierStokes, motion: MeshMotion, nodes_u: InterfaceNodes,
                 nodes_p: InterfaceNodes, law: PrescribedPressures | LumpedFaces):
        from dolfinx import fem

        self.fluid, self.motion, self.nodes_u, self.nodes_p, self.law = fluid, motion, nodes_u, nodes_p, law
        self._d = fem.Function(motion.V)
        self._start = None
        self._t = None
        self.flow_iterations: list[int] = []   # nonlinear flow iterations of every solve of the step
        self._guess = None                     # (velocity, face pressures) of the step's last solve
        #: steps of a quasi-static start: the mesh takes the wall's shape, its velocity is not a flow
        #: (the steady state's mass balance; :meth:`venosus.threed.dv_fsi.DVFSI.quasi_static`)
        self.still_mesh = False

    def initialise(self) -> None:
        self._start = self.save_checkpoint()

    def output(self) -> Interface:
        return Interface({"pressure": self.nodes_p.gather(self.fluid.p_k.x.array)})

    def initialise_step(self, t: float) -> None:
        self._t = float(t)
        self._start = self.save_checkpoint()
        self.flow_iterations = []
        self._guess = None

    def solve(self, x: Interface) -> Interface:
        """The flow of the step on the mesh of ``x``; after the step's first solve the flow iteration
        starts from the previous solve's velocity and face pressures (the same answer to the flow's
        tolerance, in fewer iterations: the iterates of a step differ little)."""
        self._restore(self._start, reassemble=False)  # the move below re-assembles
        dt = self._t - self.fluid.t
        self._d.x.array[:] = 0.0
        self.nodes_u.scatter(x["displacement"], self._d.x.array)
        self.motion.move(self._d, dt)
        ns = self.fluid
        if self.still_mesh:
            self._zero_grid_velocity()
        self.flow_iterations.append(ns.step(self.law.coefficients(self._t, dt, ns), dt, guess=self._guess))
        self._guess = (ns.u_n.x.array.copy(), np.array([ns.face_pressure[k] for k in ns.faces], dtype=float))
        return self.output()

    def finalise_step(self) -> None:
        """The last solve is the step's solution: advance the face law's states with its flows."""
        self.law.accept(self._t, self._t - self._start["ns.t"], self.fluid)

    def rest_at(self, t: float) -> None:
        """Continue in time from the current flow and mesh at ``t`` (after a quasi-static start): the
        clock at ``t``, the grid velocity zero, the next step backward Euler (no earlier level)."""
        ns, mo = self.fluid, self.motion
        ns.t = float(t)
        ns._u_nm1, ns._P_nm1, ns._p_nm1, ns._dt_old = None, None, None, None
        mo._d_prev2, mo._dt_prev = None, None
        self._zero_grid_velocity()

    def _zero_grid_velocity(self) -> None:
        for f in (self.motion.u_g, self.fluid.u_g, self.fluid.u_wall):
            f.x.array[:] = 0.0

    def save_checkpoint(self) -> dict:
        ns, mo = self.fluid, self.motion
        state = {f"ns.{k}": getattr(ns, k).x.array.copy() for k in _NS_ARRAYS}
        for k in _NS_STATE:
            v = getattr(ns, k)
            state[f"ns.{k}"] = v.copy() if isinstance(v, (np.ndarray, dict)) else v
        for k in _MOTION_STATE:
            v = getattr(mo, k)
            state[f"mo.{k}"] = v.copy() if isinstance(v, np.ndarray) else v
        state["mo.x"] = mo.mesh.geometry.x.copy()
        state["mo.d"] = mo.d.x.array.copy()
        state["mo.u_g"] = mo.u_g.x.array.copy()
        state["ns.u_g"] = ns.u_g.x.array.copy()
        state["ns.u_wall"] = ns.u_wall.x.array.copy()
        state["ns.lifting"] = ns.lifting
        state["ns.dt"] = float(ns.k_dt.value)
        state["law"] = self.law.checkpoint()
        return state

    def restore_checkpoint(self, state: dict) -> None:
        self._restore(state, reassemble=True)

    def _restore(self, state: dict, reassemble: bool) -> None:
        ns, mo = self.fluid, self.motion
        for k in _NS_ARRAYS:
            getattr(ns, k).x.array[:] = state[f"ns.{k}"]
        for k in _NS_STATE:
            v = state[f"ns.{k}"]
            setattr(ns, k, v.copy() if isinstance(v, (np.ndarray, dict)) else v)
        for k in _MOTION_STATE:
            v = state[f"mo.{k}"]
            setattr(mo, k, v.copy() if isinstance(v, np.ndarray) else v)
        moved = not np.array_equal(mo.mesh.geometry.x, state["mo.x"])
        mo.mesh.geometry.x[:] = state["mo.x"]
        mo.d.x.array[:] = state["mo.d"]
        mo.u_g.x.array[:] = state["mo.u_g"]
        ns.u_g.x.array[:] = state["ns.u_g"]
        ns.u_wall.x.array[:] = state["ns.u_wall"]
        ns.lifting = state["ns.lifting"]
        ns.k_dt.value = state["ns.dt"]
        self.law.restore(state["law"])
        if moved and reassemble:
            ns.mesh_moved()

    def finalise(self) -> None:
        """Nothing to release (the solvers' PETSc objects go with them)."""


class SolidSolver:
    """A generalised-alpha wall as a coupling :class:`~venosus.coupling.solver.Solver`.

    Args:
        wall: an :class:`~venosus.threed.solid_alpha.AlphaWall` (``ElasticWall``, ``DynamicWall``).
        nodes_u: the interface's displacement nodes on ``wall.V``.
        nodes_p: the interface's pressure nodes on ``wall.Q``.
    """

    def __init__(self, wall: AlphaWall, nodes_u: InterfaceNodes, nodes_p: InterfaceNodes):
        from dolfinx import fem

        self.wall, self.nodes_u, self.nodes_p = wall, nodes_u, nodes_p
        self._P = fem.Function(wall.Q)
        self._start = None
        self._t = None
        self._warm = None
        self.newton_iterations: list[int] = []

    def initialise(self) -> None:
        self._start = self.wall.checkpoint()

    def output(self) -> Interface:
        return Interface({"displacement": self.nodes_u.gather(self.wall.u_n.x.array)})

    def initialise_step(self, t: float) -> None:
        self._t = float(t)
        self._start = self.wall.checkpoint()
        self.newton_iterations = []
        self._warm = None  # the mixed solution of the step's last solve: the next one starts from it

    def rest_at(self, t: float) -> None:
        """Continue in time from the current wall at ``t`` (after a quasi-static start: in equilibrium,
        so at rest): the clock at ``t``, velocity and acceleration zero."""
        self.wall.t = float(t)
        self.wall.v_n.x.array[:] = 0.0
        self.wall.a_n.x.array[:] = 0.0

    def solve(self, y: Interface) -> Interface:
        self.wall.restore(self._start)
        self._P.x.array[:] = 0.0
        self.nodes_p.scatter(y["pressure"], self._P.x.array)
        report = self.wall.step(self._t - self.wall.t, self._P, start=self._warm)
        self._warm = self.wall.w.x.array.copy()
        self.newton_iterations.append(report.iterations)
        return self.output()

    def finalise_step(self) -> None:
        """The state of the last solve is the step's solution: nothing to do."""

    def save_checkpoint(self):
        return self.wall.checkpoint()

    def restore_checkpoint(self, state) -> None:
        self.wall.restore(state)
        self._warm = None

    def finalise(self) -> None:
        """Nothing to release."""


def time_solves(solvers: dict, timers: dict) -> None:
    """Wrap each ``solvers[name].solve`` so that its wall time adds up in ``timers[name]`` (s)."""
    import time

    for name, solver in solvers.items():
        timers.setdefault(name, 0.0)
        solve = solver.solve

        def call(x, solve=solve, name=name):
            t0 = time.perf_counter()
            try:
                return solve(x)
            finally:
                timers[name] += time.perf_counter() - t0
        solver.solve = call


class StaticSolidSolver(SolidSolver):
    """The wall in static equilibrium with each interface pressure field (a quasi-static start's solid:
    :meth:`venosus.threed.dv_fsi.DVFSI.quasi_static`): the :class:`~venosus.threed.solid.StaticWall`
    under the wall's P1 load (:meth:`StaticWall.load_field`: full Newton with halved load increments;
    the dynamic wall's Newton without inertia fails from the stretched state), its state copied into
    the dynamic wall after each step, so that the time steps start from it at rest."""

    def __init__(self, wall, nodes_u: InterfaceNodes, nodes_p: InterfaceNodes):
        super().__init__(wall, nodes_u, nodes_p)
        self.static = wall.static

    def solve(self, y: Interface) -> Interface:
        """The equilibrium under the pressure ``y``; Newton starts from the previous solve's state (a
        hyperelastic static wall has no history: the same answer to the Newton tolerance as from the
        step's start, from a much nearer point)."""
        st = self.static
        self._P.x.array[:] = 0.0
        self.nodes_p.scatter(y["pressure"], self._P.x.array)
        n0 = len(st.reports)
        st.load_field(self._P)
        self.newton_iterations.append(sum(r.iterations for r in st.reports[n0:]))
        self._copy()
        return self.output()

    def _copy(self) -> None:
        """The static state into the dynamic wall (at rest, under the same load)."""
        wall, st = self.wall, self.static
        wall.w.x.array[:] = st.w.x.array
        wall.u_n.x.array[:] = wall.w.x.array[wall._umap]
        wall.v_n.x.array[:] = 0.0
        wall.a_n.x.array[:] = 0.0
        wall.P_n.x.array[:] = self._P.x.array
        wall.P_new.x.array[:] = self._P.x.array

    def finalise_step(self) -> None:
        """The last solve is the step's (its state is already in the dynamic wall)."""
