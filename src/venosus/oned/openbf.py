"""Reader of openBF's YAML networks (``../shared/benchmarks/README.md`` explains the fields).

What openBF itself does with each key was read from its source (github.com/INSIGNEO/openBF, master at
v2.7.3-17-g0376f4d: ``src/simulation.jl``, ``src/vessel.jl``, ``src/network.jl``, ``src/output.jl``,
``src/boundary_conditions.jl``); docs/oned.md ("openBF networks") lists it key by key. The mapping
onto venosus' model:

- Segments become vessels named by ``label``; shared node ids (``sn``/``tn``) become junctions. As in
  openBF (network.jl), a segment whose ``tn`` starts no other segment is an outlet; the node that
  starts a segment and ends none is the inlet, with the inlet file's flow imposed as the net flow
  (an ``Inflow`` with reflection 1, as openBF imposes Q). ``inlet_file`` defaults to
  ``<project_name>_inlet.dat`` (simulation.jl:60-65), beside the network file.
- The wall law is Laplace's, beta = sqrt(pi) E h0 / ((1 - 0.5^2) A0) (Eq. 9.9-9.10 with nu = 0.5),
  per node on tapered segments; ``R0``, or ``Rp`` with ``Rd`` (default ``Rp``); ``h0`` absent:
  openBF's empirical h0(R0).
- ``M`` nodes (default max(5, ceil(L / 1 mm)), openBF's spacing); ``gamma_profile`` the power law
  (default 2, openBF's, vessel.jl:255); ``Pext`` the pressure at the reference area (default 0).
- Outlets, chosen from the parameters as openBF does (vessel.jl:219-228; the ``outlet`` key is
  ignored): ``R2`` given, a three-element Windkessel R1 + (R2 || Cc) (R1 default 0); ``R1`` without
  ``R2`` (or ``R2: 0``), openBF's derived R2 = R1 - rho c0 / A0 (the outlet's characteristic
  impedance) with R1 kept in series; neither, ``Rt`` a reflection coefficient. ``Pout`` the venous
  pressure of the Windkessel. ``inlet_impedance_matching: true`` sets R1 to rho c0 / A0 and lowers R2
  so that R1 + R2 is unchanged.
- ``solver.cycles`` is the maximum number of cycles, ``convergence_tolerance`` the cycle-to-cycle
  pressure change (mmHg) that ends the run, ``Ccfl`` the CFL number; ``jump``, ``project_name`` and
  ``output_directory`` only control openBF's own output. ``write_results`` selects the probe
  quantities written (P -> p, Q -> q, A -> A, u -> u; :class:`~venosus.oned.probes.ProbeColumns`);
  ``to_save: false`` leaves the vessel's midpoint probe out of ``probes.csv``.
- venosus extension (openBF ignores it): top-level ``probes: {NAME: "LABEL@FRACTION"}`` adds probes
  to the midpoint probe of every vessel (named by its label).

A key openBF ignores (unknown or misspelt, e.g. ``gamma profile``; ``outlet``; ``initial_pressure``,
which openBF reads but never uses; outlet parameters of a segment that is not an outlet; ``R0`` next
to ``Rp``; ``Rt`` on a Windkessel outlet; a ``write_results`` entry other than P, Q, u, A) is ignored
here too and gives one :class:`OpenBFWarning` per key (segments with the same key and outcome share
one line), naming the file, the key path as written and what openBF does; with ``strict=True`` it
is an :class:`~venosus.errors.InputError` instead. Invalid values stay errors, and so do features
venosus does not model (``visco-elastic: true``, a nonzero ``initial_flow``).
"""

from __future__ import annotations

import math
import re
import warnings
from pathlib import Path

import numpy as np

from venosus.errors import InputError
from venosus.io.schema import Section, printable, suggest
from venosus.lumped import Windkessel3
from venosus.oned import boundaries as bc
from venosus.oned.config import NetworkFile
from venosus.oned.network import Blood, End, Network, Probe, SolverOptions, Vessel
from venosus.oned.probes import ProbeColumns, parse_probe
from venosus.oned.signals import Constant, PeriodicTable, read_table
from venosus.oned.wall_laws import Laplace
from venosus.units import MMHG

