"""Peer benchmark: venosus and ambit-fe on the 3D flexible tube (FSI) of ``venosus.threed.fsi_tube``.

The case is :class:`venosus.threed.fsi_tube.TubeBenchmark` (tube 0.05 m long along z, lumen radius
5 mm, wall 1 mm; wall E = 3e5 Pa, nu = 0.3, 1200 kg/m^3, clamped at both end annuli; fluid 1000
kg/m^3, 3 mPa s, at rest; inlet pressure 1333.2 Pa for t <= 3 ms, then 0, outlet 0; 100 steps of
0.1 ms; the fluid's end faces do not move), on one of the grids of ``venosus.threed.fsi_tube.GRIDS``.

* **venosus**: ``venosus fsi tube --coupling iqn-ils --grid G`` (partitioned: P2-P1 Navier-Stokes on
  the moving lumen mesh, backward Euler, backflow stabilisation on both end faces; harmonic mesh
  motion; the linear elastic P2 wall with generalised-alpha, rho_inf = 0.9; IQN-ILS, 10 steps reused,
  relative coupling tolerance 1e-3), run as its command line into a temporary folder, or read from
  ``--venosus-dir`` (a finished run's ``summary.json`` and ``history.csv``; by default the
  ``out/fsi_tube_iqn10`` of the repository when it holds a finished run of the same grid, steps,
  coupling and tolerance).
* **ambit-fe** (optional, ``pip install '.[peers]'``): its monolithic ALE FSI (``problem_type "fsi"``,
  ``fsi_system "neumann_neumann"``: a Lagrange multiplier on the interface, P2 vector, for the
  kinematic constraint u_solid = u_fluid (displacements; the fluid displacement is the time integral
  of the fluid velocity) and, as the interface traction, for the dynamic one; the ALE mesh motion is
  driven by the fluid displacement on the interface, ``fsi_interface_motion "fluid_governed"``); one
  Newton iteration on solid displacement, fluid velocity and pressure, multiplier and ALE
  displacement, each iteration solved by MUMPS on the merged matrix. Fluid: incompressible
  Navier-Stokes in ALE form, P2-P1, backward Euler (``ost``, theta = 1); inlet load ``-P_in(t) n``
  (``normal_ref``); backflow stabilisation ``stabilized_neumann`` on both end faces with
  ``beta = rho / 2`` (venosus' ``beta rho / 2 |w.n|_-`` with its beta = 1). Solid: ambit has no
  small-strain material, so the wall is St. Venant-Kirchhoff with the same E and nu (hoop strains
  reach about 2.5 % here, dr / R; ``--venosus-wall svk`` adds a venosus row with that wall, to tell
  the material's share of the difference from the codes'); generalised-alpha with rho_inf = 0.9 (Chung-Hulbert, the
  parameters of venosus), nonlinear terms at the mid-point; clamped end annuli. ALE: ``diffusion``
  with D = 1 (the harmonic extension of venosus), zero on the fluid's end faces. Quadrature degree 4
  everywhere (venosus' fluid and wall degree).

The mesh: :func:`write_tube_msh` builds the gmsh model of :func:`venosus.threed.fsi_tube.tube_meshes`
(the same geometry calls, field and options, so the same gmsh mesh) as one mesh with both volumes
(cell tags: wall 1, lumen 2) and tagged surfaces (lumen wall = the FSI interface 1, inlet 2, outlet 3,
wall start 4, end 5, outer 6), written as gmsh ``.msh``, which ambit reads itself (``mesh_format
"gmsh"``). The ambit row also meshes ``tube_meshes`` and checks that the cell counts of the two
domains and the interface node counts (P2 displacement, P1 pressure) are those of venosus' meshes.

Tolerance: venosus stops its coupling iterations at ``||r|| <= 1e-3 ||r_0||`` (the interface
residual of the step's first iteration). ambit's Newton test is absolute per field (``tol_res``,
``tol_inc``); the script replaces it (through ``check_converged`` of ambit's nonlinear solver) by the
relative test ``||dx_i|| <= RTOL ||dx_i^(1)||`` for every field i (dx^(1): the first Newton increment
of the step) with ``RTOL`` = venosus' 1e-3, together with ambit's absolute residual tolerances
``AMBIT_TOL_RES`` (in SI units, far below the loads: they only guard against a stagnating
increment). The achieved reductions are in the JSON (``newton``).

Measures (the definitions of :meth:`venosus.threed.fsi_run.TubeFSI.probes` and
:func:`venosus.threed.fsi_run.front_speed`): at the probes z = L/4, L/2, 3L/4 the mean fluid pressure
of the lumen-wall P1 nodes with ``|z - z_probe| <= h / 2`` and the mean radial wall displacement
``u . e_r`` of the lumen-surface P2 nodes there; the wave speed ``(L/2) / (t2 - t1)`` from the front
passages at L/4 and 3L/4, each the first time the probe pressure reaches half its own maximum.
Differences: the max-norm over all steps of ambit - venosus of the displacement and pressure
histories at each probe (mid-length the headline), relative to venosus' peak |value| there (and of
venosus' SVK wall against its linear one, where that row is present).

Timing: ``s/step`` is the wall time of the time steps only (mean). venosus: its ``s_step`` column
(``run.step()``: all coupling iterations of fluid, mesh motion and wall). ambit: ``evaluate_pre_solve``
(the load curve), the Newton solve, ``evaluate_post_solve`` and ``update``. ``CPU s/step``: ambit the
process CPU time of the same calls; venosus the CPU time of its whole command-line process over the
number of steps (set-up and output included: a few seconds of several minutes; not available when the
run is read from a folder). ``it./step``: venosus' coupling iterations, ambit's Newton iterations.
Each code runs in its own process, one MPI rank, one BLAS/OpenMP thread. ambit's own printout goes
to a temporary file (kept at the path in ``PEER_FSI_AMBIT_LOG`` when that is set).

    .venv/bin/python benchmarks/peer_fsi_tube.py [--grid coarse] [--steps 100] [--only venosus|ambit]
        [--venosus-dir DIR] [--venosus-wall linear|svk] [--append] [--out benchmarks/results/peer_fsi_tube.json]

Results: a Markdown table on stdout, the differences, and every row (histories, the venosus commit
it ran on, ambit's input settings) in the JSON file; ``--append`` keeps the rows of an earlier run of
the same grid and steps that this run does not redo. Without ambit-fe installed the script says so
and runs the venosus row.
"""

