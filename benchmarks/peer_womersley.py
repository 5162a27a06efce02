"""Peer benchmark: venosus and ambit-fe on the Womersley tube of ``venosus.threed.pipe``.

The case is :class:`venosus.threed.pipe.PipeCase` (R 1.5 mm, L 10 mm, alpha 2.95, period 0.43 s,
P_in(t) = P0 + P1 sin(w t) = 20 + 10 sin(w t) Pa at the inlet, a lumped resistance R_out to zero
pressure at the outlet), meshed by :func:`venosus.threed.pipe.pipe_mesh` (quadratic tetrahedra,
facets inlet 1, outlet 2, wall 4; every row calls it with the same case, so both codes get the same
gmsh mesh: cells and dofs agree in the table) and solved by both codes with Taylor-Hood P2-P1 on it,
with the same step ``dt = period / steps_per_period`` and the same number of steps, both started
from the exact periodic Womersley state at t = 0.

* **venosus**: :func:`venosus.threed.pipe.run_womersley` for the solvers ``lagged``, ``direct``,
  ``krylov`` and ``projection`` (those of them in ``venosus.threed.choices.SOLVERS``: the pressure
  correction ``projection`` was removed again in d3f91c1, and is skipped with a note where it is
  missing; it always extrapolates the convecting velocity), schemes ``be`` and ``bdf2`` (venosus'
  BDF2 takes a backward-Euler first step), ``convection="implicit"`` or, with ``--convections``, also
  ``"extrapolated"`` (one linear system per step); ``krylov`` with its default Schur approximation
  (pressure convection-diffusion).
* **ambit-fe** (optional, ``pip install '.[peers]'``): its monolithic fluid + 0D problem
  (``problem_type "fluid_flow0d"``: incompressible Navier-Stokes, Newton with MUMPS on the whole
  velocity-pressure-multiplier system) on the same mesh, written to XDMF with its cell and facet tags.
  The outlet is ambit's 0D model ``2elwindkessel`` (``C dp/dt + (p - p_ref)/R = Q``) with ``C = 0``,
  ``R = R_out``, ``p_ref = 0``: a pure resistance, coupled monolithically through a Lagrange
  multiplier (the outlet pressure, applied as a normal traction) and the flux constraint. The inlet
  is a Neumann load ``-P_in(t) n`` (``dir "normal_ref"``). Time schemes: one-step theta with
  ``theta_ost = 1`` (backward Euler) and ``timint "bdf2"``. The exact initial state is set on ambit's
  fields (v, v_old, p, p_old; for BDF2 also v_veryold = the exact field at t = -dt, which BDF2 needs
  on its first step) before the time loop; its 0D state and multiplier start at the exact Q(0) and
  P_out(0).

Errors (both codes, the definitions of :func:`venosus.threed.pipe.run_womersley`, its docstring):
Q and h from the mid-section sampler (:class:`venosus.threed.post.SectionSampler`, the one
run_womersley uses), dp = mean p on the inlet - mean p on the outlet; ``err_Q`` and ``err_dp`` the
max-norm of the error over all steps relative to the peak-to-peak range of the exact history,
``err_h`` the max-norm relative to the mean of the exact h, ``err_profile`` the mid-section u(r) at
the last step (max-norm relative to the exact centreline velocity). venosus' own values are used for
its rows; :func:`errors` computes ambit's from the same formulas.

Timing: ``s/step`` is the wall time of the time steps only (mean over all steps; meshing, form
compilation, the initial state and the sampling excluded). For venosus it is the time spent in the
flow solver's ``step`` (assembly, linear solves, the lumped-end coupling), measured by wrapping the
solver that run_womersley builds; for ambit-fe, the time of ``evaluate_pre_solve`` (the load
curve), the Newton solve (with the 0D sub-solve) and ``evaluate_post_solve`` + ``update``. ``CPU
s/step`` is the process CPU time of the same calls (less sensitive to a shared machine), ``it./step``
the nonlinear iterations per step; the JSON has each code's own split of a step
(``split_s_per_step``: venosus' ``NavierStokes.timers``, ambit's te/ts columns). Each row runs in its
own process, one MPI rank, one BLAS/OpenMP thread. ambit's Newton tolerances are absolute per field;
they are set to ``AMBIT_RTOL`` (1e-5, venosus' ``FluidParams.rtol``) times the l2 norms of the initial
velocity, pressure and multiplier vectors.

    .venv/bin/python benchmarks/peer_womersley.py [--h 0.5] [--steps-per-period 80] [--periods 1.0]
        [--only venosus|ambit] [--solvers ...] [--schemes be bdf2] [--convections implicit extrapolated] [--append]
        [--out benchmarks/results/peer_womersley.json]

Results: a Markdown table on stdout and every row (with the histories' summary, the venosus commit
it ran on and ambit's input settings) in the JSON file; ``--append`` keeps the rows of an earlier
run of the same case that this run does not redo. Without ambit-fe installed the script says so and
runs the venosus rows.
"""