MAX_NODES = 1_000_000  #: nodes per vessel, as in the native reader
GAMMA_PROFILE = 2.0  #: openBF's default gamma_profile (vessel.jl:255; openBF 1.x used 9)
#: the keys openBF reads (simulation.jl, vessel.jl), and venosus' extension ``probes``
TOP_KEYS = ("project_name", "write_results", "output_directory", "inlet_file", "blood", "solver", "network",
            "probes")
BLOOD_KEYS = ("rho", "mu")
SOLVER_KEYS = ("Ccfl", "cycles", "jump", "convergence_tolerance")
OUTLET_KEYS = ("R1", "R2", "Cc", "Rt", "Pout", "inlet_impedance_matching")
SEGMENT_KEYS = ("label", "sn", "tn", "L", "E", "M", "R0", "Rp", "Rd", "h0", "gamma_profile", "Pext",
                "to_save", "initial_pressure", "initial_flow", "visco-elastic") + OUTLET_KEYS
#: write_results entries and the probe quantity each selects (output.jl:21-35)
WRITE_RESULTS = {"P": "p", "Q": "q", "A": "A", "u": "u"}

#: what openBF does when a key is absent, for the warning on an ignored key that looks like it
_ABSENT = {
    "project_name": "then stops, as project_name is required (venosus needs it only for the default "
                    "inlet file name)",
    "write_results": "writes no waveforms, as write_results is absent (venosus writes its default probe "
                     "columns p, q, A)",
    "output_directory": "writes to <project_name>_results (venosus writes where it is told)",
    "inlet_file": "reads <project_name>_inlet.dat, as venosus does",
    "blood": "then stops, as blood is required",
    "solver": "then stops, as solver is required (venosus uses its defaults)",
    "rho": "then stops, as blood.rho is required",
    "mu": "then stops, as blood.mu is required (venosus uses mu = 0, no friction)",
    "Ccfl": "then stops, as solver.Ccfl is required (venosus uses Ccfl = 0.9)",
    "cycles": "then stops, as solver.cycles is required (venosus uses cycles = 100)",
    "jump": "then stops, as solver.jump is required (venosus does not use it)",
    "convergence_tolerance": "then stops, as solver.convergence_tolerance is required (venosus uses 1 mmHg)",
    "label": "then stops, as label is required",
    "sn": "then stops, as sn is required",
    "tn": "then stops, as tn is required",
    "L": "then stops, as L is required",
    "E": "then stops, as E is required",
    "gamma_profile": f"uses its default gamma_profile = {GAMMA_PROFILE:g}, as venosus does",
    "Pext": "uses Pext = 0, as venosus does",
    "M": "uses M = max(5, ceil(L / 1 mm)), as venosus does",
    "h0": "derives h0 from the radius (its empirical h0(R0)), as venosus does",
    "Pout": "uses Pout = 0, as venosus does",
    "to_save": "saves the vessel (to_save = true), as venosus does",
    "inlet_impedance_matching": "keeps R1 as given (inlet_impedance_matching = false), as venosus does",
}


class OpenBFWarning(UserWarning):
    """A key (or ``write_results`` entry) of an openBF file that openBF itself ignores. The message is one
    line: the file, the key path as written, and what openBF does instead (and venosus with it)."""


class _Notes:
    """The ignored keys of one file: an error at once when ``strict``, else one line per key and outcome
    (segments that share both are listed once)."""

    def __init__(self, src: str, strict: bool):
        self.src, self.strict = src, strict
        self._groups: dict[tuple[str, str], list[str]] = {}

    def ignored(self, path: str, key: str, what: str) -> None:
        where = f"{path}.{key}" if path else key
        if self.strict:
            raise InputError(printable(f"{self.src}: {where}: {what} (an error in strict mode; "
                                       f"without it, a warning)"))
        group = re.sub(r"^network\[\d+\]", "network[*]", where)
        self._groups.setdefault((group, what), []).append(where)

    def messages(self) -> tuple[str, ...]:
        out = []
        for (_, what), wheres in self._groups.items():
            n = len(wheres) - 1
            more = f" (and in {n} more segment{'s' if n > 1 else ''})" if n else ""
            out.append(printable(f"{self.src}: {wheres[0]}: {what}{more}"))
        return tuple(out)

    def warn(self) -> tuple[str, ...]:
        messages = self.messages()
        for m in messages:
            warnings.warn(m, OpenBFWarning, stacklevel=4)
        return messages