from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import contextlib  # noqa: E402
import csv  # noqa: E402
import json  # noqa: E402
import pathlib  # noqa: E402
import resource  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from peers import appended, dist_version, have_ambit, machine, run_plan, venosus_tree  # noqa: E402
from peers import run_row as _run_row  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
INSTALL_HINT = "pip install '.[peers]'  (ambit-fe==2026.1.0)"
#: venosus' coupling tolerance (``venosus fsi tube --tolerance``' default), ambit's relative Newton increment test
RTOL = 1e-3
COUPLING = "iqn-ils"
#: IQN-ILS' reused time steps (``--reuse``' default, the run the command line makes here)
REUSE = 10
#: the other engineer's finished run, read instead of re-running when it is of the same case
DEFAULT_VENOSUS_DIR = ROOT / "out" / "fsi_tube_iqn10"
#: cell tags of the combined mesh (ambit's material ids) and its surface tags
SOLID_ID, FLUID_ID = 1, 2
SURF = {"interface": 1, "inlet": 2, "outlet": 3, "start": 4, "end": 5, "outer": 6}
#: ambit's absolute residual tolerances (SI units), fields: solid momentum (N), fluid momentum (N),
#: fluid continuity (m^3/s), FSI constraint (m^3), ALE (m)
AMBIT_TOL_RES = [1e-7, 1e-7, 1e-10, 1e-12, 1e-10]
PROBE_NAMES = ("quarter", "mid", "three_quarters")


def summarise(t, p_mmHg: dict, dr_mm: dict, length: float) -> dict:
    """Peak values and the front-passage wave speed of probe histories (venosus' definitions)."""
    from venosus.threed.fsi_run import front_speed

    t = np.asarray(t, float)
    dr, p = np.asarray(dr_mm["mid"], float), np.asarray(p_mmHg["mid"], float)
    i = int(np.argmax(dr))
    sp = front_speed(t, np.asarray(p_mmHg["quarter"]), np.asarray(p_mmHg["three_quarters"]), 0.5 * length)
    return {"max_dr_mid_um": float(dr[i] * 1e3), "t_max_dr_mid_ms": float(t[i] * 1e3),
            "max_p_mid_mmHg": float(np.max(p)), "t_max_p_mid_ms": float(t[int(np.argmax(p))] * 1e3),
            "wave_speed_m_s": sp["c"], "t_front_quarter_s": sp["t1"], "t_front_three_quarters_s": sp["t2"]}


# -- meshes ----------------------------------------------------------------------------------------
def write_tube_msh(bench, h: float, h_wall: float, path: pathlib.Path) -> dict:
    """The gmsh model of ``tube_meshes`` (:func:`venosus.threed.fsi_tube.mesh_model`, so the same mesh) as
    one mesh of both volumes, with physical volumes (wall ``SOLID_ID``, lumen ``FLUID_ID``) and
    physical surfaces (``SURF``), written to ``path`` (.msh); returns the tetrahedra per volume."""
    import gmsh

    from venosus.threed.fsi_tube import mesh_model

    R, H = bench.radius, bench.thickness
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        mesh_model(bench, h, h_wall, fluid_tag=FLUID_ID, wall_tag=SOLID_ID)
        # the surfaces by their bounding boxes (planes z = 0, L: disc r <= R or annulus; cylinders r = R, R + H)
        surfaces = {k: [] for k in SURF}
        tol = 0.1 * H
        for _, s in gmsh.model.getEntities(2):
            x0, _, z0, x1, _, z1 = gmsh.model.getBoundingBox(2, s)
            rmax = 0.5 * (x1 - x0)
            if z1 - z0 < tol:  # an end plane
                end = "in" if abs(z0) < tol else "out"
                disc = abs(rmax - R) < tol
                surfaces[{("in", True): "inlet", ("out", True): "outlet",
                          ("in", False): "start", ("out", False): "end"}[(end, disc)]].append(s)
            else:
                surfaces["interface" if abs(rmax - R) < tol else "outer"].append(s)
        for name, tags in surfaces.items():
            if len(tags) != 1:
                raise RuntimeError(f"flexible tube mesh: {len(tags)} surfaces classified as {name}")
            gmsh.model.addPhysicalGroup(2, tags, SURF[name], name=name)
        cells = {}
        for name, group in (("fluid", FLUID_ID), ("solid", SOLID_ID)):
            (tag,) = gmsh.model.getEntitiesForPhysicalGroup(3, group)
            types, elems, _ = gmsh.model.mesh.getElements(3, tag)
            cells[name] = int(sum(len(e) for e in elems))
        gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
        gmsh.write(str(path))
    finally:
        gmsh.finalize()
    return cells


