"""The fluid-solid interface of conforming meshes: one global node order for both sides, on every rank.

A partitioned coupling (:mod:`venosus.coupling`) works on interface vectors. Here these are
*replicated*: every MPI rank holds the whole interface vector, in one canonical node order, and runs
the coupling algorithm on it identically (the interface is a surface, small against the volumes:
about 5 k nodes for the fine flexible tube). Each side maps its own dofs on the interface to that
order:

* :meth:`InterfaceNodes.gather` collects the values of the rank's owned interface dofs from every rank
  into the global vector (``allgather``);
* :meth:`InterfaceNodes.scatter` takes the rank's dofs (owned and ghosts) from the global vector.

The canonical order is the lexicographic order of one side's node coordinates; the other side is
built with ``reference=`` that side's coordinates and finds each of its nodes in them (a k-d tree,
within ``1e-9`` of the interface's extent: the meshes of :func:`venosus.threed.fsi_tube.tube_meshes`
share their interface nodes, and the two dof layouts give their coordinates to round-off). A node
that is not found, or a different number of nodes, is an :class:`~venosus.errors.InputError`
("non-conforming interface"); :func:`match` checks two sides against each other.
"""

from __future__ import annotations

import numpy as np

from venosus.errors import InputError


class InterfaceNodes:
    """The dofs of a space ``V`` (scalar or blocked) on the facets ``facets`` of its mesh, in the
    canonical global order: the lexicographic order of the node coordinates, or, with ``reference``
    (the canonical coordinates of the other side, ``(n, 3)``), that order. ``name`` names the side in
    errors; ``tolerance`` (relative to the interface's extent) is how far two copies of a node may lie
    apart (the dof coordinates of two meshes agree to round-off, not bit for bit)."""

    def __init__(self, V, facets: np.ndarray, name: str, reference: np.ndarray | None = None,
                 tolerance: float = 1e-9):
        from dolfinx import fem
        from scipy.spatial import cKDTree

        self.name, self.comm = name, V.mesh.comm
        fdim = V.mesh.topology.dim - 1
        dofs = np.asarray(fem.locate_dofs_topological(V, fdim, np.asarray(facets, np.int32)), dtype=np.int64)
        X = V.tabulate_dof_coordinates()
        n_owned = V.dofmap.index_map.size_local
        self.dofs = dofs                                  # local block dofs on the interface (with ghosts)
        self.owned = dofs[dofs < n_owned]
        allX = np.concatenate(self.comm.allgather(X[self.owned]))
        if len(allX) == 0:
            raise InputError(f"{name}: the interface has no nodes (check the facet tag)")
        self.scale = float(np.ptp(allX, axis=0).max()) or 1.0
        self.tol = tolerance * self.scale
        if reference is None:
            order = np.lexsort(np.round(allX / self.tol).T[::-1])
            reference = allX[order]
        elif len(reference) != len(allX):
            raise InputError(f"non-conforming interface: the {name} has {len(allX)} interface nodes, the other "
                             f"side {len(reference)}")
        self.X = np.asarray(reference, float)              # the canonical node coordinates
        self.size = len(self.X)
        self._tree = cKDTree(self.X)
        if len(self._tree.query_pairs(self.tol)):
            raise InputError(f"{name}: interface nodes coincide (within {tolerance:g} of the interface's extent)")
        self.index = self.locate(X[dofs])                  # canonical index of each local dof
        self.owned_index = self.index[dofs < n_owned]
        self.bs = V.dofmap.index_map_bs

    def locate(self, points: np.ndarray) -> np.ndarray:
        """Canonical indices of ``points`` (each must be an interface node, to the tolerance)."""
        points = np.asarray(points, float).reshape(-1, 3)
        dist, idx = self._tree.query(points, distance_upper_bound=self.tol)
        bad = ~np.isfinite(dist)
        if np.any(bad):
            p = points[np.flatnonzero(bad)[0]]
            raise InputError(f"non-conforming interface: the {self.name} point ({p[0]:.6g}, {p[1]:.6g}, "
                             f"{p[2]:.6g}) m is not an interface node of the other side")
        return idx.astype(np.int64)

    def gather(self, values: np.ndarray) -> np.ndarray:
        """The global interface array ``(size, bs)`` (or ``(size,)`` for a scalar space) from the
        rank's dof values ``values`` (the function's local array, reshaped ``(-1, bs)``)."""
        vals = np.asarray(values).reshape(-1, self.bs)[self.owned]
        idx = np.concatenate(self.comm.allgather(self.owned_index))
        allv = np.concatenate(self.comm.allgather(vals))
        out = np.empty((self.size, self.bs))
        out[idx] = allv
        return out[:, 0] if self.bs == 1 else out

    def scatter(self, global_values: np.ndarray, target: np.ndarray) -> None:
        """Write the rank's interface dofs (owned and ghosts) of the local array ``target`` (viewed as
        ``(-1, bs)``) from the global interface array ``global_values``."""
        g = np.asarray(global_values).reshape(self.size, self.bs)
        target.reshape(-1, self.bs)[self.dofs] = g[self.index]


def match(a: InterfaceNodes, b: InterfaceNodes, tolerance: float = 1e-9) -> None:
    """Check that ``a`` and ``b`` have the same nodes in the same canonical order (to ``tolerance``
    of the mesh size); an :class:`InputError` naming both sides and the first mismatch otherwise."""
    if a.size != b.size:
        raise InputError(f"non-conforming interface: the {a.name} has {a.size} interface nodes, the {b.name} "
                         f"{b.size}")
    err = np.linalg.norm(a.X - b.X, axis=1)
    if err.max() > tolerance * a.scale:
        i = int(np.argmax(err))
        raise InputError(f"non-conforming interface: node {i} of the {a.name} at {a.X[i].tolist()} m has no "
                         f"{b.name} node (nearest in order {b.X[i].tolist()} m)")