class _Mapping(Section):
    """A :class:`Section` whose keys outside ``valid`` are ignored (and noted) instead of refused."""

    def __init__(self, data, source: str, path: str, valid: tuple[str, ...], notes: _Notes,
                 later: tuple[str, ...] = ()):
        super().__init__(data, source, path)
        self.allow(*valid)
        self.skipped: set[str] = set()
        for k in self.data:
            if k not in valid and k not in later:  # ``later``: ignored keys noted by the caller
                hint = suggest(k, [v for v in valid if v not in self.data])
                near = re.search(r"'(.*)'", hint)
                what = f"openBF ignores this key{hint}"
                if near and near.group(1) in _ABSENT:
                    what += f" and {_ABSENT[near.group(1)]}"
                else:
                    what += "; venosus ignores it too"
                self.skip(k, what, notes)

    def skip(self, key: str, what: str, notes: _Notes) -> None:
        """Note ``key`` as ignored (``what``: what openBF does) and accept it unread."""
        notes.ignored(self.path, key, what)
        self.skipped.add(key)

    def child(self, key: str, valid: tuple[str, ...], notes: _Notes, default=None) -> _Mapping:
        """The mapping under ``key`` (required unless a ``default`` is given), read the same way."""
        value = self.raw(key) if default is None else self.raw(key, default)
        return _Mapping(value, self.source, self._child(key), valid, notes)

    def done(self) -> None:
        for k in self.skipped:
            self._read.add(k)
        super().done()


def openbf_h0(r0):
    """openBF's empirical wall thickness h0 = R0 (a exp(b R0) + c exp(d R0))."""
    a, b, c, d = 0.2802, -505.3, 0.1324, -11.14
    return r0 * (a * np.exp(b * r0) + c * np.exp(d * r0))


def read_openbf(data: object, path: Path, strict: bool = False) -> tuple[Network, SolverOptions]:
    """The network and solver options of an openBF file (see :func:`read_openbf_file`)."""
    f = read_openbf_file(data, path, strict=strict)
    return f.network, f.options


def read_openbf_file(data: object, path: Path, strict: bool = False) -> NetworkFile:
    """Read openBF's format; keys openBF ignores give :class:`OpenBFWarning` lines (also returned in
    ``.warnings``), or with ``strict`` an :class:`InputError`. A file that fails still warns first."""
    notes = _Notes(str(path), strict)
    try:
        f = _read(data, Path(path), notes)
    except InputError:
        notes.warn()
        raise
    return NetworkFile(f.network, f.options, f.columns, notes.warn(), "openbf")


