"""Reader of openBF's YAML networks (``../shared/benchmarks/README.md`` explains the fields).

Mapping onto venosus' model, decided and documented here:

- Segments become vessels named by ``label``; shared node ids (``sn``/``tn``) become junctions; a
  node that is the source of one segment and the target of none is the inlet, with the inlet file's
  flow imposed as the net flow (an ``Inflow`` with reflection 1, as openBF imposes Q).
- The wall law is Laplace's, beta = sqrt(pi) E h0 / ((1 - 0.5^2) A0) (Eq. 9.9-9.10 with nu = 0.5),
  per node on tapered (``Rp`` != ``Rd``) segments; ``h0`` absent: openBF's empirical h0(R0).
- ``M`` nodes (default max(5, ceil(L / 1 mm)), openBF's spacing); ``gamma_profile`` the power law
  (default 9); ``Pext`` the pressure at the reference area (default 0).
- Outlets: ``R1``, ``R2``, ``Cc`` a three-element Windkessel (``outlet: wk3``, or implied by the
  parameters); ``outlet: wk2`` with ``R1``, ``Cc`` a two-element one (R1 parallel to Cc); ``Rt`` a
  reflection coefficient. ``inlet_impedance_matching: true`` sets R1 to the outlet's characteristic
  impedance rho c0 / A0 and lowers R2 so that R1 + R2 is unchanged. ``Pout`` the venous pressure.
- ``solver.cycles`` is the maximum number of cycles, ``convergence_tolerance`` the cycle-to-cycle
  pressure change (taken as mmHg) that ends the run, ``Ccfl`` the CFL number. ``jump``,
  ``write_results`` and ``project_name`` only control openBF's own output and are accepted unused.

Any other key is an error naming it, with the nearest valid key: openBF would ignore a misspelt
``gamma profile`` silently and run with the default profile.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from venosus.errors import InputError
from venosus.io.schema import Section
from venosus.lumped import Windkessel3
from venosus.oned import boundaries as bc
from venosus.oned.network import Blood, End, Network, Probe, SolverOptions, Vessel
from venosus.oned.signals import Constant, read_table
from venosus.oned.wall_laws import Laplace

from venosus.units import MMHG
MAX_NODES = 1_000_000  #: nodes per vessel, as in the native reader
SEGMENT_KEYS = ("label", "sn", "tn", "L", "E", "M", "R0", "Rp", "Rd", "h0", "gamma_profile", "Pext",
                "outlet", "R1", "R2", "Cc", "Rt", "Pout", "inlet_impedance_matching", "inlet",
                "inlet_file")


def openbf_h0(r0):
    """openBF's empirical wall thickness h0 = R0 (a exp(b R0) + c exp(d R0))."""
    a, b, c, d = 0.2802, -505.3, 0.1324, -11.14
    return r0 * (a * np.exp(b * r0) + c * np.exp(d * r0))


