"""The fluid and the solid of one conforming mesh, each with its facet tags (for partitioned FSI).

:func:`venosus.threed.mesh.bifurcation_mesh` with ``wall=True`` gives one mesh with the lumen (cell
tag ``FLUID``) and the wall (``SOLID``) sharing their interface nodes, and one facet-tag array for
both (the fluid's faces 1-4, the interface among them as the wall tag 4, the solid's 11-15).
:func:`split` takes the cells of one tag as a mesh of their own
(:func:`dolfinx.mesh.create_submesh`) and carries over the tags of the facets that lie on it: a
parent facet belongs to the submesh when its vertices are the vertices of a submesh facet. Each
rank does this for its own cells (the submesh keeps the parent's cell distribution).
"""

from __future__ import annotations

import numpy as np


def split(mesh, cell_tags, facet_tags, value: int, keep: tuple[int, ...] | None = None):
    """``(submesh, submesh_facet_tags)`` of the cells tagged ``value``; ``keep`` limits the facet tag
    values carried over (default: all that lie on the submesh)."""
    from dolfinx import mesh as dmesh

    tdim, fdim = mesh.topology.dim, mesh.topology.dim - 1
    sub, _, vertex_map, _ = dmesh.create_submesh(mesh, tdim, cell_tags.find(int(value)))
    mesh.topology.create_connectivity(fdim, 0)
    sub.topology.create_connectivity(fdim, 0)
    sub.topology.create_connectivity(fdim, tdim)
    values = facet_tags.values if keep is None else facet_tags.values[np.isin(facet_tags.values, keep)]
    parents = facet_tags.indices if keep is None else facet_tags.indices[np.isin(facet_tags.values, keep)]
    f2v_parent = mesh.topology.connectivity(fdim, 0)
    n_vertices_per_facet = 3 if mesh.topology.cell_name() == "tetrahedron" else None
    if n_vertices_per_facet is None:
        raise NotImplementedError("fsi_mesh.split: tetrahedral meshes only")
    pv = f2v_parent.array.reshape(-1, 3)[parents] if len(parents) else np.zeros((0, 3), np.int32)
    to_sub = vertex_map.sub_topology_to_topology(pv.ravel().astype(np.int32), inverse=True).reshape(-1, 3)
    inside = np.all(to_sub >= 0, axis=1)
    sub_f2v = sub.topology.connectivity(fdim, 0).array.reshape(-1, 3)
    if max(int(pv.max(initial=0)), int(sub_f2v.max(initial=0))) >= 1 << 21:
        raise NotImplementedError("fsi_mesh.split: more than 2^21 vertices on a rank")
    key = lambda v: np.sort(v, axis=1).astype(np.int64) @ np.array([1, 1 << 21, 1 << 42], dtype=np.int64)
    sub_keys = key(sub_f2v)
    order = np.argsort(sub_keys)
    wanted = key(to_sub[inside]) if inside.any() else np.zeros(0, np.int64)
    pos = np.searchsorted(sub_keys[order], wanted)
    pos = np.minimum(pos, max(len(order) - 1, 0))
    found = sub_keys[order][pos] == wanted if len(order) else np.zeros(0, bool)
    facets = order[pos][found].astype(np.int32)
    vals = values[inside][found].astype(np.int32)
    facets, first = np.unique(facets, return_index=True)
    return sub, dmesh.meshtags(sub, fdim, facets, vals[first])
