"""Assembly of a :class:`~venosus.oned.network.Network` into the flat arrays of the compiled loop."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from venosus.oned import boundaries as bc
from venosus.oned.network import Network, profile_constants
from venosus.oned.signals import Constant
from venosus.oned.wall_laws import NPAR


@dataclass
class Arrays:
    """Flat arrays of one network (mutable state plus constant layout)."""

    off: np.ndarray
    dz: np.ndarray
    laws: np.ndarray
    par: np.ndarray
    tab: np.ndarray
    A0: np.ndarray
    deltas: np.ndarray
    frics: np.ndarray
    bc_kind: np.ndarray
    bc_vessel: np.ndarray
    bc_side: np.ndarray
    bc_par: np.ndarray
    bc_state: np.ndarray
    bc_sig_kind: np.ndarray
    bc_sig_off: np.ndarray
    sig_data: np.ndarray
    bc_vol: np.ndarray
    j_off: np.ndarray
    j_vessel: np.ndarray
    j_side: np.ndarray
    j_dx: np.ndarray  #: last step's (dA, dq, dt) per junction end: the Newton's first guess


def assemble(net: Network) -> Arrays:
    nv = len(net.vessels)
    counts = np.array([v.nodes for v in net.vessels], dtype=np.int64)
    off = np.zeros(nv + 1, dtype=np.int64)
    off[1:] = np.cumsum(counts)
    ntot = int(off[-1])
    par = np.zeros((ntot, NPAR))
    laws = np.zeros(nv, dtype=np.int64)
    A0 = np.zeros(ntot)
    tables = []
    ntab = 0
    deltas = np.zeros(nv)
    frics = np.zeros(nv)
    for k, v in enumerate(net.vessels):
        a0 = v.reference_area()
        law, rows, table = v.wall.encode(a0, v.external_pressure)
        if table is not None:
            rows[:, 2] = ntab
            tables.append(table)
            ntab += len(table)
        laws[k] = law
        par[off[k]:off[k + 1]] = rows
        A0[off[k]:off[k + 1]] = a0
        gamma = v.gamma if v.profile_set else net.blood.gamma
        deltas[k], frics[k] = profile_constants(gamma, net.blood)
    tab = np.concatenate(tables) if tables else np.zeros((1, 2))
    dz = np.array([v.dz for v in net.vessels])

    index = net.vessel_index()
    nb = len(net.boundaries)
    bc_kind = np.zeros(nb, dtype=np.int64)
    bc_vessel = np.zeros(nb, dtype=np.int64)
    bc_side = np.zeros(nb, dtype=np.int64)
    bc_par = np.zeros((nb, 4))
    bc_state = np.zeros((nb, 4))
    bc_sig_kind = np.zeros(nb, dtype=np.int64)
    bc_sig_off = np.zeros(nb, dtype=np.int64)
    chunks, pos = [], 0
    for b, (end, spec) in enumerate(net.boundaries):
        bc_vessel[b] = index[end.vessel]
        bc_side[b] = 0 if end.side == "inlet" else 1
        signal = Constant(0.0)
        if isinstance(spec, bc.Inflow):
            bc_kind[b], bc_par[b, 0], signal = bc.INFLOW, spec.reflection, spec.signal
        elif isinstance(spec, bc.Pressure):
            bc_kind[b], signal = bc.PRESSURE, spec.signal
        elif isinstance(spec, bc.Reflection):
            bc_kind[b], bc_par[b, 0] = bc.REFLECTION, spec.gamma
        elif isinstance(spec, bc.ResistanceEnd):
            bc_kind[b], bc_par[b, 0], signal = bc.RESISTANCE, spec.block.R, spec.p0
        elif isinstance(spec, bc.WindkesselEnd):
            bc_kind[b], signal = bc.WINDKESSEL, spec.p0
            bc_par[b, :3] = (-1.0 if spec.matched else spec.block.R1), spec.block.R2, spec.block.C
        else:
            bc_kind[b], signal = bc.COMPARTMENT, spec.q0
            bc_par[b, :2] = spec.block.C, (-1.0 if spec.matched else spec.block.Zc)
        kind, data = signal.encode()
        bc_sig_kind[b], bc_sig_off[b] = kind, pos
        chunks.append(data)
        pos += len(data)
    sig_data = np.concatenate(chunks) if chunks else np.zeros(1)

    j_off = np.zeros(len(net.junctions) + 1, dtype=np.int64)
    j_vessel, j_side = [], []
    for k, junction in enumerate(net.junctions):
        for end in junction:
            j_vessel.append(index[end.vessel])
            j_side.append(0 if end.side == "inlet" else 1)
        j_off[k + 1] = len(j_vessel)
    return Arrays(off, dz, laws, par, tab, A0, deltas, frics, bc_kind, bc_vessel, bc_side, bc_par,
                  bc_state, bc_sig_kind, bc_sig_off, sig_data, np.zeros((nb, 3)), j_off,
                  np.array(j_vessel, dtype=np.int64), np.array(j_side, dtype=np.int64),
                  np.zeros((len(j_vessel), 3)))