def _lumen_facets(msh, bench):
    """Boundary facets of ``msh`` on the lumen surface r = R (the end planes' facets excluded, as in
    ``tube_meshes``)."""
    from dolfinx import mesh as dmesh

    R, L = bench.radius, bench.length
    tol = 1e-6 * L
    msh.topology.create_connectivity(2, 3)
    planes = np.union1d(dmesh.locate_entities_boundary(msh, 2, lambda x: np.abs(x[2]) < tol),
                        dmesh.locate_entities_boundary(msh, 2, lambda x: np.abs(x[2] - L) < tol))
    lumen = dmesh.locate_entities_boundary(msh, 2, lambda x: np.abs(np.hypot(x[0], x[1]) - R) < 1e-3 * R)
    return np.setdiff1d(lumen, planes).astype(np.int32)


def venosus_mesh_counts(comm, bench, h, h_wall) -> dict:
    """Cells of venosus' fluid and solid meshes (``tube_meshes``) and its interface node counts."""
    from dolfinx import fem

    from venosus.threed.fsi_tube import FLUID_TAGS, tube_meshes

    fm, ff, sm, sf = tube_meshes(comm, bench, h, h_wall)
    Vg = fem.functionspace(fm, ("Lagrange", 2, (3,)))
    Q = fem.functionspace(fm, ("Lagrange", 1))
    wall = ff.find(FLUID_TAGS["wall"])
    return {"fluid_cells": fm.topology.index_map(3).size_global, "solid_cells": sm.topology.index_map(3).size_global,
            "interface_displacement_nodes": _count_dofs(Vg, wall), "interface_pressure_nodes": _count_dofs(Q, wall)}


def _count_dofs(V, facets) -> int:
    from dolfinx import fem

    d = fem.locate_dofs_topological(V, 2, facets)
    own = V.dofmap.index_map.size_local
    return int(V.mesh.comm.allreduce(int(np.sum(d < own))))


