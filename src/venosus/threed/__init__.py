"""The 3D model of the IUV / DV / LPV bifurcation (thesis chapter 8); DOLFINx and gmsh are imported
only inside the functions that need them.

- :mod:`venosus.threed.geometry`, :mod:`venosus.threed.cad`: the parametric bifurcation (Fig. 8.2,
  Tables 8.1 and 8.4) and its isthmus calibration
- :mod:`venosus.threed.mesh`: gmsh meshes with tagged faces (grid levels 1-4, Table 8.5)
- :mod:`venosus.threed.fluid`, :mod:`venosus.threed.linsolve`: P2-P1 Navier-Stokes, monolithic (lagged LU,
  direct, Krylov); :mod:`venosus.threed.schur`: the Krylov split's Schur complement approximations (pressure
  convection-diffusion, Cahouet-Chabard); :mod:`venosus.threed.split_matrix`: constant matrix parts assembled once; :mod:`venosus.threed.choices`:
  the solver and scheme names; :mod:`venosus.threed.interface_solve`: the implicit lumped-end coupling
- :mod:`venosus.threed.coupling`, :mod:`venosus.threed.ends`: the implicit lumped ends (Table 8.3)
- :mod:`venosus.threed.post`, :mod:`venosus.threed.report`: sections, and the Table 8.4 numbers
  (through :mod:`venosus.clinical`)
- :mod:`venosus.threed.pipe`, :mod:`venosus.threed.cfd`: verification tubes and the bifurcation run
- :mod:`venosus.threed.solid`, :mod:`venosus.threed.solid_tube`: the static hyperelastic wall solid
  (Eq. 8.12, Table 8.2) and its straight-tube check; :mod:`venosus.threed.solid_dynamic`: the same wall
  with inertia, for FSI, on :mod:`venosus.threed.solid_alpha` (the generalised-alpha method and the
  walls' shared time step)
- :mod:`venosus.threed.mesh_motion`: ALE mesh motion by harmonic extension, with the grid velocity,
  sliding end faces and a cell-quality check
- partitioned FSI (with :mod:`venosus.coupling`): :mod:`venosus.threed.fsi_tube` (the 3D flexible-tube
  benchmark and its conforming meshes), :mod:`venosus.threed.fsi_mesh` (the fluid and solid parts of
  one conforming mesh), :mod:`venosus.threed.fsi_interface` (the interface nodes in one global order),
  :mod:`venosus.threed.fsi_solvers` (the fluid on its moving mesh and the wall as coupling solvers; the
  face laws of the fluid's ends), :mod:`venosus.threed.solid_elastic` (the clamped linear / Saint
  Venant-Kirchhoff wall with inertia), :mod:`venosus.threed.fsi_run` (the coupled tube and its probes)
- :mod:`venosus.threed.wall_static`: the static analysis of the bifurcation's wall, Zc(P) per interface (Fig. 8.5)
- :mod:`venosus.threed.calibration`: the reference-case calibration of the lumped ends (Sec. 8.2.2)
"""

# h5py before DOLFINx: once DOLFINx's HDF5 is in use (an XDMF written), a first ``import h5py`` fails in
# its type initialisation ("Not a datatype"); loading h5py's HDF5 first avoids it (measured: the 1D
# results reader after a 3D pipe run, tests/test_api.py after tests/threed/test_pipe.py)
import h5py as _h5py  # noqa: E402,F401