from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import contextlib  # noqa: E402
import inspect  # noqa: E402
import json  # noqa: E402
import pathlib  # noqa: E402
import re  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from peers import appended, dist_version, have_ambit, machine, run_plan  # noqa: E402
from peers import run_row as _run_row  # noqa: E402
from venosus.threed.choices import CONVECTION  # noqa: E402 (no DOLFINx)

#: the venosus solvers of the issue; those this venosus has (venosus.threed.choices.SOLVERS) are run
VENOSUS_SOLVERS = ("lagged", "direct", "krylov", "projection")
SCHEMES = ("be", "bdf2")
#: relative Newton tolerance of ambit's increments (venosus' FluidParams.rtol: relative velocity update)
AMBIT_RTOL = 1e-5
INSTALL_HINT = "pip install '.[peers]'  (ambit-fe==2026.1.0)"


def _case(h_mm: float):
    from venosus.threed import pipe

    return pipe.PipeCase(h=h_mm * 1e-3)


def errors(case, t, Q, dp, h) -> dict:
    """err_Q, err_dp, err_h of histories Q(t), dp(t), h(t): the definitions of run_womersley."""
    from venosus.threed import pipe

    t, Q, dp, h = map(np.asarray, (t, Q, dp, h))
    qe, ue, dpe = pipe.womersley(case, t)
    he = qe / (np.pi * case.R**2 * ue)
    return {"err_h": float(np.max(np.abs(h - he)) / np.mean(he)),
            "err_dp": float(np.max(np.abs(dp - dpe)) / (np.max(dpe) - np.min(dpe))),
            "err_Q": float(np.max(np.abs(Q - qe)) / (np.max(qe) - np.min(qe))),
            "h": float(np.mean(h)), "h_exact": float(np.mean(he)),
            "dp_Pa": float(np.max(dp) - np.min(dp)), "dp_exact_Pa": float(np.max(dpe) - np.min(dpe))}


def err_profile(case, mid, u, t_last: float) -> float:
    """The mid-section profile error of run_womersley (max |u.n - u_exact(r)| / u_centre_exact)."""
    from venosus.threed import pipe

    un = mid.normal_velocity(u)
    r = np.hypot(*mid.coords.T)
    inside = np.isfinite(un) & (r < 0.95 * case.R)
    ue = pipe.womersley(case, t_last)[1]
    return float(np.max(np.abs(un[inside] - pipe.womersley_profile(case, r[inside], t_last))) / ue)


# -- venosus ---------------------------------------------------------------------------------------
def _flow_classes():
    """The venosus flow-solver classes whose ``step`` run_womersley calls (the pressure-correction
    class only where this venosus still has it)."""
    from venosus.threed import fluid

    classes = [fluid.NavierStokes]
    try:
        from venosus.threed.projection import PressureCorrection
    except ImportError:
        pass
    else:
        classes.append(PressureCorrection)
    return classes