def read_openbf(data: object, path: Path) -> tuple[Network, SolverOptions]:
    src = str(path)
    top = Section(data, src).only("project_name", "write_results", "inlet_file", "blood", "solver",
                                  "network")
    top.string("project_name", "openbf")
    top.raw("write_results", None)
    inlet_file = top.string("inlet_file", None) if top.has("inlet_file") else None
    b = top.section("blood").only("rho", "mu")
    blood = Blood(b.positive("rho", unit="kg/m^3"), b.number("mu", 0.0, lo=0.0, unit="Pa s"), 9.0)
    b.done()
    s = top.section("solver", {}).only("Ccfl", "cycles", "jump", "convergence_tolerance")
    cfl = s.number("Ccfl", 0.9, lo=0.0, hi=1.0, lo_open=True)
    cycles = s.integer("cycles", 100, lo=1)
    s.integer("jump", 100, lo=1)
    tol = s.positive("convergence_tolerance", 1.0, unit="mmHg")
    s.done()
    segments = top.sequence("network")
    top.done()

    vessels, ends_at, outlets = [], {}, []
    sources, targets = set(), set()
    for k, seg in enumerate(segments):
        g = Section(seg, src, f"network[{k}]").only(*SEGMENT_KEYS)
        name = g.string("label")
        sn, tn = g.integer("sn"), g.integer("tn")
        L = g.positive("L", unit="m")
        E = g.positive("E", unit="Pa")
        if g.has("R0"):
            if g.has("Rp") or g.has("Rd"):
                raise g.error("Rp" if g.has("Rp") else "Rd", "give either R0, or Rp and Rd, not both")
            rp = rd = g.positive("R0", unit="m")
        else:
            rp, rd = g.positive("Rp", unit="m"), g.positive("Rd", unit="m")
        if not math.isfinite(math.pi * max(rp, rd) * max(rp, rd)):
            raise g.error("R0" if g.has("R0") else "Rp", f"radius {max(rp, rd):g} m gives an infinite area")
        if g.has("M"):
            M = g.integer("M", lo=3, hi=MAX_NODES)
        else:
            if L / 1e-3 > MAX_NODES:
                raise g.error("L", f"{L:g} m needs more than {MAX_NODES} nodes at openBF's 1 mm spacing; "
                              f"give M")
            M = max(5, math.ceil(L / 1e-3))
        h0 = g.positive("h0", unit="m") if g.has("h0") else openbf_h0
        gamma = g.positive("gamma_profile", 9.0)
        pext = g.number("Pext", 0.0, unit="Pa")
        wall = Laplace(E=E, h0=h0, nu=0.5)
        vessel = Vessel(name, L, M, math.pi * rp * rp, math.pi * rd * rd, wall, pext, gamma, True)
        vessels.append(vessel)
        sources.add(sn)
        targets.add(tn)
        ends_at.setdefault(sn, []).append(End(name, "inlet"))
        ends_at.setdefault(tn, []).append(End(name, "outlet"))
        outlet = _outlet(g, vessel, blood)
        if g.has("inlet_file"):
            raise g.error("inlet_file", "per-segment inlet files are not supported; give inlet_file "
                          "at the top level")
        g.raw("inlet", None)
        g.allow(*SEGMENT_KEYS)
        g.done()
        outlets.append((tn, End(name, "outlet"), outlet))

    boundaries, junctions = [], []
    for tn, end, outlet in outlets:
        if outlet is not None:
            if len(ends_at[tn]) > 1:
                raise InputError(f"{src}: segment '{end.vessel}': node {tn} has outlet parameters but "
                                 f"also connects {', '.join(map(str, ends_at[tn]))}")
            boundaries.append((end, outlet))
    inlets = sorted(sources - targets)
    if not inlets:
        raise InputError(f"{src}: network: no inlet node (a node that starts a segment and ends none)")
    if len(inlets) > 1:
        raise InputError(f"{src}: network: nodes {', '.join(map(str, inlets))} each start a segment and end "
                         f"none, but an openBF file has one inlet (inlet_file); connect the others")
    if inlet_file is None:
        raise InputError(f"{src}: inlet_file: missing (required): the inflow file (t, Q) of the "
                         f"inlet node {inlets[0]}")
    signal = read_table(path.parent / inlet_file, f"{src}: inlet_file")
    for node in inlets:
        if len(ends_at[node]) != 1:
            raise InputError(f"{src}: network: inlet node {node} starts {len(ends_at[node])} segments")
        boundaries.append((ends_at[node][0], bc.Inflow(signal, reflection=1.0)))
    terminal = {e for _, e, o in outlets if o is not None}
    for node, ends in ends_at.items():
        if node in inlets or any(e in terminal for e in ends):
            continue
        if len(ends) == 1:
            raise InputError(f"{src}: network: node {node} ends segment '{ends[0].vessel}' but has no "
                             f"outlet model (give R1/R2/Cc, or Rt) and connects nothing else")
        junctions.append(tuple(ends))
    probes = tuple(Probe(v.name, v.name, 0.5) for v in vessels)
    net = Network(blood, tuple(vessels), tuple(junctions), tuple(boundaries), probes, src).validate()
    opts = SolverOptions(cfl=cfl, cycles=cycles, period=signal.period, tolerance=tol * MMHG)
    return net, opts


def _outlet(g: Section, vessel: Vessel, blood: Blood):
    kind = g.string("outlet", None, choices=("wk3", "wk2", "reflection")) if g.has("outlet") else None
    pout = Constant(g.number("Pout", 0.0, unit="Pa"))
    if kind is None:
        if g.has("Cc"):
            kind = "wk3" if g.has("R2") else "wk2"
        elif g.has("Rt"):
            kind = "reflection"
        else:
            return None
    if kind == "reflection":
        return bc.Reflection(g.number("Rt", lo=-1.0, hi=1.0))
    C = g.positive("Cc", unit="m^3/Pa")
    if kind == "wk2":
        return bc.WindkesselEnd(Windkessel3(0.0, g.positive("R1", unit="Pa s/m^3"), C), pout)
    R1 = g.number("R1", lo=0.0, unit="Pa s/m^3")
    if not g.has("R2"):
        raise g.error("R2", "missing (required for a three-element Windkessel): give R2 explicitly "
                      "(some openBF versions derive it from R1 and the characteristic impedance; "
                      "venosus does not guess it), or use outlet: wk2 with R1 and Cc")
    R2 = g.positive("R2", unit="Pa s/m^3")
    if g.boolean("inlet_impedance_matching", False):
        a0 = vessel.reference_area()[-1:]
        zc = float(blood.density * vessel.wall.wave_speed(a0, a0, blood.density)[0] / a0[0])
        if not R1 + R2 > zc:
            raise g.error("inlet_impedance_matching", f"the outlet's characteristic impedance {zc:.6g} Pa s/m^3 "
                          f"is not below R1 + R2 = {R1 + R2:.6g} Pa s/m^3, so R1 cannot be matched to it")
        R1, R2 = zc, R1 + R2 - zc
    return bc.WindkesselEnd(Windkessel3(R1, R2, C), pout)
