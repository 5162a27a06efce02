"""Reader of venosus' native network file (YAML, SI units). Every key is documented in docs/oned.md.

The reader is strict: unknown or misspelt keys, missing fields, non-positive lengths, areas or
stiffness, bad vessel ends and unreadable signal files are :class:`~venosus.errors.InputError`
messages that name the file and the key. A file whose top level has ``network:`` (a list of segments
with ``sn``/``tn``) is openBF's format and is handed to :mod:`venosus.oned.openbf`, which warns about
the keys openBF ignores (an error with ``strict``). Probes given to :func:`load_network` are added to
either (:mod:`venosus.oned.probes`).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path

from venosus.errors import InputError
from venosus.io.schema import Section, printable
from venosus.io.yaml_file import load_yaml
from venosus.lumped import Resistance, UVCompartment, Windkessel3
from venosus.units import MMHG
from venosus.oned import boundaries as bc
from venosus.oned.network import SIDES, Blood, End, Network, Probe, SolverOptions, Vessel
from venosus.oned.probes import ProbeColumns, add_probes
from venosus.oned.signals import Constant, parse_signal, read_columns
from venosus.oned.wall_laws import Exponential, Laplace, Tabulated

BOUNDARY_KINDS = ("inflow", "pressure", "reflection", "resistance", "windkessel", "compartment")
MAX_NODES = 1_000_000  #: nodes per vessel (a guard against typos such as 1e10)
NAME = r"[A-Za-z0-9_\-]+"  #: vessel and probe names (probe names head CSV columns)


@dataclass(frozen=True)
class NetworkFile:
    """A network file as read: the network (with any probes added), its solver options, the probe
    columns a run writes (openBF's ``write_results`` and ``to_save``; the default for native files), the
    one-line warnings of keys openBF ignores (always empty for native files), and the format."""

    network: Network
    options: SolverOptions
    columns: ProbeColumns = ProbeColumns()
    warnings: tuple[str, ...] = ()
    format: str = "venosus"  #: "venosus" or "openbf"


def load_network(path: str | Path, strict: bool = False,
                 probes: Mapping[str, str] | Iterable[str] | None = None) -> tuple[Network, SolverOptions]:
    """Read a network file (native or openBF) into a validated network and solver options.

    ``strict``: in an openBF file, a key that openBF ignores is an error instead of an
    :class:`~venosus.oned.openbf.OpenBFWarning` (native files are always strict). ``probes``: probes to
    add, {NAME: "VESSEL@FRACTION"} or ``"NAME=VESSEL@FRACTION"`` items (the command line's ``--probe``).
    Every problem is an :class:`InputError` with a one-line message (control characters of keys or
    values quoted in it are escaped). :func:`read_network_file` also returns the probe columns to write.
    """
    f = read_network_file(path, strict=strict, probes=probes)
    return f.network, f.options


def read_network_file(path: str | Path, strict: bool = False,
                      probes: Mapping[str, str] | Iterable[str] | None = None) -> NetworkFile:
    """:func:`load_network`, with the probe columns to write and the warnings given."""
    path = Path(path)
    try:
        data = load_yaml(path, "network file")
        if isinstance(data, dict) and "network" in data and "vessels" not in data:
            from venosus.oned.openbf import read_openbf_file

            f = read_openbf_file(data, path, strict=strict)
        else:
            net, opts = read_native(data, path)
            f = NetworkFile(net, opts)
        return replace(f, network=add_probes(f.network, probes))
    except InputError as exc:
        text = str(exc)
        if text.isprintable():
            raise
        raise InputError(printable(text)) from None


def read_native(data: object, path: Path) -> tuple[Network, SolverOptions]:
    src = str(path)
    top = Section(data, src).only("blood", "solver", "vessels", "junctions", "boundaries", "probes")
    blood = _blood(top.section("blood", {}))
    solver = _solver(top.section("solver", {}))
    vessels = tuple(_vessel(Section(v, src, f"vessels[{k}]"), path.parent)
                    for k, v in enumerate(top.sequence("vessels")))
    junctions = []
    for k, j in enumerate(top.sequence("junctions", [])):
        if not isinstance(j, (list, tuple)):
            raise InputError(f"{src}: junctions[{k}]: expected a list of vessel ends like "
                             f"[v1.outlet, v2.inlet], got {j!r}")
        junctions.append(tuple(_end(e, src, f"junctions[{k}][{i}]") for i, e in enumerate(j)))
    bsec = top.section("boundaries", {})
    boundaries = []
    for key in bsec.keys():
        end = _end(key, src, f"boundaries.{key}")
        boundaries.append((end, _boundary(bsec.section(key), path.parent)))
    psec = top.section("probes", {})
    probes = tuple(_probe(name, psec.raw(name), src) for name in psec.keys())
    top.done()
    net = Network(blood, vessels, tuple(junctions), tuple(boundaries), probes, src).validate()
    return net, solver


def _blood(s: Section) -> Blood:
    s.only("density", "viscosity", "profile")
    rho = s.positive("density", 1060.0, unit="kg/m^3")
    mu = s.number("viscosity", 0.0, lo=0.0, unit="Pa s")
    gamma = _profile(s, "profile", "flat")
    s.done()
    if gamma is None and mu > 0:
        raise s.error("profile", "a flat profile has no wall shear stress, so it needs viscosity 0; "
                      "use profile: {power_law: GAMMA} (e.g. 2 for Poiseuille, 9 for blunt) with a viscosity")
    return Blood(rho, mu, gamma)


def _profile(s: Section, key: str, default):
    value = s.raw(key, default)
    if value == "flat":
        return None
    if isinstance(value, str):
        raise s.error(key, f"'{value}' is not a profile (expected 'flat' or {{power_law: GAMMA}})")
    p = s.section(key).only("power_law")
    gamma = p.positive("power_law")
    p.done()
    return gamma


def _solver(s: Section) -> SolverOptions:
    s.only("cfl", "dt", "t_end", "cycles", "period", "tolerance", "output_interval", "initial_pressure",
           "characteristic_passes")
    opts = SolverOptions(
        cfl=s.number("cfl", 0.9, lo=0.0, hi=1.0, lo_open=True),
        dt=s.positive("dt", None, unit="s") if s.has("dt") else None,
        t_end=s.positive("t_end", None, unit="s") if s.has("t_end") else None,
        cycles=s.integer("cycles", None, lo=1) if s.has("cycles") else None,
        period=s.positive("period", None, unit="s") if s.has("period") else None,
        tolerance=s.positive("tolerance", None, unit="Pa") if s.has("tolerance") else None,
        output_interval=s.number("output_interval", 1e-3, lo=0.0, hi=1e-3, lo_open=True, unit="s"),
        initial_pressure=s.number("initial_pressure", None, unit="Pa") if s.has("initial_pressure") else None,
        characteristic_passes=s.integer("characteristic_passes", 2, lo=1, hi=2),
    )
    s.done()
    return opts


def _area(s: Section) -> tuple[float, float]:
    """Reference area from ``area`` or ``radius``: a number, or {inlet: .., outlet: ..} for a taper."""
    if s.has("area") and s.has("radius"):
        raise s.error("radius", "give either area or radius, not both")
    key = "radius" if s.has("radius") else "area"
    value = s.raw(key)
    if isinstance(value, dict):
        t = s.section(key).only("inlet", "outlet")
        a, b = t.positive("inlet", unit="m or m^2"), t.positive("outlet", unit="m or m^2")
        t.done()
    else:
        a = b = s.positive(key, unit="m" if key == "radius" else "m^2")
    if key == "radius":
        a, b = 3.141592653589793 * a * a, 3.141592653589793 * b * b
        if not (a > 0 and b > 0 and a < float("inf") and b < float("inf")):
            raise s.error(key, f"radius {s.raw(key)!r} gives an area that is not a finite positive number")
    return a, b


def _vessel(s: Section, base: Path) -> Vessel:
    s.only("name", "length", "nodes", "area", "radius", "wall", "external_pressure", "profile")
    name = s.string("name")
    if not re.fullmatch(NAME, name):
        raise s.error("name", f"'{name}' may only contain letters, digits, '_' and '-'")
    length = s.positive("length", unit="m")
    nodes = s.integer("nodes", lo=3, hi=MAX_NODES)
    a_in, a_out = _area(s)
    wall = _wall(s.section("wall"), base)
    pext = s.number("external_pressure", 0.0, unit="Pa")
    gamma, override = None, False
    if s.has("profile"):
        gamma, override = _profile(s, "profile", "flat"), True
    s.done()
    return Vessel(name, length, nodes, a_in, a_out, wall, pext, gamma, override)


def _wall(s: Section, base: Path):
    kind = s.one_of(("laplace", "exponential", "table"))
    w = s.section(kind).only(*{"laplace": ("beta", "E", "h0", "nu"), "exponential": ("b", "ps"),
                               "table": ("file",)}[kind])
    if kind == "laplace":
        if w.has("beta") and (w.has("E") or w.has("h0") or w.has("nu")):
            other = next(k for k in ("E", "h0", "nu") if w.has(k))
            raise w.error(other, "give either beta, or E and h0 (and nu), not both")
        if w.has("beta"):
            law = Laplace(beta=w.positive("beta", unit="Pa/m"))
        else:
            law = Laplace(E=w.positive("E", unit="Pa"), h0=w.positive("h0", unit="m"),
                          nu=w.number("nu", 0.5, lo=0.0, hi=0.5))
    elif kind == "exponential":
        law = Exponential(b=w.positive("b"), ps=w.positive("ps", 5.0 * MMHG, unit="Pa"))
    else:
        file = base / w.string("file")
        areas, pressures, _ = read_columns(file, f"{s.source}: {s.path}.table.file", ("area", "pressure"))
        try:
            law = Tabulated(areas=tuple(areas), pressures=tuple(pressures), source=str(file))
        except InputError as exc:
            raise InputError(f"{s.source}: {s.path}.table.file: {exc}") from None
    w.done()
    s.done()
    return law


def _end(text, src: str, where: str) -> End:
    if not isinstance(text, str) or "." not in text:
        raise InputError(f"{src}: {where}: expected a vessel end 'NAME.inlet' or 'NAME.outlet', got {text!r}")
    name, side = text.rsplit(".", 1)
    if side not in SIDES:
        from venosus.io.schema import suggest

        raise InputError(f"{src}: {where}: '{side}' is not a vessel end (expected inlet or outlet)"
                         f"{suggest(side, SIDES)}")
    return End(name, side)


def _boundary(s: Section, base: Path) -> bc.Boundary:
    kinds = [k for k in BOUNDARY_KINDS if s.has(k)]
    if kinds == ["inflow", "reflection"]:
        kinds = ["inflow"]
    if len(kinds) != 1:
        s.one_of(BOUNDARY_KINDS)  # raises with a suggestion
    kind = kinds[0]
    if kind == "inflow":
        sig = parse_signal(s.raw("inflow"), s.source, f"{s.path}.inflow", base)
        gamma = s.number("reflection", 0.0, lo=-1.0, hi=1.0)
        out = bc.Inflow(sig, gamma)
    elif kind == "pressure":
        out = bc.Pressure(parse_signal(s.raw("pressure"), s.source, f"{s.path}.pressure", base))
    elif kind == "reflection":
        out = bc.Reflection(s.number("reflection", lo=-1.0, hi=1.0))
    elif kind == "resistance":
        r = s.section("resistance").only("R", "p0")
        out = bc.ResistanceEnd(Resistance(r.positive("R", unit="Pa s/m^3")), _p0(r, base))
        r.done()
    elif kind == "windkessel":
        w = s.section("windkessel").only("R1", "R2", "C", "p0")
        matched = w.has("R1") and w.raw("R1") == "matched"
        R1 = 0.0 if matched else w.number("R1", lo=0.0, unit="Pa s/m^3")
        R2 = w.positive("R2", unit="Pa s/m^3")
        C = w.positive("C", unit="m^3/Pa")
        out = bc.WindkesselEnd(Windkessel3(R1, R2, C), _p0(w, base), matched=matched)
        w.done()
    else:
        c = s.section("compartment").only("C", "Q0", "Zc")
        C = c.positive("C", unit="m^3/Pa")
        q0 = parse_signal(c.raw("Q0"), s.source, f"{s.path}.compartment.Q0", base)
        matched = not c.has("Zc") or c.raw("Zc") == "matched"
        zc = 0.0 if matched else c.number("Zc", lo=0.0, unit="Pa s/m^3")
        out = bc.CompartmentEnd(UVCompartment(C, zc, float(q0(0.0))), q0, matched=matched)
        c.done()
    s.done()
    return out


def _p0(s: Section, base: Path):
    if not s.has("p0"):
        s.allow("p0")
        return Constant(0.0)
    return parse_signal(s.raw("p0"), s.source, f"{s.path}.p0", base)


def _probe(name: str, text, src: str) -> Probe:
    if not re.fullmatch(NAME, name):
        raise InputError(f"{src}: probes.{name}: the probe name '{name}' may only contain letters, "
                         f"digits, '_' and '-' (it heads the columns {name}.p, {name}.q, {name}.A)")
    m = re.fullmatch(r"\s*([A-Za-z0-9_\-]+)\s*@\s*([0-9.eE+\-]+)\s*", str(text))
    if not m:
        raise InputError(f"{src}: probes.{name}: expected 'VESSEL@FRACTION' (e.g. v1@0.5), got {text!r}")
    try:
        frac = float(m.group(2))
    except ValueError:
        raise InputError(f"{src}: probes.{name}: '{m.group(2)}' is not a number") from None
    if not 0.0 <= frac <= 1.0:
        raise InputError(f"{src}: probes.{name}: fraction {frac:g} is out of range (expected 0..1)")
    return Probe(name, m.group(1), frac)