def run_venosus(h_mm: float, spp: int, periods: float, solver: str, scheme: str,
                convection: str = "implicit") -> dict:
    from mpi4py import MPI

    import venosus.threed  # noqa: F401  (before dolfinx)
    from venosus.threed import pipe

    case = _case(h_mm)
    rec = {"wall": 0.0, "cpu": 0.0, "it": 0, "n": 0, "ns": None}

    def timed(step):  # the step of the solver run_womersley builds, timed (this process runs one row)
        def timed_step(self, *sa, **sk):
            w0, c0 = time.perf_counter(), time.process_time()
            it = step(self, *sa, **sk)
            rec["wall"] += time.perf_counter() - w0
            rec["cpu"] += time.process_time() - c0
            rec["it"] += int(it or 0)
            rec["n"] += 1
            rec["ns"] = self
            return it

        return timed_step

    for cls in _flow_classes():
        cls.step = timed(cls.step)

    kw = {"solver": solver, "scheme": scheme}
    if "convection" in inspect.signature(pipe.run_womersley).parameters:
        kw["convection"] = convection
    w0 = time.perf_counter()
    res = pipe.run_womersley(MPI.COMM_WORLD, case, spp, periods, **kw)
    total = time.perf_counter() - w0
    hist = res["history"]
    check = errors(case, hist["t_s"], np.zeros(len(hist["t_s"])), hist["dp_Pa"], hist["h"])
    # the script's error formulas against run_womersley's own (err_h and err_dp: Q is not in its history)
    assert abs(check["err_h"] - res["err_h"]) < 1e-12 and abs(check["err_dp"] - res["err_dp"]) < 1e-12
    n = rec["n"]
    return {"code": "venosus", "solver": solver, "scheme": scheme,
            "convection": "extrapolated" if solver == "projection" else kw.get("convection", "implicit"),
            "cells": res["cells"], "dofs": rec["ns"].dofs, "steps": n, "steps_per_period": spp,
            "periods": periods, "dt_s": case.period / spp, "mesh_size_m": case.h,
            "s_per_step": rec["wall"] / n, "cpu_s_per_step": rec["cpu"] / n,
            "iterations_per_step": rec["it"] / n if solver != "projection" else None,
            "setup_and_sampling_s": total - rec["wall"],
            # venosus' own split of a step (NavierStokes.timers), s per step
            "split_s_per_step": {k: v / n for k, v in getattr(rec["ns"], "timers", {}).items()},
            **{k: res[k] for k in ("err_Q", "err_dp", "err_h", "err_profile", "h", "h_exact", "dp_Pa",
                                   "dp_exact_Pa", "factorisations")}}


# -- ambit-fe --------------------------------------------------------------------------------------
def write_ambit_mesh(data, folder: pathlib.Path) -> tuple[str, str]:
    """The pipe mesh as ambit reads it: ``domain.xdmf`` (one grid "Grid" with the cell tags as its
    attribute, as meshio writes it) and ``boundary.xdmf`` (the facet tags as grid "Grid")."""
    import h5py
    from dolfinx import io

    mesh = data.mesh
    comm = mesh.comm
    mesh.topology.create_connectivity(mesh.topology.dim - 1, mesh.topology.dim)
    dom, bnd = folder / "domain.xdmf", folder / "boundary.xdmf"
    name = mesh.name
    try:
        mesh.name, data.cell_tags.name = "Grid", "cells"
        with io.XDMFFile(comm, str(dom), "w", encoding=io.XDMFFile.Encoding.HDF5) as f:
            f.write_mesh(mesh)
            f.write_meshtags(data.cell_tags, mesh.geometry)
        # ambit reads mesh and cell tags from the same grid (gridname_domain): move the tags'
        # attribute into the mesh grid (their topology is the mesh's, checked) and drop their grid
        if comm.rank == 0:
            with h5py.File(dom.with_suffix(".h5"), "r") as h5:
                assert np.array_equal(h5["/Mesh/Grid/topology"][()], h5["/MeshTags/cells/topology"][()])
            txt = dom.read_text()
            grids = dict((n, g) for g, n in re.findall(r'(<Grid Name="(\w+)".*?</Grid>)', txt, re.S))
            attr = re.search(r"<Attribute.*?</Attribute>", grids["cells"], re.S).group(0)
            merged = grids["Grid"].replace("</Grid>", "  " + attr + "\n    </Grid>")
            dom.write_text(txt.replace(grids["cells"], "").replace(grids["Grid"], merged))
        comm.Barrier()
        mesh.name, data.facet_tags.name = "mesh", "Grid"
        with io.XDMFFile(comm, str(bnd), "w", encoding=io.XDMFFile.Encoding.HDF5) as f:
            f.write_mesh(mesh)
            f.write_meshtags(data.facet_tags, mesh.geometry)
    finally:
        mesh.name = name
    return str(dom), str(bnd)


