"""Cross-section quantities of a velocity field (Eqs. 8.1-8.5, 8.8).

A section is a disc (centre, unit normal along the flow, bounding radius). It is sampled on a
Cartesian grid of ``n x n`` points in its plane; points outside the mesh (outside the lumen) carry
no weight, so the area A is the measure of the lumen cut by the plane. Only the connected part of
the cut that contains the centre (or, if the centre is outside, the largest part) counts, so a
section disc that reaches into a neighbouring vessel (the IUV next to the DV isthmus) does not pick
it up. ``Q = sum (u.n) dA``,
``Vmax = max (u.n)`` (Eq. 8.3), ``Vmean = Q / A`` (Eq. 8.2) and ``h = Vmean / Vmax`` (Eq. 8.4,
:func:`venosus.clinical.indices.velocity_coefficient`). Cycle means, h-bar and PIV (Eqs. 8.5-8.8) of
the recorded histories are :mod:`venosus.clinical` (:mod:`venosus.threed.report`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from mpi4py import MPI

from venosus.clinical.indices import velocity_coefficient


@dataclass(frozen=True)
class Section:
    centre: np.ndarray
    normal: np.ndarray
    radius: float


class SectionSampler:
    """Evaluates u.n on the grid points of a section; built once per mesh and section."""

    def __init__(self, mesh, section: Section, n: int = 80):
        from dolfinx import geometry
        from scipy import ndimage

        c = np.asarray(section.centre, float)
        nrm = np.asarray(section.normal, float) / np.linalg.norm(section.normal)
        e1 = np.cross(nrm, [0.0, 0.0, 1.0])
        if np.linalg.norm(e1) < 1e-8:
            e1 = np.cross(nrm, [0.0, 1.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(nrm, e1)
        s = (np.arange(n) + 0.5) / n * 2 - 1
        a, b = np.meshgrid(s, s)
        keep = a**2 + b**2 <= 1.0
        pts = c + section.radius * (a[keep, None] * e1 + b[keep, None] * e2)
        self.dA = (2 * section.radius / n) ** 2
        self.normal, self.comm = nrm, mesh.comm
        tree = geometry.bb_tree(mesh, mesh.topology.dim)
        cand = geometry.compute_collisions_points(tree, pts)
        cells = geometry.compute_colliding_cells(mesh, cand, pts)
        # each point on the first rank that owns a cell containing it
        local = np.array([len(cells.links(i)) > 0 for i in range(len(pts))])
        rank = np.where(local, mesh.comm.rank, mesh.comm.size)
        owner = np.empty_like(rank)
        mesh.comm.Allreduce(rank, owner, op=MPI.MIN)
        inside = owner < mesh.comm.size
        grid = np.zeros((n, n), dtype=bool)
        grid[keep] = inside
        labels, count = ndimage.label(grid)
        if count > 1:
            lab = labels[keep]
            centre = labels[n // 2, n // 2] or labels[(n - 1) // 2, (n - 1) // 2]
            if centre == 0:
                centre = 1 + int(np.argmax(np.bincount(lab[lab > 0])[1:]))
            inside &= lab == centre
        mine = (owner == mesh.comm.rank) & inside
        self.idx = np.flatnonzero(mine)
        self.points = pts[self.idx]
        self.cells = np.array([cells.links(i)[0] for i in self.idx], dtype=np.int32)
        self.area = float(np.count_nonzero(inside)) * self.dA
        self.coords = np.column_stack([(pts - c) @ e1, (pts - c) @ e2])
        self.centre, self.basis = c, (e1, e2)
        self.n, self.keep = n, keep  # the sampling grid, for images of the section

    def normal_velocity(self, u) -> np.ndarray:
        """u.n at all section points inside the lumen (gathered on every rank; NaN outside)."""
        vals = np.zeros(0) if len(self.idx) == 0 else u.eval(self.points, self.cells) @ self.normal
        out = np.full(len(self.coords), np.nan)
        for idx, v in self.comm.allgather((self.idx, vals)):
            out[idx] = v
        return out

    def measure(self, u) -> dict[str, float]:
        """Q (m^3/s), A (m^2), Vmax and Vmean (m/s), h (-) of the section."""
        un = self.normal_velocity(u)
        inside = np.isfinite(un)
        Q = float(np.sum(un[inside]) * self.dA)
        vmax = float(np.max(un[inside])) if inside.any() else float("nan")
        vmean = Q / self.area if self.area > 0 else float("nan")
        return {"Q": Q, "A": self.area, "Vmax": vmax, "Vmean": vmean,
                "h": velocity_coefficient(vmean, vmax) if vmax > 0 else float("nan")}


def jet_offset(coords: np.ndarray, un: np.ndarray, direction, radius: float) -> float:
    """Where the jet sits on a section: the momentum-flux centroid of the forward flow,
    ``sum (u.n)^2 x / sum (u.n)^2`` over the points with u.n > 0 (``coords`` in the section plane, m),
    projected on the in-plane ``direction`` and divided by the lumen's equivalent ``radius``: 0 for a
    centred (axisymmetric) profile, > 0 when the jet leans along ``direction`` (at most 1)."""
    d = np.asarray(direction, float)
    d = d / np.linalg.norm(d)
    w = np.where(np.isfinite(un) & (un > 0), un, 0.0) ** 2
    if not w.sum() > 0:
        return float("nan")
    return float((w @ (np.asarray(coords, float) @ d)) / w.sum() / radius)
