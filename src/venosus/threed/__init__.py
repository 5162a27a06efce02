"""The 3D model of the IUV / DV / LPV bifurcation (thesis chapter 8); DOLFINx and gmsh are imported
only inside the functions that need them.

- :mod:`venosus.threed.geometry`, :mod:`venosus.threed.cad`: the parametric bifurcation (Fig. 8.2,
  Tables 8.1 and 8.4) and its isthmus calibration
- :mod:`venosus.threed.mesh`: gmsh meshes with tagged faces (grid levels 1-4, Table 8.5)
- :mod:`venosus.threed.fluid`, :mod:`venosus.threed.linsolve`: P2-P1 Navier-Stokes with the lagged-LU solver
- :mod:`venosus.threed.coupling`, :mod:`venosus.threed.ends`: the implicit lumped ends (Table 8.3)
- :mod:`venosus.threed.post`, :mod:`venosus.threed.report`: sections, and the Table 8.4 numbers
  (through :mod:`venosus.clinical`)
- :mod:`venosus.threed.pipe`, :mod:`venosus.threed.cfd`: verification tubes and the bifurcation run
"""
