"""The face quantities of Eq. 8.18 that every flow solver of :mod:`venosus.threed` reports the same way:
global scalar assembly, the mean normal of a face, its area ``A**`` and mean pressure ``P*``.

:class:`FaceQuantities` is a mixin; the solver sets ``mesh``, ``ds`` (the facet measure with the
face tags), ``_area`` (name -> area, m^2) and ``_parea`` (name -> compiled form of the pressure
integrated over the face), and defines ``flow`` (its own definition of the face flow)."""

from __future__ import annotations

import numpy as np
from dolfinx import fem
from mpi4py import MPI


class FaceQuantities:
    def _assemble(self, form) -> float:
        """A compiled scalar form summed over all ranks."""
        return self.mesh.comm.allreduce(fem.assemble_scalar(form), op=MPI.SUM)

    def _face_normal(self, tag, n):
        """The mean unit normal ``n`` (a UFL facet normal) over the faces tagged ``tag``."""
        return np.array([self._assemble(fem.form(n[i] * self.ds(tag))) for i in range(3)]) / \
            self._assemble(fem.form(fem.Constant(self.mesh, 1.0) * self.ds(tag)))

    def area(self, name: str) -> float:
        """A** of Eq. 8.18 (m^2)."""
        return self._area[name]

    def mean_pressure(self, name: str) -> float:
        """P* of Eq. 8.18 (Pa): mean pressure over face ``name``."""
        return self._assemble(self._parea[name]) / self._area[name]