def _read(data: object, path: Path, notes: _Notes) -> NetworkFile:
    src = str(path)
    top = _Mapping(data, src, "", TOP_KEYS, notes)
    project = top.string("project_name") if top.has("project_name") else None
    quantities = _write_results(top, notes)
    if top.has("output_directory"):
        top.string("output_directory")
    b = top.child("blood", BLOOD_KEYS, notes)
    blood = Blood(b.positive("rho", unit="kg/m^3"), b.number("mu", 0.0, lo=0.0, unit="Pa s"), GAMMA_PROFILE)
    b.done()
    s = top.child("solver", SOLVER_KEYS, notes, {})
    cfl = s.number("Ccfl", 0.9, lo=0.0, hi=1.0, lo_open=True)
    cycles = s.integer("cycles", 100, lo=1)
    s.integer("jump", 100, lo=1)
    tol = s.positive("convergence_tolerance", 1.0, unit="mmHg")
    s.done()
    segments = top.sequence("network")
    file_probes = top.raw("probes", None)
    if top.has("inlet_file"):
        inlet_file = top.string("inlet_file")
    elif project is not None:
        inlet_file = f"{project}_inlet.dat"
    else:
        inlet_file = None
    top.done()

    parsed = []  # (section, vessel, sn, tn, to_save)
    for k, seg in enumerate(segments):
        g = _Mapping(seg, src, f"network[{k}]", SEGMENT_KEYS, notes, later=("outlet",))
        parsed.append(_segment(g, notes))
    sources = {sn for _, _, sn, _, _ in parsed}
    targets = {tn for _, _, _, tn, _ in parsed}
    ends_at: dict[int, list[End]] = {}
    outlets = []
    for g, vessel, sn, tn, _ in parsed:
        ends_at.setdefault(sn, []).append(End(vessel.name, "inlet"))
        if tn in sources:  # an internal node: openBF applies outlet conditions only at outlets
            ends_at.setdefault(tn, []).append(End(vessel.name, "outlet"))
            for key in OUTLET_KEYS + ("outlet",):
                if key in g.data:
                    g.skip(key, "openBF ignores this key: the segment's tn starts another segment, so it is "
                                "no outlet and takes no outlet condition; venosus ignores it too", notes)
        else:
            outlets.append((vessel, _outlet(g, vessel, blood, notes, tn)))
        g.done()

    inlets = sorted(sources - targets)
    if not inlets:
        raise InputError(f"{src}: network: no inlet node (a node that starts a segment and ends none)")
    if len(inlets) > 1:
        raise InputError(f"{src}: network: nodes {', '.join(map(str, inlets))} each start a segment and end "
                         f"none, but an openBF file has one inlet (inlet_file); connect the others")
    if inlet_file is None:
        raise InputError(f"{src}: inlet_file: missing (required, or project_name for openBF's default "
                         f"<project_name>_inlet.dat): the inflow file (t, Q) of the inlet node {inlets[0]}")
    where = f"{src}: inlet_file" if top.has("inlet_file") else f"{src}: inlet_file (default from project_name)"
    signal = _inlet_table(path.parent / inlet_file, where, notes)
    boundaries = []
    for vessel, outlet in outlets:
        boundaries.append((End(vessel.name, "outlet"), outlet))
    node = inlets[0]
    if len(ends_at[node]) != 1:
        raise InputError(f"{src}: network: inlet node {node} starts {len(ends_at[node])} segments")
    boundaries.append((ends_at[node][0], bc.Inflow(signal, reflection=1.0)))
    junctions = [tuple(ends) for n, ends in ends_at.items() if n in sources and n not in inlets]

    vessels = tuple(v for _, v, _, _, _ in parsed)
    probes = [Probe(v.name, v.name, 0.5) for v in vessels]
    hidden = frozenset(v.name for _, v, _, _, save in parsed if not save)
    probes += _file_probes(file_probes, src, vessels)
    net = Network(blood, vessels, tuple(junctions), tuple(boundaries), tuple(probes), src).validate()
    opts = SolverOptions(cfl=cfl, cycles=cycles, period=signal.period, tolerance=tol * MMHG)
    return NetworkFile(net, opts, ProbeColumns(quantities, hidden), (), "openbf")


def _inlet_table(path: Path, where: str, notes: _Notes) -> PeriodicTable:
    """The inlet file as a periodic table. Rows whose time goes back (circle_of_willis_inlet.dat has four)
    are sorted by time, with a note: openBF reads them as they are, and its binary search
    (searchsortedlast, boundary_conditions.jl:22-28) then interpolates across the reversed rows."""
    try:
        return read_table(path, where)
    except InputError as exc:
        if "must increase" not in str(exc):
            raise
        first_error = exc
    rows = []  # read_table accepted everything but the order: every numeric row has two finite numbers
    for lineno, line in enumerate(path.read_text().splitlines(), 1):
        parts = line.strip().replace(",", " ").replace(";", " ").split()
        try:
            t, v = float(parts[0]), float(parts[1])
        except (ValueError, IndexError):
            continue  # a header or comment line
        rows.append((t, v, lineno))
    t = np.array([r[0] for r in rows])
    order = np.argsort(t, kind="stable")
    if np.any(np.diff(t[order]) <= 0):  # a time given twice: no order fixes that
        raise first_error
    back = [str(rows[k + 1][2]) for k in np.nonzero(np.diff(t) < 0)[0]]
    notes.ignored("", "inlet_file", f"the times of {path.name} go back at line{'s' if len(back) > 1 else ''} "
                  f"{', '.join(back)}; openBF reads the rows in file order (its binary search then interpolates "
                  f"across the reversed rows), venosus sorts them by time")
    ts = t[order]
    vs = np.array([rows[k][1] for k in order])
    if not np.isclose(vs[-1], vs[0], rtol=1e-9, atol=1e-12 * max(1.0, float(np.max(np.abs(vs))))):
        raise InputError(f"{where}: {path}: the table's last value {vs[-1]:g} differs from its first {vs[0]:g}, "
                         f"so it is not one closed period")
    return PeriodicTable(tuple(ts), tuple(vs), float(ts[-1] - ts[0]))