# -- venosus ---------------------------------------------------------------------------------------
def _read_venosus(folder: pathlib.Path) -> tuple[dict, dict]:
    summary = json.loads((folder / "summary.json").read_text())
    with (folder / "history.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    hist = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]} if rows else {}
    return summary, hist


def _usable(folder: pathlib.Path, grid: str, steps: int, wall: str = "linear") -> str | None:
    """Why a venosus run folder is not of this case (None when it is)."""
    try:
        s, hist = _read_venosus(folder)
    except (OSError, ValueError, KeyError, IndexError) as exc:
        return f"unreadable ({type(exc).__name__}: {exc})"
    want = {"status": "ok", "grid": grid, "steps": steps, "coupling": COUPLING, "reuse": REUSE,
            "tolerance_relative": RTOL}
    bad = [f"{k} {s.get(k)!r} (not {v!r})" for k, v in want.items() if s.get(k) != v]
    if (s.get("wall") or {}).get("material") != wall:
        bad.append(f"wall {(s.get('wall') or {}).get('material')!r} (not {wall!r})")
    if not bad and len(hist.get("t_s", [])) != steps:
        bad.append(f"history.csv has {len(hist.get('t_s', []))} rows")
    return "; ".join(bad) or None


def run_venosus(grid: str, steps: int, folder: str | None, wall: str = "linear") -> dict:
    """The venosus row: its command line into a temporary folder, or a finished run read from ``folder``;
    ``wall``: venosus' wall material (``--wall``: linear, the benchmark's, or svk, ambit's)."""
    from mpi4py import MPI

    import venosus.threed  # noqa: F401  (before dolfinx)
    from venosus.threed.fsi_tube import GRIDS, TubeBenchmark
    from venosus.units import MMHG

    bench = TubeBenchmark(steps=steps)
    h, h_wall = GRIDS[grid]
    counts = venosus_mesh_counts(MPI.COMM_WORLD, bench, h, h_wall)
    cpu = wall_total = None
    with tempfile.TemporaryDirectory(prefix="peer_fsi_venosus_") as tmp:
        if folder is None:
            out = pathlib.Path(tmp) / "run"
            exe = pathlib.Path(sys.executable).with_name("venosus")
            cmd = [str(exe), "fsi", "tube", "--coupling", COUPLING, "--grid", grid, "--steps", str(steps),
                   "--reuse", str(REUSE), "--tolerance", str(RTOL), "--wall", wall, "--checkpoint-every", "0", "--out", str(out)]
            c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
            w0 = time.perf_counter()
            p = subprocess.run(cmd, capture_output=True, text=True)
            wall_total = time.perf_counter() - w0
            c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu = (c1.ru_utime - c0.ru_utime) + (c1.ru_stime - c0.ru_stime)
            if p.returncode != 0:
                raise RuntimeError(f"{' '.join(cmd)} failed ({p.returncode}): "
                                   + " | ".join((p.stderr or p.stdout).strip().splitlines()[-5:]))
            source = "ran: venosus " + " ".join(cmd[1:-2])
            why = _usable(out, grid, steps, wall)
            if why:
                raise RuntimeError(f"venosus fsi tube: unexpected result: {why}")
        else:
            out = pathlib.Path(folder)
            why = _usable(out, grid, steps, wall)
            if why:
                raise RuntimeError(f"{out}: not a finished venosus run of this case: {why}")
            source = f"read from {out}"
        s, hist = _read_venosus(out)
    t = hist["t_s"]
    p = {k: hist[f"p_{k}_mmHg"] for k in PROBE_NAMES}
    dr = {k: hist[f"dr_{k}_mm"] for k in PROBE_NAMES}
    dofs = s["dofs"]
    n = len(t)
    return {"code": "venosus", "name": _name("venosus", wall), "wall": wall, "grid": grid, "source": source,
            "steps": n, "dt_s": s["dt_s"],
            "cells": counts["fluid_cells"] + counts["solid_cells"], "mesh": counts,
            "dofs": dofs["fluid"] + dofs["solid"] + dofs["mesh_motion"], "dofs_split": dofs,
            "dofs_note": "fluid velocity + pressure, wall displacement, mesh motion (solved one after another)",
            "s_per_step": float(np.mean(hist["s_step"])),
            "cpu_s_per_step": None if cpu is None else cpu / n,
            "cpu_note": "CPU time of the whole venosus process / steps (set-up and output included)",
            "process_wall_s": wall_total, "iterations_per_step": s["mean_coupling_iterations"],
            "iterations": "coupling iterations (IQN-ILS, 10 steps reused)",
            "split_s_per_step": {"fluid": float(np.mean(hist["s_fluid"])), "solid": float(np.mean(hist["s_solid"]))},
            "summary_venosus": {k: s.get(k) for k in ("wave_speed_m_s", "max_dr_mid_mm", "max_p_mid_mmHg",
                                                      "mean_coupling_iterations", "max_coupling_iterations",
                                                      "fluid", "wall", "timing", "tolerance_absolute_m")},
            **summarise(t, p, dr, bench.length),
            "history": {"t_s": t.tolist(), **{f"p_{k}_Pa": (p[k] * MMHG).tolist() for k in PROBE_NAMES},
                        **{f"dr_{k}_m": (dr[k] * 1e-3).tolist() for k in PROBE_NAMES}}}


# -- ambit-fe --------------------------------------------------------------------------------------
def ambit_inputs(bench, msh: str, out: str) -> dict:
    """ambit's input dicts (SI units) for the tube; the control dict (maxtime, numstep) is the caller's."""
    return {
        "io": {"problem_type": "fsi", "mesh_domain": msh, "mesh_format": "gmsh", "mesh_dim": 3,
               "write_results_every": -1, "write_restart_every": -1, "output_path": out,
               "results_to_write": {"solid": [], "fluid": [], "ale": []}, "simname": "fsi_tube"},
        "solver": {"solve_type": "direct", "direct_solver": "mumps", "maxiter": 25,
                   # fields: solid u, fluid v, fluid p, multiplier, ALE d; the increment test is replaced
                   # by the relative one (see the module docstring): these tol_inc are never reached first
                   "tol_res": list(AMBIT_TOL_RES), "tol_inc": [1e-30] * 5},
        "time_solid": {"timint": "genalpha", "rho_inf_genalpha": 0.9, "eval_nonlin_terms": "midpoint"},
        "time_fluid": {"timint": "ost", "theta_ost": 1.0},
        "fem_solid": {"order_disp": 2, "quad_degree": 4, "incompressibility": "no"},
        "fem_fluid": {"order_vel": 2, "order_pres": 1, "quad_degree": 4},
        "fem_ale": {"order_disp": 2, "quad_degree": 4},
        "coupling": {"coupling_fsi": {"interface": [SURF["interface"]]}, "fsi_interface_motion": "fluid_governed",
                     "fsi_kinematic_coupling": "no_slip", "fsi_kinematic_quantity": "displacement",
                     "fsi_system": "neumann_neumann"},
        "mat_solid": {"MAT1": {"stvenantkirchhoff": {"Emod": bench.E, "nu": bench.nu},
                               "inertia": {"rho0": bench.wall_density}, "id": SOLID_ID}},
        "mat_fluid": {"MAT1": {"newtonian": {"eta": bench.mu}, "inertia": {"rho": bench.rho}, "id": FLUID_ID}},
        "mat_ale": {"MAT1": {"diffusion": {"D": 1.0}, "id": FLUID_ID}},
        "bc_solid": {"dirichlet": [{"id": [SURF["start"], SURF["end"]], "dir": "all", "val": 0.0}]},
        "bc_fluid": {"neumann": [{"id": [SURF["inlet"]], "dir": "normal_ref", "curve": 1}],
                     "stabilized_neumann": [{"id": [SURF["inlet"], SURF["outlet"]], "beta": 0.5 * bench.rho}]},
        "bc_ale": {"dirichlet": [{"id": [SURF["inlet"], SURF["outlet"]], "dir": "all", "val": 0.0}]},
    }


class _Newton:
    """ambit's convergence test, made relative: every field's increment <= RTOL x its first increment
    of the step (and ambit's absolute residual tolerances); records every iteration's norms."""

    def __init__(self, solnln, rtol: float):
        self.rtol, self.steps = rtol, []
        utils = solnln.solutils
        self._print, self._check = utils.print_nonlinear_iter, utils.check_converged
        utils.print_nonlinear_iter, utils.check_converged = self.print_iter, self.check

    def new_step(self):
        self.steps.append([])
        self.first = None

    def print_iter(self, it=0, resnorms=None, incnorms=None, header=False, ts=0, te=0, **kw):
        if not header and self.steps:
            self.steps[-1].append({"it": it, "res": dict(resnorms or {}), "inc": dict(incnorms or {}),
                                   "te": te, "ts": ts})
        return self._print(it, resnorms=resnorms, incnorms=incnorms, header=header, ts=ts, te=te, **kw)

    def check(self, resnorms, incnorms, tolerances, ptype=None):
        if self.first is None:
            self.first = dict(incnorms)
        tol = dict(tolerances)
        for k, v in self.first.items():
            tol[k] = self.rtol * v
        return self._check(resnorms, incnorms, tol, ptype=ptype)

    def report(self, names) -> dict:
        """Per field: the largest final / first increment ratio and final residual over the steps."""
        out = {}
        for i, name in enumerate(names, start=1):
            ratios, res = [], []
            for st in self.steps:
                incs = [r["inc"][f"inc{i}"] for r in st if r["inc"]]
                if incs and incs[0] > 0:
                    ratios.append(incs[-1] / incs[0])
                res.append(st[-1]["res"][f"res{i}"])
            out[name] = {"max_final_over_first_increment": max(ratios) if ratios else None,
                         "max_final_residual": max(res) if res else None}
        return out


def run_ambit(grid: str, steps: int) -> dict:
    from mpi4py import MPI

    import venosus.threed  # noqa: F401  (before dolfinx)
    from dolfinx import fem

    from venosus.threed.fsi_tube import GRIDS, TubeBenchmark
    from venosus.units import MMHG

    import ambit_fe
    from ambit_fe import ambit_main

    comm = MPI.COMM_WORLD
    bench = TubeBenchmark(steps=steps)
    h, h_wall = GRIDS[grid]
    L, dt = bench.length, bench.dt
    w_setup = time.perf_counter()
    ven = venosus_mesh_counts(comm, bench, h, h_wall)
    with tempfile.TemporaryDirectory(prefix="peer_ambit_fsi_") as tmp:
        folder = pathlib.Path(tmp)
        msh = folder / "tube.msh"
        if comm.rank == 0:
            gcells = write_tube_msh(bench, h, h_wall, msh)
        gcells = comm.bcast(gcells if comm.rank == 0 else None)
        inp = ambit_inputs(bench, str(msh), str(folder))

        class TimeCurves:  # tc1: the inlet traction along the outward normal, -P_in(t)
            def tc1(self, t):
                return -bench.inlet_pressure(t)

        log = folder / "ambit.log"
        with open(log, "w") as logf, contextlib.redirect_stdout(logf):
            try:
                amb = ambit_main.Ambit(
                    inp["io"], {"maxtime": steps * dt, "numstep": steps},
                    [[inp["time_solid"]], [inp["time_fluid"]]], inp["solver"],
                    [[inp["fem_solid"]], [inp["fem_fluid"]], [inp["fem_ale"]]],
                    [[inp["mat_solid"]], [inp["mat_fluid"]], [inp["mat_ale"]]],
                    [[inp["bc_solid"]], [inp["bc_fluid"]], [inp["bc_ale"]]],
                    time_curves=TimeCurves(), coupling_params=inp["coupling"])
                pb, ms = amb.mp, amb.ms
                pbs, pbf = pb.pbs, pb.pbf
                ms.solve_initial_state()  # ambit's consistent initial accelerations (the wall's is zero)
                newton = _Newton(ms.solnln, RTOL)
                # probe nodes: lumen-surface P2 nodes of the wall, lumen-wall P1 nodes of the fluid
                Vu, Qp = pbs.V_u, pbf.V_p
                su = fem.locate_dofs_topological(Vu, 2, _lumen_facets(pbs.mesh, bench))
                fp = fem.locate_dofs_topological(Qp, 2, _lumen_facets(pbf.mesh, bench))
                su = su[su < Vu.dofmap.index_map.size_local]
                fp = fp[fp < Qp.dofmap.index_map.size_local]
                Xu, Xp = Vu.tabulate_dof_coordinates()[su], Qp.tabulate_dof_coordinates()[fp]
                er = np.zeros_like(Xu)
                r = np.hypot(Xu[:, 0], Xu[:, 1])
                er[:, 0], er[:, 1] = Xu[:, 0] / r, Xu[:, 1] / r
                masks = {k: (np.abs(Xu[:, 2] - f * L) <= 0.5 * h, np.abs(Xp[:, 2] - f * L) <= 0.5 * h)
                         for k, f in zip(PROBE_NAMES, (0.25, 0.5, 0.75))}
                nodes = {"interface_displacement_nodes": int(comm.allreduce(len(su))),
                         "interface_pressure_nodes": int(comm.allreduce(len(fp)))}

                def mean(values, mask):
                    s, n = comm.allreduce(float(np.sum(values[mask]))), comm.allreduce(int(np.sum(mask)))
                    return s / n

                def probe():
                    u = pbs.u.x.array.reshape(-1, 3)[su]
                    radial = np.einsum("ij,ij->i", u, er)
                    p = pbf.p.x.array[fp]
                    return ({k: mean(p, mp) for k, (_, mp) in masks.items()},
                            {k: mean(radial, mu) for k, (mu, _) in masks.items()})

                logf.flush()
                wall = cpu = 0.0
                its, step_s = 0, []
                t_, P, D = [], {k: [] for k in PROBE_NAMES}, {k: [] for k in PROBE_NAMES}
                setup_s = time.perf_counter() - w_setup
                for N in range(1, steps + 1):
                    t = N * dt
                    newton.new_step()
                    w0, c0 = time.perf_counter(), time.process_time()
                    pb.evaluate_pre_solve(t, N, dt)
                    ms.solve_nonlinear_problem(t, N)
                    pb.evaluate_post_solve(t, N)
                    w1, c1 = time.perf_counter(), time.process_time()
                    its += ms.solnln.ni
                    pr, dr = probe()
                    t_.append(t)
                    for k in PROBE_NAMES:
                        P[k].append(pr[k]), D[k].append(dr[k])
                    w2, c2 = time.perf_counter(), time.process_time()
                    pb.update()
                    w3, c3 = time.perf_counter(), time.process_time()
                    step_s.append((w1 - w0) + (w3 - w2))
                    wall += step_s[-1]
                    cpu += (c1 - c0) + (c3 - c2)
                    if comm.rank == 0:
                        print(f"STEP {N} t={t:.6g} p_mid={pr['mid']:.6g} Pa dr_mid={dr['mid']:.6g} m "
                              f"ni={ms.solnln.ni} {step_s[-1]:.2f} s", file=sys.stderr, flush=True)
                dofs = pb.numdof
                dofs_split = {"solid_u": pbs.numdof, "fluid_v_p": pbf.numdof, "ale_d": pb.pba.numdof,
                              "multiplier": pb.lm.x.petsc_vec.getSize()}
                newton_report = newton.report(pb.var_names)
                total = time.perf_counter() - w_setup
            except Exception as exc:
                logf.flush()
                tail = log.read_text().splitlines()[-15:] if log.exists() else []
                raise RuntimeError(f"{type(exc).__name__}: {exc}\n" + "\n".join(tail)) from exc
            finally:
                logf.flush()
                if os.environ.get("PEER_FSI_AMBIT_LOG") and comm.rank == 0:  # keep ambit's own output
                    pathlib.Path(os.environ["PEER_FSI_AMBIT_LOG"]).write_text(log.read_text())
    checks = {"fluid_cells": gcells["fluid"], "solid_cells": gcells["solid"], **nodes}
    mismatch = {k: (checks[k], ven[k]) for k in checks if checks[k] != ven[k]}
    if mismatch:
        raise RuntimeError(f"the ambit mesh differs from venosus' tube_meshes (ambit, venosus): {mismatch}")
    te = sum(r["te"] for st in newton.steps for r in st) / steps
    ts = sum(r["ts"] for st in newton.steps for r in st) / steps
    p_mmHg = {k: np.array(P[k]) / MMHG for k in PROBE_NAMES}
    dr_mm = {k: np.array(D[k]) * 1e3 for k in PROBE_NAMES}
    settings = {k: v for k, v in inp.items() if k != "io"}
    settings["io"] = {k: v for k, v in inp["io"].items() if k not in ("mesh_domain", "output_path")}
    settings["control"] = {"maxtime": steps * dt, "numstep": steps}
    settings["inlet_curve"] = "tc1(t) = -P_in(t) (normal traction): -1333.2 Pa for t <= 3 ms, then 0"
    settings["convergence"] = (f"relative increment test per field: ||dx_i|| <= {RTOL:g} ||dx_i first of the step|| "
                               f"(replacing tol_inc), and ||r_i|| <= tol_res (absolute, SI)")
    settings["linear_solver"] = "MUMPS LU of the merged (nest -> AIJ) monolithic matrix, every Newton iteration"
    return {"code": "ambit-fe", "grid": grid, "steps": steps, "dt_s": dt,
            "cells": checks["fluid_cells"] + checks["solid_cells"], "mesh": checks,
            "dofs": dofs, "dofs_split": dofs_split,
            "dofs_note": "one monolithic system: wall displacement, fluid velocity + pressure, multiplier, ALE",
            "s_per_step": wall / steps, "cpu_s_per_step": cpu / steps,
            "iterations_per_step": its / steps, "iterations": "Newton iterations (monolithic)",
            "max_s_step": max(step_s), "setup_s": setup_s, "total_s": total,
            "split_s_per_step": {"assembly": te, "solve": ts},
            "split_note": "ambit's own te (residual, Jacobian, nest -> AIJ merge) and ts (MUMPS) columns",
            "newton": newton_report,
            "newton_iterations": [len([r for r in st if r["inc"]]) for st in newton.steps],
            **summarise(t_, p_mmHg, dr_mm, L),
            "ambit_version": getattr(ambit_fe, "__version__", None) or dist_version("ambit-fe"),
            "ambit_settings": settings,
            "history": {"t_s": t_, **{f"p_{k}_Pa": list(map(float, P[k])) for k in PROBE_NAMES},
                        **{f"dr_{k}_m": list(map(float, D[k])) for k in PROBE_NAMES}}}


# -- driver ----------------------------------------------------------------------------------------
def _name(code: str, wall: str | None = None) -> str:
    """A row's name: the code, with venosus' wall material where it is not the benchmark's."""
    return code if code != "venosus" or wall in (None, "linear") else f"venosus ({wall} wall)"


def _key(row: dict) -> str:
    return row.get("name") or _name(row["code"], row.get("wall"))


def _row(spec: dict) -> dict:
    if spec["code"] == "venosus":
        return run_venosus(spec["grid"], spec["steps"], spec.get("venosus_dir"), spec.get("wall", "linear"))
    return run_ambit(spec["grid"], spec["steps"])


def run_row(spec: dict, timeout: float) -> dict:
    """One row in its own process (clean PETSc options, memory and timings); its stderr (ambit's
    progress, one line a step) goes to a log file, to follow a long run."""
    return _run_row(__file__, spec, timeout, progress=_key(spec), tail=25, skip=lambda m: m.startswith("STEP "))


def differences(ven: dict, amb: dict) -> dict:
    """Max-norm of ``amb`` - ``ven`` (ambit - venosus) over the common steps, relative to ``ven``'s peak |value|."""
    hv, ha = ven["history"], amb["history"]
    n = min(len(hv["t_s"]), len(ha["t_s"]))
    if n == 0 or not np.allclose(hv["t_s"][:n], ha["t_s"][:n], rtol=1e-9, atol=1e-12):
        return {"error": "the two histories are not on the same time levels"}
    out = {"steps_compared": n}
    for k in PROBE_NAMES:
        for q in ("dr", "p"):
            key = f"{q}_{k}_{'m' if q == 'dr' else 'Pa'}"
            v, a = np.asarray(hv[key][:n]), np.asarray(ha[key][:n])
            out[f"{q}_{k}"] = float(np.max(np.abs(a - v)) / np.max(np.abs(v)))
    out["wave_speed"] = (None if not (ven["wave_speed_m_s"] and amb["wave_speed_m_s"])
                         else amb["wave_speed_m_s"] / ven["wave_speed_m_s"] - 1)
    out["definition"] = ("max over steps |other - reference| / max over steps |reference| of each probe history; "
                         "wave_speed: other / reference - 1")
    return out


def _fmt(row: dict) -> str:
    if "error" in row:
        return f"| {_key(row)} | {row['grid']} | | | failed: {row['error'][:200]} | | | | | | |"
    cpu = row.get("cpu_s_per_step")
    c = row["wave_speed_m_s"]
    return (f"| {_key(row)} | {row['grid']} | {row['cells']} | {row['dofs']} | {row['s_per_step']:.2f} | "
            f"{'n/a' if cpu is None else f'{cpu:.2f}'} | {row['iterations_per_step']:.2f} | "
            f"{row['max_dr_mid_um']:.2f} | {row['t_max_dr_mid_ms']:.1f} | {row['max_p_mid_mmHg']:.3f} | "
            f"{'n/a' if c is None else f'{c:.3f}'} |")


def main(argv=None) -> int:
    from venosus.threed.fsi_tube import GRIDS, TubeBenchmark  # no DOLFINx

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", default="coarse", choices=sorted(GRIDS))
    ap.add_argument("--steps", type=int, default=TubeBenchmark().steps, help="time steps of 0.1 ms (default 100)")
    ap.add_argument("--only", choices=("venosus", "ambit"))
    ap.add_argument("--venosus-dir", help="read venosus' row from this finished 'venosus fsi tube' run "
                    f"(default: {DEFAULT_VENOSUS_DIR.relative_to(ROOT)} when it is one of this case, else run it)")
    ap.add_argument("--venosus-wall", default="linear", choices=("linear", "svk"),
                    help="venosus' wall material: linear (the benchmark's, default) or svk (St. Venant-Kirchhoff, "
                         "ambit's): a row of its own")
    ap.add_argument("--timeout", type=float, default=6 * 3600, help="per row, s")
    ap.add_argument("--out", default=str(pathlib.Path(__file__).parent / "results" / "peer_fsi_tube.json"))
    ap.add_argument("--append", action="store_true",
                    help="keep the rows already in --out (same grid and steps) that this run does not redo")
    ap.add_argument("--row", help=argparse.SUPPRESS)  # internal: run one row, print it as JSON
    args = ap.parse_args(argv)
    if args.row:
        print("ROW " + json.dumps(_row(json.loads(args.row))), flush=True)
        return 0

    base = {"grid": args.grid, "steps": args.steps}
    plan = []
    if args.only != "ambit":
        vdir = args.venosus_dir
        if vdir is None and (DEFAULT_VENOSUS_DIR / "summary.json").is_file():
            why = _usable(DEFAULT_VENOSUS_DIR, args.grid, args.steps, args.venosus_wall)
            if why is None:
                vdir = str(DEFAULT_VENOSUS_DIR)
            else:
                print(f"{DEFAULT_VENOSUS_DIR} is not a run of this case ({why}): venosus is run", flush=True)
        plan.append({"code": "venosus", "wall": args.venosus_wall, **base, "venosus_dir": vdir})
    ambit = have_ambit()
    if args.only != "venosus":
        if ambit:
            plan.append({"code": "ambit-fe", **base})
        else:
            print(f"ambit-fe is not installed: its row is skipped (install it with {INSTALL_HINT})", flush=True)
    print(f"3D flexible tube (FSI), grid {args.grid} {GRIDS[args.grid]} m, {args.steps} steps of "
          f"{TubeBenchmark().dt * 1e3:g} ms, coupling tolerance {RTOL:g}")
    print()
    head = ("| code | grid | cells | dofs | s/step | CPU s/step | it./step | max dr_mid (um) | t of max dr_mid (ms) "
            "| max p_mid (mmHg) | wave speed (m/s) |")
    print(head)
    print("|" + "---|" * head.count(" | ") + "---|", flush=True)
    rows = run_plan(plan, args.timeout, run_row, _fmt)
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    commands = []
    if args.append and out.exists():
        rows, commands, kept = appended(out, rows, lambda m: m.get("grid") == args.grid and m.get("steps") == args.steps,
                                        _key)
        if kept is None:
            print(f"{out} is of another case: not appended to, overwritten")
        else:
            print(f"kept {len(kept)} row(s) of {out}: " + ", ".join(_key(r) for r in kept))
            for r in kept:
                print(_fmt(r))
    by = {_key(r): r for r in rows if "error" not in r}
    diff = {}
    # (other, reference): ambit against each venosus row, and venosus' St. Venant-Kirchhoff wall against its linear one
    pairs = [("ambit-fe", v) for v in by if v.startswith("venosus")]
    pairs += [(v, "venosus") for v in by if v.startswith("venosus (")]
    for other, ref in pairs:
        if other not in by or ref not in by:
            continue
        d = diff[f"{other} vs {ref}"] = differences(by[ref], by[other])
        if "error" in d:
            print(f"\n{other} vs {ref}: {d['error']}")
            continue
        print(f"\n{other} - {ref} over {d['steps_compared']} steps, max-norm relative to the peak of {ref}:")
        for k in PROBE_NAMES:
            print(f"  z = {k.replace('_', ' ')}: dr {d[f'dr_{k}']:.2%}, p {d[f'p_{k}']:.2%}")
        if d["wave_speed"] is not None:
            print(f"  wave speed: {d['wave_speed']:+.2%}")
        d["s_per_step_ratio"] = by[other]["s_per_step"] / by[ref]["s_per_step"]
        print(f"  s/step {other} / {ref}: {d['s_per_step_ratio']:.2f}")
    command = " ".join(["benchmarks/peer_fsi_tube.py", *(sys.argv[1:] if argv is None else argv)])
    bench = TubeBenchmark(steps=args.steps)
    meta = {"command": command, "commands": commands + [command], "grid": args.grid, "steps": args.steps,
            "h_m": GRIDS[args.grid], "dt_s": bench.dt, "coupling_tolerance": RTOL,
            "benchmark": {k: getattr(bench, k) for k in ("length", "radius", "thickness", "E", "nu", "wall_density",
                                                         "rho", "mu", "pressure", "pulse")},
            "venosus_commit": venosus_tree(), **machine(ambit),
            "timed": "the time steps only (venosus: run.step(), all coupling iterations; ambit-fe: pre-solve, "
                     "Newton, post-solve and update); meshing, form compilation and probing excluded"}
    out.write_text(json.dumps({"meta": meta, "differences": diff or None, "rows": rows}, indent=1) + "\n")
    print(f"\nrows written to {out}")
    return 0 if all("error" not in r for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
