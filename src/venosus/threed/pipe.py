"""Verification in a straight tube: steady Poiseuille and Womersley flow with a lumped outlet.

The tube (radius R, length L, along +x) is driven by a prescribed inlet pressure ``P_in(t)`` and
ends in a lumped :class:`venosus.lumped.Resistance` ``R_out`` to zero pressure, coupled every
nonlinear iteration exactly as the bifurcation's ends are. Because both the tube and the resistance
are linear, the coupled problem has closed-form solutions:

* steady: ``Q = P_in / (R_HP + R_out)`` with ``R_HP = 8 mu L / (pi R^4)`` (Hagen-Poiseuille), ``h = 1/2``;
* Womersley, ``P_in = P0 + P1 sin(w t)``: per harmonic ``Q = P_in / (Z(w) + R_out)`` with the tube
  impedance ``Z = L / G``, ``G = pi R^2 / (i w rho) (1 - 2 J1(L)/(L J0(L)))``, ``L = i^{3/2} alpha``,
  and the centreline velocity ``(dp / L)/(i w rho) (1 - 1/J0(L))``, which give h(t) (Eq. 8.4).

``dp`` is the pressure drop along the tube, ``P_in - P_out`` (face means, Eq. 8.18).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import jv

from venosus.units import ML_PER_MIN

#: facet tags of the tube mesh (the bifurcation's inlet, outlet and wall numbers, venosus.threed.mesh.TAGS)
TAG_IN, TAG_OUT, TAG_WALL = 1, 2, 4


@dataclass(frozen=True)
class PipeCase:
    R: float = 1.5e-3          # m
    L: float = 10e-3           # m
    h: float = 0.5e-3          # mesh size, m
    P_in: float = 20.0         # Pa (steady part)
    P1: float = 10.0           # Pa (oscillating amplitude, Womersley)
    period: float = 0.43       # s (Fig. 8.7)
    rho: float = 1060.0
    mu: float = 4.0e-3

    @property
    def R_hp(self) -> float:
        return 8 * self.mu * self.L / (np.pi * self.R**4)

    @property
    def R_out(self) -> float:
        """Lumped outlet resistance: equal to the tube's, so P_out = P_in / 2 in steady flow."""
        return self.R_hp

    @property
    def omega(self) -> float:
        return 2 * np.pi / self.period

    @property
    def alpha(self) -> float:
        return self.R * np.sqrt(self.omega * self.rho / self.mu)


def pipe_mesh(comm, case: PipeCase, order: int = 2):
    """Second-order tetrahedral mesh of the tube, facets tagged inlet 1, outlet 2, wall 4."""
    import gmsh

    from venosus.threed.mesh import to_dolfinx

    gmsh.initialize(interruptible=False)
    try:
        if comm.rank == 0:
            gmsh.option.setNumber("General.Terminal", 0)
            mm = 1e3
            v = gmsh.model.occ.addCylinder(0, 0, 0, case.L * mm, 0, 0, case.R * mm)
            gmsh.model.occ.synchronize()
            for _, s in gmsh.model.getBoundary([(3, v)], oriented=False):
                x = gmsh.model.occ.getCenterOfMass(2, s)[0]
                tag = TAG_IN if abs(x) < 1e-6 else TAG_OUT if abs(x - case.L * mm) < 1e-6 else TAG_WALL
                gmsh.model.addPhysicalGroup(2, [s], tag)
            gmsh.model.addPhysicalGroup(3, [v], 1)
            gmsh.option.setNumber("Mesh.MeshSizeMax", case.h * mm)
            gmsh.option.setNumber("Mesh.MeshSizeMin", case.h * mm)
            gmsh.model.mesh.generate(3)
            gmsh.model.mesh.setOrder(order)
        return to_dolfinx(comm)
    finally:
        gmsh.finalize()