def ambit_inputs(case, dom: str, bnd: str, out: str, scheme: str, tol_inc: list) -> dict:
    """ambit's input dicts for the tube (SI units; the control dict, maxtime and numstep, is the caller's)."""
    from venosus.threed import pipe

    q0, _, dp0 = pipe.womersley(case, 0.0)
    return {
        "io": {"problem_type": "fluid_flow0d", "mesh_domain": dom, "mesh_boundary": bnd,
               "mesh_encoding": "HDF5", "gridname_domain": "Grid", "gridname_boundary": "Grid",
               "write_results_every": -1, "write_restart_every": -1, "output_path": out,
               "results_to_write": [], "simname": f"womersley_{scheme}"},
        "solver": {"solve_type": "direct", "direct_solver": "mumps",
                   # per field (v, p, LM): the residual ones never bind (Newton is quadratic there);
                   # the increments are AMBIT_RTOL x the l2 norms of the initial v, p and LM vectors
                   "tol_res": [1e-9, 1e-12, 1e-12], "tol_inc": tol_inc,
                   "subsolver_params": {"tol_res": 1e-16, "tol_inc": 1e-14}},
        "time_fluid": {"timint": "ost", "theta_ost": 1.0} if scheme == "be" else {"timint": "bdf2"},
        "time_0d": {"timint": "ost", "theta_ost": 1.0,
                    "initial_conditions": {"Q_0": float(q0), "p_0": float(case.R_out * q0)}},
        "model_0d": {"modeltype": "2elwindkessel", "parameters": {"C": 0.0, "R": case.R_out, "p_ref": 0.0}},
        "fem": {"order_vel": 2, "order_pres": 1, "quad_degree": 4},
        "coupling": {"interfaces": [[pipe.TAG_OUT]], "coupling_quantity": ["pressure"],
                     "variable_quantity": ["flux"]},
        "materials": {"MAT1": {"newtonian": {"eta": case.mu}, "inertia": {"rho": case.rho}}},
        "bc": {"dirichlet": [{"id": [pipe.TAG_WALL], "dir": "all", "val": 0.0},
                             {"id": [pipe.TAG_IN, pipe.TAG_OUT], "dir": "y", "val": 0.0},
                             {"id": [pipe.TAG_IN, pipe.TAG_OUT], "dir": "z", "val": 0.0}],
               "neumann": [{"id": [pipe.TAG_IN], "dir": "normal_ref", "curve": 1}]},
        "_initial": {"Q0": float(q0), "dp0": float(dp0)},
    }


def _initial_norms(case, mesh) -> tuple[float, float, float]:
    """l2 norms of the exact initial v (P2) and p (P1) dof vectors and of P_out(0) (ambit's LM)."""
    from dolfinx import fem, la

    from venosus.threed import pipe

    V = fem.functionspace(mesh, ("Lagrange", 2, (3,)))
    Q = fem.functionspace(mesh, ("Lagrange", 1))
    v, p = fem.Function(V), fem.Function(Q)
    q0, _, dp0 = pipe.womersley(case, 0.0)
    v.interpolate(lambda x: np.vstack([pipe.womersley_profile(case, np.hypot(x[1], x[2]), 0.0), 0 * x[0], 0 * x[0]]))
    p.interpolate(lambda x: case.P_in - float(dp0) * x[0] / case.L)
    return float(la.norm(v.x)), float(la.norm(p.x)), float(case.R_out * q0)


