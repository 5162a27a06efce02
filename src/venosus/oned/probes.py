"""Probes added to a network (file or command line) and the probe columns a run writes.

A probe is ``NAME: VESSEL@FRACTION`` (fraction 0 = the vessel's inlet node, 1 = its outlet node). The
values at a probe are the two nearest nodes' values interpolated linearly
(:meth:`venosus.oned.simulation.Simulation.sample`).

:class:`ProbeColumns` says which quantities of each probe go to ``probes.csv``: ``p`` (Pa), ``q``
(m^3/s), ``A`` (m^2) and ``u`` = q / A (m/s, from the interpolated q and A), in that order; the
default is ``p, q, A``. openBF's ``write_results`` selects them (:mod:`venosus.oned.openbf`). The run
itself always samples p, q and A at every probe (the periodic stop compares probe pressures), so the
selection changes what is written, not what is computed.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace

import numpy as np

from venosus.errors import InputError
from venosus.io.schema import printable, suggest
from venosus.oned.network import Network, Probe

NAME = r"[A-Za-z0-9_\-]+"  #: probe names (they head CSV columns), as in the native reader
QUANTITIES = ("p", "q", "A", "u")  #: the quantities a probe can write, in column order
DEFAULT_QUANTITIES = ("p", "q", "A")  #: written when nothing selects otherwise
CLI_FLAG = "--probe"  #: how probes given to :func:`add_probes` are named in messages


def parse_probe(name: object, text: object, where: str, vessels: Iterable[str] | None = None) -> Probe:
    """``NAME`` and ``VESSEL@FRACTION`` as a :class:`Probe`; ``where`` (file and key) heads every error.

    ``vessels``: the network's vessel names, checked here when given. The vessel is everything before
    the last ``@`` (openBF labels may hold characters other than letters and digits).
    """
    if not isinstance(name, str) or not re.fullmatch(NAME, name):
        raise InputError(f"{where}: the probe name {printable(repr(name))} may only contain letters, "
                         f"digits, '_' and '-' (it heads the columns NAME.p, NAME.q, ...)")
    if not isinstance(text, str) or "@" not in text:
        raise InputError(f"{where}: expected 'VESSEL@FRACTION' (e.g. v1@0.5), got {printable(repr(text))}")
    vessel, _, frac_text = text.rpartition("@")
    vessel = vessel.strip()
    try:
        frac = float(frac_text)
    except ValueError:
        raise InputError(f"{where}: '{printable(frac_text.strip())}' is not a number (expected a fraction "
                         f"of the vessel length, 0..1)") from None
    if not (math.isfinite(frac) and 0.0 <= frac <= 1.0):
        raise InputError(f"{where}: fraction {frac:g} is out of range (expected 0..1: 0 the vessel's inlet, "
                         f"1 its outlet)")
    if not vessel:
        raise InputError(f"{where}: no vessel name before '@' in {printable(repr(text))}")
    if vessels is not None:
        names = list(vessels)
        if vessel not in names:
            raise InputError(f"{where}: no vessel named '{printable(vessel)}'{suggest(vessel, names)}")
    return Probe(name, vessel, frac)


def probe_items(probes: Mapping[str, str] | Iterable[str] | None) -> list[tuple[str, str, str]]:
    """``(name, spec, label)`` of each probe given as a mapping {NAME: "VESSEL@F"} or as
    ``"NAME=VESSEL@F"`` strings (the command line's ``--probe`` items); ``label`` names it in messages."""
    if probes is None:
        return []
    if isinstance(probes, Mapping):
        return [(k, v, f"{CLI_FLAG} {printable(f'{k}={v}')}") for k, v in probes.items()]
    if isinstance(probes, str):
        probes = [probes]
    out = []
    for item in probes:
        label = f"{CLI_FLAG} {printable(str(item))}"
        if not isinstance(item, str) or "=" not in item:
            raise InputError(f"{label}: expected NAME=VESSEL@FRACTION (e.g. mid=aorta@0.5)")
        name, _, spec = item.partition("=")
        out.append((name.strip(), spec.strip(), label))
    return out


def add_probes(net: Network, probes: Mapping[str, str] | Iterable[str] | None) -> Network:
    """``net`` with ``probes`` (see :func:`probe_items`) added after its own; names must be new."""
    items = probe_items(probes)
    if not items:
        return net
    vessels = [v.name for v in net.vessels]
    taken = {p.name: f"the probe {p.name} of {net.source}" for p in net.probes}
    added = []
    for name, spec, label in items:
        where = f"{net.source}: {label}"
        probe = parse_probe(name, spec, where, vessels)
        if probe.name in taken:
            raise InputError(f"{where}: the probe name '{probe.name}' is already used by {taken[probe.name]}; "
                             f"choose another name")
        taken[probe.name] = label
        added.append(probe)
    return replace(net, probes=net.probes + tuple(added)).validate()


@dataclass(frozen=True)
class ProbeColumns:
    """Which probe quantities go to ``probes.csv`` (``quantities``, a subset of :data:`QUANTITIES`, kept
    in that order) and which probes are left out of it (``hidden``: still sampled, e.g. for the
    periodic stop)."""

    quantities: tuple[str, ...] = DEFAULT_QUANTITIES
    hidden: frozenset[str] = frozenset()

    def __post_init__(self):
        unknown = [q for q in self.quantities if q not in QUANTITIES]
        if unknown:
            raise ValueError(f"unknown probe quantity {unknown[0]!r} (expected some of {', '.join(QUANTITIES)})")
        object.__setattr__(self, "quantities", tuple(q for q in QUANTITIES if q in self.quantities))

    def header(self, probe_names: Iterable[str]) -> list[str]:
        """``["t", "NAME.q", ...]`` for the probes in the order the simulation samples them."""
        return ["t"] + [f"{n}.{q}" for n in probe_names if n not in self.hidden for q in self.quantities]

    def writer(self, inner, probe_names: Iterable[str]) -> SelectedColumns:
        """A row writer for :meth:`Simulation.run` that passes only the selected columns to ``inner``."""
        return SelectedColumns(inner, self, list(probe_names))

    def select(self, probes: dict[str, dict[str, np.ndarray]]) -> dict[str, dict[str, np.ndarray]]:
        """The selected quantities of a :class:`RunResult`'s probe histories (``u`` = q / A)."""
        out = {}
        for name, d in probes.items():
            if name in self.hidden:
                continue
            full = dict(d)
            full["u"] = d["q"] / d["A"]
            out[name] = {q: full[q] for q in self.quantities}
        return out


class SelectedColumns:
    """Wraps a row writer (``row(t, values)``, ``flush()``, ...): the simulation's rows hold p, q, A per
    probe; the wrapped writer gets the selected quantities only. Other attributes pass through."""

    def __init__(self, inner, columns: ProbeColumns, probe_names: list[str]):
        self.inner = inner
        index = {"p": 0, "q": 1, "A": 2}
        self._take = []  # per written column: (p/q/A index, or None for u), probe position
        for j, name in enumerate(probe_names):
            if name in columns.hidden:
                continue
            for q in columns.quantities:
                self._take.append((index.get(q), j))

    def row(self, t: float, values) -> None:
        v = np.asarray(values, dtype=float)
        out = [v[3 * j + k] if k is not None else v[3 * j + 1] / v[3 * j + 2] for k, j in self._take]
        self.inner.row(t, out)

    def flush(self) -> None:
        self.inner.flush()

    def __getattr__(self, name):  # rows, last_t, close(), ... of the wrapped writer
        if name == "inner":
            raise AttributeError(name)
        return getattr(self.inner, name)