def _write_results(top: _Mapping, notes: _Notes) -> tuple[str, ...]:
    if not top.has("write_results"):
        return ProbeColumns().quantities
    items = top.raw("write_results")
    if not isinstance(items, (list, tuple)):
        raise top.error("write_results", f"expected a list of quantities among P, Q, u, A (e.g. [\"P\", \"Q\"]), "
                        f"got {printable(repr(items))[:60]}")
    out = []
    for i, item in enumerate(items):
        if isinstance(item, str) and item in WRITE_RESULTS:
            out.append(WRITE_RESULTS[item])
            continue
        if not isinstance(item, str):
            raise top.error(f"write_results[{i}]", f"expected one of P, Q, u, A, got {printable(repr(item))[:60]}")
        notes.ignored("", f"write_results[{i}]", f"openBF writes only P, Q, u and A (for '{item}' a file of zeros)"
                      f"{suggest(item, list(WRITE_RESULTS))}; venosus writes nothing for it")
    return tuple(out)


def _segment(g: _Mapping, notes: _Notes):
    name = g.string("label")
    sn, tn = g.integer("sn"), g.integer("tn")
    if sn == tn:
        raise g.error("tn", f"sn and tn are both {sn}: a segment cannot end where it starts")
    L = g.positive("L", unit="m")
    E = g.positive("E", unit="Pa")
    if g.has("Rp"):
        rp = g.positive("Rp", unit="m")
        if g.has("R0"):
            g.skip("R0", "openBF ignores R0 when Rp is given and uses Rp and Rd (Rd default Rp); "
                         "venosus does the same", notes)
    elif g.has("R0"):
        rp = g.positive("R0", unit="m")
    else:
        raise g.error("Rp", "missing (required): give R0, or Rp and Rd")
    rd = g.positive("Rd", unit="m") if g.has("Rd") else rp
    if not math.isfinite(math.pi * max(rp, rd) * max(rp, rd)):
        raise g.error("R0" if g.has("R0") else "Rp", f"radius {max(rp, rd):g} m gives an infinite area")
    if g.has("M"):
        M = g.integer("M", lo=3, hi=MAX_NODES)
    else:
        if L / 1e-3 > MAX_NODES:
            raise g.error("L", f"{L:g} m needs more than {MAX_NODES} nodes at openBF's 1 mm spacing; give M")
        M = max(5, math.ceil(L / 1e-3))
    h0 = g.positive("h0", unit="m") if g.has("h0") else openbf_h0
    gamma = g.positive("gamma_profile", GAMMA_PROFILE)
    pext = g.number("Pext", 0.0, unit="Pa")
    to_save = g.boolean("to_save", True)
    if g.has("initial_pressure"):
        g.skip("initial_pressure", "openBF reads it but never uses it (every vessel starts at its reference "
                                   "area, pressure Pext); venosus ignores it too", notes)
    if g.number("initial_flow", 0.0, unit="m^3/s") != 0.0:
        raise g.error("initial_flow", "a nonzero initial flow is not supported: venosus starts openBF "
                      "networks at rest (drop the key or give 0)")
    if g.boolean("visco-elastic", False):
        raise g.error("visco-elastic", "openBF's visco-elastic wall is not modelled in venosus (give false "
                      "or drop the key)")
    wall = Laplace(E=E, h0=h0, nu=0.5)
    vessel = Vessel(name, L, M, math.pi * rp * rp, math.pi * rd * rd, wall, pext, gamma, True)
    return g, vessel, sn, tn, to_save


def _characteristic_impedance(vessel: Vessel, blood: Blood) -> float:
    a0 = vessel.reference_area()[-1:]
    return float(blood.density * vessel.wall.wave_speed(a0, a0, blood.density)[0] / a0[0])