def womersley(case: PipeCase, t):
    """Exact periodic (Q, centreline velocity, dp) for P_in = P0 + P1 sin(w t)."""
    t = np.asarray(t, float)
    w, R = case.omega, case.R
    lam = case.alpha * np.exp(3j * np.pi / 4)
    G = np.pi * R**2 / (1j * w * case.rho) * (1 - 2 * jv(1, lam) / (lam * jv(0, lam)))
    Z = case.L / G
    P1 = -1j * case.P1                       # P1 sin(wt) = Re(-i P1 e^{iwt})
    q1 = P1 / (Z + case.R_out)
    dp1 = P1 - case.R_out * q1
    u1 = dp1 / case.L / (1j * w * case.rho) * (1 - 1 / jv(0, lam))
    q0 = case.P_in / (case.R_hp + case.R_out)
    dp0 = case.P_in - case.R_out * q0
    u0 = dp0 * R**2 / (4 * case.mu * case.L)
    e = np.exp(1j * w * t)
    return q0 + np.real(q1 * e), u0 + np.real(u1 * e), dp0 + np.real(dp1 * e)


def womersley_profile(case: PipeCase, r, t):
    """Exact axial velocity u(r, t) (m/s)."""
    w, R = case.omega, case.R
    lam = case.alpha * np.exp(3j * np.pi / 4)
    G = np.pi * R**2 / (1j * w * case.rho) * (1 - 2 * jv(1, lam) / (lam * jv(0, lam)))
    P1 = -1j * case.P1
    q1 = P1 / (case.L / G + case.R_out)
    dp1 = P1 - case.R_out * q1
    q0 = case.P_in / (case.R_hp + case.R_out)
    dp0 = case.P_in - case.R_out * q0
    u0 = dp0 / (4 * case.mu * case.L) * (R**2 - r**2)
    u1 = dp1 / case.L / (1j * w * case.rho) * (1 - jv(0, lam * r / R) / jv(0, lam))
    return u0 + np.real(u1 * np.exp(1j * w * t))


def _solver(comm, case: PipeCase, params):
    from venosus import lumped
    from venosus.threed.coupling import LumpedEnd
    from venosus.threed import fluid
    from venosus.threed.post import Section, SectionSampler

    data = pipe_mesh(comm, case)
    ns = fluid.flow_solver(data.mesh, data.facet_tags, {"in": TAG_IN, "out": TAG_OUT}, TAG_WALL, params,
                      outlets=("out",), no_tangential=("in", "out"))
    block = lumped.Resistance(R=case.R_out)
    end = LumpedEnd(block, block.steady_state(0.0))
    mid = SectionSampler(data.mesh, Section(np.array([case.L / 2, 0, 0]), np.array([1.0, 0, 0]), 1.02 * case.R), n=100)
    return data, ns, end, mid


def run_steady(comm, case: PipeCase = PipeCase(), dt: float = 1.0, tol: float = 1e-8, max_steps: int = 100,
               solver: str = "direct", scheme: str = "be", convection: str = "implicit",
               schur: str = "pcd") -> dict:
    """March to the steady state; return the summary (computed, exact and relative errors)."""
    from dolfinx import la

    from venosus.errors import ConvergenceError
    from venosus.threed.fluid import FluidParams

    params = FluidParams(rho=case.rho, mu=case.mu, dt=dt, solver=solver, scheme=scheme, convection=convection,
                         schur=schur)
    data, ns, end, mid = _solver(comm, case, params)
    change = np.inf
    for n in range(max_steps):
        t_new = ns.t + dt
        old = ns.u_n.x.petsc_vec.copy()
        ns.step(lambda Q, P3: {"in": (case.P_in, 0.0), "out": end.coefficients(t_new, dt)})
        end.accept(ns.flow("out"), t_new, dt)
        old.axpy(-1.0, ns.u_n.x.petsc_vec)
        change = old.norm() / max(la.norm(ns.u_n.x), 1e-30)  # (not the PETSc-cached norm)
        old.destroy()
        if change < tol:
            break
    else:
        raise ConvergenceError(f"pipe did not reach a steady state in {max_steps} steps",
                               iterations=max_steps, residual=change)
    m = mid.measure(ns.u_n)
    dp = ns.mean_pressure("in") - ns.mean_pressure("out")
    q_exact = case.P_in / (case.R_hp + case.R_out)
    dp_exact = case.R_hp * q_exact
    return {"case": "steady", "solver": solver, "cells": data.mesh.topology.index_map(3).size_global, "mesh_size_m": case.h,
            "steps": n + 1, "h": m["h"], "h_exact": 0.5, "dp_Pa": dp, "dp_exact_Pa": dp_exact,
            "Q_ml_min": ns.flow("out") / ML_PER_MIN, "Q_exact_ml_min": q_exact / ML_PER_MIN,
            "err_h": abs(m["h"] - 0.5) / 0.5, "err_dp": abs(dp - dp_exact) / dp_exact,
            "err_Q": abs(ns.flow("out") - q_exact) / q_exact}


