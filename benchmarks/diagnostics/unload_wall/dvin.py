"""The DV-inlet diameter of the saved 9.84 mmHg state two ways: about the section's reference centre
(dv unload before 2026-12-25) and about the ring's translated centre; and how far each section moved."""
from mpi4py import MPI
from common import DIR, log, wall_of_iteration_2
import numpy as np
import venosus.threed  # noqa
from dolfinx import fem
from venosus.threed.dv_fsi import SectionDiameter
from venosus.threed.unloaded import DVIN_SECTIONS
from venosus.units import MM

comm, geom, wall = wall_of_iteration_2()
wall.w.x.array[:] = np.load(f"{DIR}/state_9.84.npy")
V, umap = wall.W.sub(0).collapse()
inner = fem.locate_dofs_topological(V, 2, wall.facet_tags.find(wall.inner))
X = V.tabulate_dof_coordinates()[inner]
u = wall.w.x.array[np.asarray(umap)].reshape(-1, 3)[inner]
for name in DVIN_SECTIONS:
    c, nrm, _ = geom.sections()[name]
    g = SectionDiameter(name, X, c * MM, nrm, geom.dv_radius(float(np.dot(c, geom.dv_direction))) * MM)
    d = g.X + u[g.mask] - g.centre
    d -= np.outer(d @ g.normal, g.normal)
    shift = (u[g.mask] - np.outer(u[g.mask] @ g.normal, g.normal)).mean(axis=0)
    about_moved = 2 * np.mean(np.linalg.norm(d - shift, axis=1))  # SectionDiameter.diameter since 2026-12-25
    about_fixed = 2 * np.mean(np.linalg.norm(d, axis=1))  # its value before
    assert abs(g.diameter(u) - about_moved) <= 1e-12 * about_moved
    print(f"{name}: reference D {g.reference / MM:.3f} mm; loaded about the reference centre {about_fixed / MM:.3f} mm "
          f"(ratio {about_fixed / g.reference:.3f}); about the moved ring {about_moved / MM:.3f} mm "
          f"(ratio {about_moved / g.reference:.3f}); ring shift {np.round(shift / MM, 3)} mm")