def run_ambit(h_mm: float, spp: int, periods: float, scheme: str) -> dict:
    from mpi4py import MPI

    import venosus.threed  # noqa: F401  (before dolfinx)
    import ufl
    from dolfinx import fem

    from venosus.threed import pipe
    from venosus.threed.post import Section, SectionSampler

    import ambit_fe
    from ambit_fe import ambit_main

    comm = MPI.COMM_WORLD
    case = _case(h_mm)
    dt = case.period / spp
    nsteps = int(round(periods * spp))
    w_setup = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="peer_ambit_") as tmp:
        folder = pathlib.Path(tmp)
        data = pipe.pipe_mesh(comm, case)
        cells = data.mesh.topology.index_map(3).size_global
        dom, bnd = write_ambit_mesh(data, folder)
        nv, np_, nlm = _initial_norms(case, data.mesh)
        tol_inc = [AMBIT_RTOL * nv, AMBIT_RTOL * np_, AMBIT_RTOL * nlm]
        inp = ambit_inputs(case, dom, bnd, str(folder), scheme, tol_inc)
        dp0 = inp["_initial"]["dp0"]

        class TimeCurves:  # tc1: the inlet traction -P_in(t) along the outward normal
            def tc1(self, t):
                return -(case.P_in + case.P1 * np.sin(case.omega * t))

        log = folder / "ambit.log"
        with open(log, "w") as logf, contextlib.redirect_stdout(logf):
            try:
                amb = ambit_main.Ambit(inp["io"], {"maxtime": nsteps * dt, "numstep": nsteps},
                                       [[inp["time_fluid"]], inp["time_0d"]], inp["solver"], [inp["fem"]],
                                       [[inp["materials"]], inp["model_0d"]], [inp["bc"]],
                                       time_curves=TimeCurves(), coupling_params=inp["coupling"])
                pb, ms = amb.mp, amb.ms
                pbf = pb.pbf

                # the exact periodic state at t = 0 (and at t = -dt for BDF2's v_veryold)
                def profile(tt):
                    return lambda x: np.vstack([pipe.womersley_profile(case, np.hypot(x[1], x[2]), tt),
                                                0 * x[0], 0 * x[0]])

                for f, tt in ((pbf.v, 0.0), (pbf.v_old, 0.0), (pbf.v_veryold, -dt)):
                    f.interpolate(profile(tt))
                    f.x.scatter_forward()
                for f in (pbf.p, pbf.p_old):
                    f.interpolate(lambda x: case.P_in - dp0 * x[0] / case.L)
                    f.x.scatter_forward()
                ms.evaluate_system_initial()  # the coupling's old flux and pressure from that state
                ms.solve_initial_state()      # ambit's consistent initial acceleration (unused by BE/BDF2)

                msh = pbf.mesh
                mid = SectionSampler(msh, Section(np.array([case.L / 2, 0, 0]), np.array([1.0, 0, 0]),
                                                  1.02 * case.R), n=100)
                ds = ufl.Measure("ds", domain=msh, subdomain_data=pbf.io.mt_b, metadata={"quadrature_degree": 4})
                pform = {k: fem.form(pbf.p * ds(k)) for k in (pipe.TAG_IN, pipe.TAG_OUT)}
                area = {k: comm.allreduce(fem.assemble_scalar(fem.form(fem.Constant(msh, 1.0) * ds(k))))
                        for k in pform}

                def pmean(k):
                    return comm.allreduce(fem.assemble_scalar(pform[k])) / area[k]

                logf.flush()
                loop_start = logf.tell()
                wall = cpu = 0.0
                its = 0
                t_, Q_, dp_, h_ = [], [], [], []
                for N in range(1, nsteps + 1):
                    t = N * dt
                    w0, c0 = time.perf_counter(), time.process_time()
                    pb.evaluate_pre_solve(t, N, dt)
                    ms.solve_nonlinear_problem(t, N)
                    pb.evaluate_post_solve(t, N)
                    wall += time.perf_counter() - w0
                    cpu += time.process_time() - c0
                    its += ms.solnln.ni
                    m = mid.measure(pbf.v)
                    t_.append(t), Q_.append(m["Q"]), h_.append(m["h"])
                    dp_.append(pmean(pipe.TAG_IN) - pmean(pipe.TAG_OUT))
                    w0, c0 = time.perf_counter(), time.process_time()
                    pb.update()
                    wall += time.perf_counter() - w0
                    cpu += time.process_time() - c0
                prof = err_profile(case, mid, pbf.v, t_[-1])
                dofs = pbf.numdof
                total = time.perf_counter() - w_setup
                logf.flush()
                split = _ambit_split(log.read_text()[loop_start:], nsteps)
            except Exception as exc:
                tail = log.read_text().splitlines()[-15:] if log.exists() else []
                raise RuntimeError(f"{type(exc).__name__}: {exc}\n" + "\n".join(tail)) from exc
    err = errors(case, t_, Q_, dp_, h_)
    settings = {k: v for k, v in inp.items() if k not in ("io", "_initial")}
    settings["io"] = {k: v for k, v in inp["io"].items() if k not in ("mesh_domain", "mesh_boundary", "output_path")}
    settings["inlet_curve"] = "tc1(t) = -(P0 + P1 sin(w t)) (normal traction)"
    settings["initial_state"] = ("exact Womersley v at t=0 on v, v_old" +
                                 (", at t=-dt on v_veryold" if scheme == "bdf2" else "") +
                                 "; p = P_in(0) - dp(0) x / L on p, p_old; 0D Q_0, LM p_0 exact")
    return {"code": "ambit-fe", "solver": "newton-mumps", "scheme": scheme, "convection": "implicit",
            "cells": cells, "dofs": dofs, "dofs_note": "velocity + pressure (+1 Lagrange multiplier)",
            "steps": nsteps, "steps_per_period": spp, "periods": periods, "dt_s": dt, "mesh_size_m": case.h,
            "s_per_step": wall / nsteps, "cpu_s_per_step": cpu / nsteps, "iterations_per_step": its / nsteps,
            "setup_and_sampling_s": total - wall, "split_s_per_step": split, "err_profile": prof, **err,
            "ambit_version": getattr(ambit_fe, "__version__", None) or dist_version("ambit-fe"),
            "ambit_settings": settings}


