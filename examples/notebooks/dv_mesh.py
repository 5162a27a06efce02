# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # The 3D DV bifurcation: geometry and mesh of case 2 on grid 1 (thesis Sec. 8.2)
#
# The 3D model (docs/threed.md) is a parametric bifurcation after thesis Fig. 8.2: the intra-abdominal
# umbilical vein (IUV) bends into the left portal vein (LPV), and the ductus venosus (DV) leaves at the
# bend through a narrow isthmus that widens as a cone to its outlet. Lengths and the bend come from
# Table 8.1, diameters and branch angles from a row of Table 8.4. The figure itself is lost, so the
# construction is a documented choice (`venosus.threed.geometry`).
#
# The geometry needs only numpy; the mesh needs the optional 3D stack (gmsh, DOLFINx with MPI:
# `pip install -e '.[threed]'`). Meshing grid 1 takes about half a minute.

# %%
import tempfile
from pathlib import Path

import numpy as np

import venosus

out = Path(tempfile.mkdtemp(prefix="venosus-dv-"))  # every file of this notebook goes here

geom = venosus.Bifurcation.from_case(2)  # the reference case of Table 8.4
row = venosus.thesis.table_8_4_row(2).inputs
print(f"D_IUV {geom.D_IUV} mm, D_DVin {geom.D_DVin} mm, D_DVout {geom.D_DVout} mm, D_LPV {geom.D_LPV} mm; "
      f"L_IUV {geom.L_IUV}, L_DV {geom.L_DV}, L_LPV {geom.L_LPV} mm; bend R0 {geom.R0} mm through {geom.beta0} deg")
print(f"the DV leaves the IUV lumen at s_in = {geom.s_in} mm from the bend start; wall thickness (D/H of "
      f"Sec. 8.2.2, mm):", {k: round(v, 3) for k, v in geom.wall_thickness().items()})
for name, (centre, normal, radius) in geom.faces().items():
    print(f"face Gamma_{name}: centre {np.round(centre, 2)} mm, radius {radius} mm")

# %% [markdown]
# ## The isthmus calibration
#
# In the thesis $D_{DVin}$ is the mean diameter of three cross-sections over the 2 mm Doppler sample
# volume at the DV inlet (Fig. 8.2 note, Sec. 8.2.2). The cone widens over that volume and the notch
# fillet (radius 0.3 mm, a choice) widens the first section, so a tube built with $D_{DVin}$ would be
# too wide there. `venosus.threed.mesh.calibrated` measures the three cuts on the solid model and
# narrows the built isthmus until their mean equivalent diameter $\sqrt{4A/\pi}$ is $D_{DVin}$.

# %%
import pytest  # noqa: E402

pytest.importorskip("mpi4py.MPI", reason="the mesh needs the 3D stack: pip install -e '.[threed]'")
pytest.importorskip("dolfinx", reason="the mesh needs the 3D stack: pip install -e '.[threed]'")
pytest.importorskip("gmsh", reason="the mesh needs the 3D stack: pip install -e '.[threed]'")
import gmsh  # noqa: E402
import ufl  # noqa: E402
from dolfinx import fem  # noqa: E402
from mpi4py import MPI  # noqa: E402

from venosus.threed import mesh  # noqa: E402

comm = MPI.COMM_WORLD
geom, calibration = mesh.calibrated(comm, geom)
print(f"built isthmus D_isthmus = {geom.D_isthmus:.3f} mm after {calibration['iterations']} iterations; "
      f"sample-volume mean diameter {calibration['D_sv_mm']:.4f} mm (target D_DVin = {geom.D_DVin} mm)")

# %% [markdown]
# ## The mesh
#
# Second-order tetrahedra (P2-P1 Taylor-Hood needs simplices; curved facets make pipe flow accurate),
# sized by the distance to the wall, $h(d) = \min(h_{wall} + k d, h_{max})$; grid levels 1-4 were scaled to
# come near the cell counts of Table 8.5 (4 392, 28 304, 139 278, 320 536). Faces are tagged
# $\Gamma_{IUV}$ = 1, $\Gamma_{DV}$ = 2, $\Gamma_{LPV}$ = 3, wall = 4. The XDMF file opens in ParaView.

# %%
data, facts = venosus.bifurcation_mesh(comm, geom, 1)
mesh.write_xdmf(out / "case2_grid1_bifurcation.xdmf", data)
print(f"grid 1: {facts['cells']} cells (Table 8.5: 4 392), scaled-Jacobian quality min "
      f"{facts['quality_min']:.3f}, mean {facts['quality_mean']:.3f}; mesh in {out}")

ds = ufl.Measure("ds", domain=data.mesh, subdomain_data=data.facet_tags)
one = fem.Constant(data.mesh, 1.0)
face_area = {name: comm.allreduce(fem.assemble_scalar(fem.form(one * ds(tag))), op=MPI.SUM)
             for name, tag in mesh.TAGS.items() if name != "wall"}
volume = comm.allreduce(fem.assemble_scalar(fem.form(one * ufl.dx(domain=data.mesh))), op=MPI.SUM)
gmsh.initialize()
try:
    cad_volume = mesh.cad_volume(geom) * 1e-9  # mm^3 -> m^3
finally:
    gmsh.finalize()
diameters = {"IUV": row["D_IUV_mm"], "DV": row["D_DVout_mm"], "LPV": row["D_LPV_mm"]}
for name, a in face_area.items():
    exact = np.pi * (diameters[name] * 1e-3) ** 2 / 4
    print(f"Gamma_{name}: {a * 1e6:.4f} mm^2 on the mesh, pi D^2/4 = {exact * 1e6:.4f} mm^2")
print(f"lumen volume {volume * 1e9:.2f} mm^3 on the mesh, {cad_volume * 1e9:.2f} mm^3 on the solid model")

# %% [markdown]
# ## Check
#
# Against Table 8.4 and closed forms: each end face of the mesh has the area $\pi D^2/4$ of its
# Table 8.4 diameter within 0.2 % (curved P2 facets on a circle); the sample volume's mean diameter is
# Table 8.4's $D_{DVin}$ = 1.6 mm within the calibration's 0.2 %; the mesh fills the solid model's
# volume within 0.1 %; it has no inverted cells; and its size is within 50 % of Table 8.5's grid 1
# (4 392 cells: the thesis' grid family, with wedge layers at the wall, is not the same).

# %%
for name, a in face_area.items():
    exact = np.pi * (diameters[name] * 1e-3) ** 2 / 4
    assert abs(a / exact - 1) < 2e-3, (name, a, exact)
assert calibration["converged"] and abs(calibration["D_sv_mm"] / row["D_DVin_mm"] - 1) < 2e-3, calibration
assert abs(volume / cad_volume - 1) < 1e-3, (volume, cad_volume)
assert facts["quality_min"] > 0
assert abs(facts["cells"] / 4392 - 1) < 0.5, facts["cells"]
print("the case-2 grid-1 mesh has the Table 8.4 faces, the calibrated sample volume and the solid's volume")