def _outlet(g: _Mapping, vessel: Vessel, blood: Blood, notes: _Notes, node: int):
    """The outlet model of an outlet segment (ending at ``node``), chosen from its parameters as openBF
    does (vessel.jl:219-228, boundary_conditions.jl:51-57)."""
    rt = g.number("Rt", lo=-1.0, hi=1.0) if g.has("Rt") else None
    R1 = g.number("R1", lo=0.0, unit="Pa s/m^3") if g.has("R1") else 0.0
    R2 = g.number("R2", lo=0.0, unit="Pa s/m^3") if g.has("R2") else 0.0
    pout = Constant(g.number("Pout", 0.0, unit="Pa"))
    matching = g.boolean("inlet_impedance_matching", False)
    kind = g.raw("outlet", None)
    if R1 == 0.0 and R2 == 0.0:
        if rt is None:
            raise InputError(f"{g.source}: network: node {node} ends segment '{vessel.name}' but has no outlet "
                             f"model (give R1/R2/Cc, or Rt) and connects nothing else")
        for key in ("Cc", "inlet_impedance_matching"):
            if g.has(key):
                g.skip(key, "openBF uses it only on a Windkessel outlet (R1/R2 given); this one is the "
                            "reflection Rt, and venosus ignores it too", notes)
        if g.has("Pout"):
            g.skip("Pout", "openBF only subtracts it from the pressures it writes, as this outlet is the "
                           "reflection Rt, not a Windkessel; venosus ignores it", notes)
        if kind is not None:
            g.skip("outlet", "openBF ignores this key and picks the outlet from R1/R2/Cc/Rt: the reflection "
                             "coefficient Rt here, as in venosus", notes)
        return bc.Reflection(rt)
    if rt is not None:
        g.skip("Rt", "openBF ignores Rt on a Windkessel outlet (R1/R2 given); venosus ignores it too", notes)
    if not g.has("Cc"):
        raise g.error("Cc", "missing (required by the Windkessel outlet that R1/R2 give: openBF would "
                      "divide by Cc = 0)")
    C = g.positive("Cc", unit="m^3/Pa")
    zc = _characteristic_impedance(vessel, blood) if (R2 == 0.0 or matching) else None
    if R2 == 0.0:  # openBF: R2 = R1 - rho c0 / A0, R1 kept in series
        R2 = R1 - zc
        if not R2 > 0:
            raise g.error("R1", f"R2 is absent, and openBF's R2 = R1 - rho c0/A0 = {R1:.6g} - {zc:.6g} "
                          f"Pa s/m^3 is not positive: give R2")
        what = ("openBF ignores this key and picks the outlet from R1/R2/Cc/Rt: with R2 absent a three-element "
                "Windkessel with R2 = R1 - rho c0/A0 (the outlet's characteristic impedance) and R1 in series, "
                "as in venosus")
    else:
        what = ("openBF ignores this key and picks the outlet from R1/R2/Cc/Rt: the three-element Windkessel "
                "R1 + (R2 || Cc) here, as in venosus")
    if kind is not None:
        g.skip("outlet", what, notes)
    if matching:
        if not R1 + R2 > zc:
            raise g.error("inlet_impedance_matching", f"the outlet's characteristic impedance {zc:.6g} Pa s/m^3 "
                          f"is not below R1 + R2 = {R1 + R2:.6g} Pa s/m^3, so R1 cannot be matched to it")
        R1, R2 = zc, R1 + R2 - zc
    return bc.WindkesselEnd(Windkessel3(R1, R2, C), pout)


def _file_probes(raw, src: str, vessels: tuple[Vessel, ...]) -> list[Probe]:
    """The venosus extension ``probes: {NAME: "LABEL@FRACTION"}``, added to the midpoint probes."""
    if raw is None:
        return []
    if not isinstance(raw, dict):
        raise InputError(f"{src}: probes: expected a mapping of probe names to 'LABEL@FRACTION' "
                         f"(e.g. {{mid: aorta@0.5}}), got {printable(repr(raw))[:60]}")
    names = [v.name for v in vessels]
    out = []
    for name, text in raw.items():
        where = f"{src}: probes.{printable(str(name))}"
        probe = parse_probe(name, text, where, names)
        if probe.name in names:
            raise InputError(f"{where}: the probe name '{probe.name}' is already used by the midpoint probe of "
                             f"vessel '{probe.name}'; choose another name")
        out.append(probe)
    return out