def run_womersley(comm, case: PipeCase = PipeCase(), steps_per_period: int = 80, periods: float = 1.0,
                  solver: str = "direct", scheme: str = "be", convection: str = "implicit",
                  schur: str = "pcd") -> dict:
    """Start from the exact periodic solution at t = 0 and integrate ``periods`` periods; compare
    Q, dp and h(t) with the exact ones, and the mid-section profile u(r) at the last step with the
    Womersley profile. ``err_h`` is the max-norm of h(t) - h_exact(t) relative to the mean of h_exact;
    ``err_dp`` and ``err_Q`` are max-norms relative to the peak-to-peak range of the exact history;
    ``err_profile`` the max-norm relative to the exact centreline velocity."""
    from venosus.threed.fluid import FluidParams

    dt = case.period / steps_per_period
    params = FluidParams(rho=case.rho, mu=case.mu, dt=dt, solver=solver, scheme=scheme, convection=convection,
                         schur=schur)
    data, ns, end, mid = _solver(comm, case, params)
    ns.u_n.interpolate(lambda x: np.vstack([womersley_profile(case, np.hypot(x[1], x[2]), 0.0),
                                            0 * x[0], 0 * x[0]]))
    q0, _, dp0 = womersley(case, 0.0)
    end.state = end.block.steady_state(0.0).__class__(p=case.R_out * q0, q=q0, p_out=0.0)
    p_in0 = case.P_in  # P_in(0): the exact pressure is linear along the tube (no convection)
    ns.p_k.interpolate(lambda x: p_in0 - dp0 * x[0] / case.L)
    ns.face_pressure = {"in": p_in0, "out": p_in0 - float(dp0)}
    t, Q, dp, h, its = [], [], [], [], []
    for n in range(int(round(periods * steps_per_period))):
        t_new = ns.t + dt
        p_in = case.P_in + case.P1 * np.sin(case.omega * t_new)
        its.append(ns.step(lambda Qf, P3: {"in": (p_in, 0.0), "out": end.coefficients(t_new, dt)}))
        end.accept(ns.flow("out"), t_new, dt)
        m = mid.measure(ns.u_n)
        t.append(ns.t), Q.append(m["Q"]), h.append(m["h"])
        dp.append(ns.mean_pressure("in") - ns.mean_pressure("out"))
    t, Q, dp, h = map(np.asarray, (t, Q, dp, h))
    qe, ue, dpe = womersley(case, t)
    he = qe / (np.pi * case.R**2 * ue)
    un = mid.normal_velocity(ns.u_n)
    r = np.hypot(*mid.coords.T)
    inside = np.isfinite(un) & (r < 0.95 * case.R)  # away from the polygonal/curved wall of the sampler
    ue_r = womersley_profile(case, r[inside], t[-1])
    return {"case": "womersley", "cells": data.mesh.topology.index_map(3).size_global, "alpha": float(case.alpha),
            "solver": solver, "err_profile": float(np.max(np.abs(un[inside] - ue_r)) / ue[-1]),
            "steps": len(t), "factorisations": ns.factorisations,
            "steps_per_period": steps_per_period, "h": float(np.mean(h)), "h_exact": float(np.mean(he)),
            "dp_Pa": float(np.max(dp) - np.min(dp)), "dp_exact_Pa": float(np.max(dpe) - np.min(dpe)),
            "err_h": float(np.max(np.abs(h - he)) / np.mean(he)),
            "err_dp": float(np.max(np.abs(dp - dpe)) / (np.max(dpe) - np.min(dpe))),
            "err_Q": float(np.max(np.abs(Q - qe)) / (np.max(qe) - np.min(qe))),
            "history": {"t_s": t.tolist(), "h": h.tolist(), "h_exact": he.tolist(),
                        "dp_Pa": dp.tolist(), "dp_exact_Pa": dpe.tolist(), "iterations": its}}
