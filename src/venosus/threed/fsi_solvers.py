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
* :class:`SolidSolver` (``D = S(tau)``): takes the pressure as the follower load of the lumen surface
  of a generalised-alpha wall (:class:`~venosus.threed.solid_dynamic.AlphaWall`: the elastic tube wall
  or the Eq. 8.12 wall) and gives its interface displacement.

Each ``solve`` starts from the state at the beginning of the step (the protocol's rule): the fluid
restores its velocity levels, face pressures and mesh-motion levels; the solid restores ``u, v, a``.
``save_checkpoint`` returns numpy arrays only (picklable), so a coupled run can be written to disk
and resumed.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from venosus.coupling.interface import Interface
from venosus.threed.fsi_interface import InterfaceNodes

#: the NavierStokes attributes a fluid checkpoint copies (arrays and numbers)
_NS_ARRAYS = ("u_n", "u_k", "p_k", "w_h")
_NS_STATE = ("_u_nm1", "_P_nm1", "_dt_old", "face_pressure", "t", "last_iterations", "_steps_since_G")
_MOTION_STATE = ("_d_prev", "_d_prev2", "_dt_prev", "steps")


class FluidSolver:
    """The flow on a moving mesh as a coupling :class:`~venosus.coupling.solver.Solver`.

    Args:
        fluid: the :class:`NavierStokes` on the fluid mesh.
        motion: its :class:`MeshMotion` (constructed with ``fluid=fluid``).
        nodes_u: the interface's displacement nodes on ``motion.V``.
        nodes_p: the interface's pressure nodes on ``fluid.Q``.
        ends: ``ends(t) -> callable(Q, P3) -> {face: (a, b)}``, the face pressure law of the step
            ending at ``t`` (:meth:`NavierStokes.step`).
    """

    def __init__(self, fluid, motion, nodes_u: InterfaceNodes, nodes_p: InterfaceNodes,
                 ends: Callable[[float], Callable]):
        from dolfinx import fem

        self.fluid, self.motion, self.nodes_u, self.nodes_p, self.ends = fluid, motion, nodes_u, nodes_p, ends
        self._d = fem.Function(motion.V)
        self._start = None
        self._t = None
        self.flow_iterations: list[int] = []   # nonlinear flow iterations of every solve of the step

    def initialise(self) -> None:
        self._start = self.save_checkpoint()

    def output(self) -> Interface:
        return Interface({"pressure": self.nodes_p.gather(self.fluid.p_k.x.array)})

    def initialise_step(self, t: float) -> None:
        self._t = float(t)
        self._start = self.save_checkpoint()
        self.flow_iterations = []

    def solve(self, x: Interface) -> Interface:
        self._restore(self._start, reassemble=False)  # the move below re-assembles
        dt = self._t - self.fluid.t
        self._d.x.array[:] = 0.0
        self.nodes_u.scatter(x["displacement"], self._d.x.array)
        self.motion.move(self._d, dt)
        self.flow_iterations.append(self.fluid.step(self.ends(self._t), dt))
        return self.output()

    def finalise_step(self) -> None:
        """The state of the last solve is the step's solution: nothing to do."""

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
        if moved and reassemble:
            ns.mesh_moved()

    def finalise(self) -> None:
        """Nothing to release (the solvers' PETSc objects go with them)."""


class SolidSolver:
    """A generalised-alpha wall as a coupling :class:`~venosus.coupling.solver.Solver`.

    Args:
        wall: an :class:`~venosus.threed.solid_dynamic.AlphaWall` (``ElasticWall``, ``DynamicWall``).
        nodes_u: the interface's displacement nodes on ``wall.V``.
        nodes_p: the interface's pressure nodes on ``wall.Q``.
    """

    def __init__(self, wall, nodes_u: InterfaceNodes, nodes_p: InterfaceNodes):
        from dolfinx import fem

        self.wall, self.nodes_u, self.nodes_p = wall, nodes_u, nodes_p
        self._P = fem.Function(wall.Q)
        self._start = None
        self._t = None
        self.newton_iterations: list[int] = []

    def initialise(self) -> None:
        self._start = self.wall.checkpoint()

    def output(self) -> Interface:
        return Interface({"displacement": self.nodes_u.gather(self.wall.u_n.x.array)})

    def initialise_step(self, t: float) -> None:
        self._t = float(t)
        self._start = self.wall.checkpoint()
        self.newton_iterations = []

    def solve(self, y: Interface) -> Interface:
        self.wall.restore(self._start)
        self._P.x.array[:] = 0.0
        self.nodes_p.scatter(y["pressure"], self._P.x.array)
        report = self.wall.step(self._t - self.wall.t, self._P)
        self.newton_iterations.append(report.iterations)
        return self.output()

    def finalise_step(self) -> None:
        """The state of the last solve is the step's solution: nothing to do."""

    def save_checkpoint(self):
        return self.wall.checkpoint()

    def restore_checkpoint(self, state) -> None:
        self.wall.restore(state)

    def finalise(self) -> None:
        """Nothing to release."""
