"""Helpers for the 1D tests: networks built from dicts in the native format."""

from __future__ import annotations

import copy

from tests.conftest import BENCHMARKS, REPO  # noqa: F401  (BENCHMARKS: re-exported for the 1D tests)
from venosus.oned.config import read_native
from venosus.oned.simulation import Simulation


RHO = 1000.0
V1 = {"area": 78.5e-6, "wall": {"laplace": {"beta": 324.97e3}}}
V23 = {"area": 13.1e-6, "wall": {"laplace": {"beta": 796.02e3}}}
PULSE = {"gaussian": {"peak": 3.925e-7, "t0": 0.05, "sigma": 0.01}}


def vessel(name, length=0.2, nodes=101, **kw):
    d = {"name": name, "length": length, "nodes": nodes}
    d.update(copy.deepcopy(kw or V1))
    return d


def build(doc: dict, **solver) -> Simulation:
    doc = copy.deepcopy(doc)
    doc.setdefault("blood", {"density": RHO, "viscosity": 0.0, "profile": "flat"})
    doc.setdefault("solver", {}).update(solver)
    net, opts = read_native(doc, REPO / "test.yaml")
    return Simulation(net, opts)


def bifurcation(nodes: int = 401) -> dict:
    """Table 9.1: the thesis bifurcation test."""
    return {
        "solver": {"cfl": 0.95},
        "vessels": [vessel("v1", nodes=nodes, **V1), vessel("v2", nodes=nodes, **V23),
                    vessel("v3", nodes=nodes, **V23)],
        "junctions": [["v1.outlet", "v2.inlet", "v3.inlet"]],
        "boundaries": {"v1.inlet": {"inflow": PULSE}, "v2.outlet": {"reflection": 0.0},
                       "v3.outlet": {"reflection": 1.0}},
        "probes": {"S1": "v1@0.5", "S2": "v2@0.5", "S3": "v3@0.5"},
    }