_ITER = re.compile(r"^\s*(\d+)\s*\|.*\|\s*([0-9.eE+-]+)(?:\s+([0-9.eE+-]+))?\s*$")


def _ambit_split(log: str, nsteps: int) -> dict:
    """ambit's own split of its Newton iterations from its iteration table (columns te, ts): ``te`` =
    residual and Jacobian assembly with the nested-to-AIJ merge, ``ts`` = the MUMPS solve (with the
    factorisation), both in s per step."""
    te = ts = 0.0
    for line in log.splitlines():
        m = _ITER.match(line)
        if m:
            te += float(m.group(2))
            ts += float(m.group(3) or 0.0)
    return {"assembly": te / nsteps, "solve": ts / nsteps}


# -- driver ----------------------------------------------------------------------------------------
def _row(spec: dict) -> dict:
    if spec["code"] == "venosus":
        return run_venosus(spec["h"], spec["spp"], spec["periods"], spec["solver"], spec["scheme"],
                           spec.get("convection", "implicit"))
    return run_ambit(spec["h"], spec["spp"], spec["periods"], spec["scheme"])


def run_row(spec: dict, timeout: float) -> dict:
    """One row in its own process (clean PETSc options, memory and timings)."""
    return _run_row(__file__, spec, timeout)


def _fmt(row: dict) -> str:
    name = {"venosus": "venosus", "ambit-fe": "ambit-fe"}[row["code"]]
    if row.get("convection", "implicit") != "implicit" and row["code"] == "venosus":
        name += f" ({row['convection']} convection)"
    if "error" in row:
        return f"| {name} | {row['solver']} | {row['scheme']} | | | failed: {row['error'][:160]} | | | | | |"
    it = row.get("iterations_per_step")
    return (f"| {name} | {row['solver']} | {row['scheme']} | {row['cells']} | {row['dofs']} | "
            f"{row['s_per_step']:.3f} | {row['err_Q']:.2%} | {row['err_dp']:.2%} | {row['err_h']:.2%} | "
            f"{row['cpu_s_per_step']:.3f} | {'' if it is None else f'{it:.2f}'} |")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h", type=float, default=0.5, help="mesh size, mm (default 0.5)")
    ap.add_argument("--steps-per-period", type=int, default=80)
    ap.add_argument("--periods", type=float, default=1.0)
    ap.add_argument("--only", choices=("venosus", "ambit"))
    ap.add_argument("--solvers", nargs="+", default=None, choices=VENOSUS_SOLVERS,
                    help="venosus solvers (default: those of lagged, direct, krylov, projection this venosus has)")
    ap.add_argument("--schemes", nargs="+", default=list(SCHEMES), choices=SCHEMES)
    ap.add_argument("--convections", nargs="+", default=["implicit"], choices=CONVECTION,
                    help="venosus rows: the convection of each (default: implicit)")
    ap.add_argument("--timeout", type=float, default=3600, help="per row, s")
    ap.add_argument("--out", default=str(pathlib.Path(__file__).parent / "results" / "peer_womersley.json"))
    ap.add_argument("--append", action="store_true",
                    help="keep the rows already in --out (same h, steps and periods) that this run does not redo")
    ap.add_argument("--row", help=argparse.SUPPRESS)  # internal: run one row, print it as JSON
    args = ap.parse_args(argv)
    if args.row:
        print("ROW " + json.dumps(_row(json.loads(args.row))), flush=True)
        return 0

    base = {"h": args.h, "spp": args.steps_per_period, "periods": args.periods}
    plan = []
    if args.only != "ambit":
        from venosus.threed.choices import SOLVERS  # no DOLFINx

        solvers = args.solvers or [s for s in VENOSUS_SOLVERS if s in SOLVERS]
        missing = [s for s in VENOSUS_SOLVERS if s not in SOLVERS and args.solvers is None]
        if missing:
            print(f"venosus has no solver {', '.join(missing)} (venosus.threed.choices.SOLVERS): not run", flush=True)
        plan += [{"code": "venosus", "solver": s, "scheme": k, "convection": c, **base}
                 for s in solvers for k in args.schemes for c in args.convections]
    ambit = have_ambit()
    if args.only != "venosus":
        if ambit:
            plan += [{"code": "ambit-fe", "solver": "newton-mumps", "scheme": k, **base} for k in args.schemes]
        else:
            print(f"ambit-fe is not installed: its rows are skipped (install it with {INSTALL_HINT})", flush=True)
    print(f"Womersley tube, h = {args.h} mm, {args.steps_per_period} steps per period, {args.periods} period(s)")
    print()
    print("| code | solver | scheme | cells | dofs | s/step | err_Q | err_dp | err_h | CPU s/step | it./step |")
    print("|---|---|---|---|---|---|---|---|---|---|---|", flush=True)
    rows = run_plan(plan, args.timeout, run_row, _fmt)
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    commands = []
    if args.append and out.exists():
        keys = (("h_mm", args.h), ("steps_per_period", args.steps_per_period), ("periods", args.periods))
        rows, commands, kept = appended(out, rows, lambda meta: all(meta.get(k) == v for k, v in keys),
                                        lambda r: (r["code"], r["solver"], r["scheme"],
                                                   r.get("convection", "implicit")))
        if kept is None:
            print(f"{out} is of another case: not appended to, overwritten")
        else:
            print(f"kept {len(kept)} rows of {out} (the other runs of this case)")
    command = " ".join(["benchmarks/peer_womersley.py", *(sys.argv[1:] if argv is None else argv)])
    meta = {"command": command, "commands": commands + [command],
            "h_mm": args.h, "steps_per_period": args.steps_per_period, "periods": args.periods,
            **machine(ambit),
            "timed": "the time steps only (venosus: the solver's step; ambit-fe: pre-solve, Newton, "
                     "post-solve and update); meshing, form compilation, initial state and sampling excluded"}
    out.write_text(json.dumps({"meta": meta, "rows": rows}, indent=1) + "\n")
    print(f"\nrows written to {out}")
    return 0 if all("error" not in r for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
