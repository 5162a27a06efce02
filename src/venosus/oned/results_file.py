"""The results file of a 1D run, ``results.h5``: every vessel's solution along its length at the
field times, in HDF5 (readable with h5py, h5dump, HDFView, MATLAB's ``h5read``, ...).

Layout (SI; every dataset has a ``units`` and a ``long_name`` attribute)::

    /                      attributes: format = "venosus-oned-results", format_version = 1,
                           venosus_version, network (the network file), created (UTC, ISO 8601),
                           status ("running" while the run goes on, then "ok", "not_periodic",
                           "failed" or "interrupted"), error (the message of a failed run, else ""),
                           field_interval_s, output_interval_s (of probes.csv), period_s (0: none)
    /t                     (n_times,)          s       the field times
    /vessels/NAME          one group per vessel, in the order of the network file; attributes
                           index (position in the file), length_m, nodes
    /vessels/NAME/z        (n_nodes,)          m       node positions from the vessel's inlet
    /vessels/NAME/p        (n_times, n_nodes)  Pa      lumen pressure (the wall law, external pressure included)
    /vessels/NAME/q        (n_times, n_nodes)  m^3/s   volume flow, positive from inlet to outlet
    /vessels/NAME/A        (n_times, n_nodes)  m^2     lumen area

The file is written as the run goes (resizable datasets, a block of rows at a time: when
:data:`BLOCK_BYTES` are buffered, or at a chunk end of the run :data:`WRITE_EVERY_S` after the last
write, and on closing): a run that stops on an error keeps every time it computed, one that is
killed what was written; ``/t`` is written after the vessels' rows, so its length is the number of
complete rows (a reader takes the first ``len(t)`` rows of each dataset). :func:`read` opens one and
gives each vessel on demand.
"""

from __future__ import annotations

import datetime
import math
import time
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from venosus import __version__
from venosus.errors import InputError, OutputError
from venosus.io.schema import suggest

FORMAT, FORMAT_VERSION = "venosus-oned-results", 1
UNITS = {"t": "s", "z": "m", "p": "Pa", "q": "m^3/s", "A": "m^2"}
LONG_NAMES = {"t": "field output time", "z": "node position from the vessel inlet",
              "p": "lumen pressure", "q": "volume flow rate, positive from inlet to outlet",
              "A": "lumen cross-sectional area"}
FIELDS = ("p", "q", "A")  #: the columns of a state row, in order
BLOCK_BYTES = 32e6        #: rows buffered before a block is written (a choice: small against a run)
WRITE_EVERY_S = 2.0       #: wall time between writes at chunk ends (a write costs about 3 ms per 10 vessels)


class ResultsWriter:
    """``results.h5`` of a run of ``net``, written row by row (:meth:`append`) in blocks; the sink of
    ``Simulation.run(fields=...)``. :meth:`close` (or leaving a ``with`` block) writes the rest."""

    def __init__(self, path, net, field_interval: float, output_interval: float, period: float | None = None,
                 expected_times: int = 1024):
        self.path = Path(path)
        self.rows = 0                        #: field times in the file
        self.last_t: float | None = None     #: the last of them
        self._off = np.cumsum([0] + [v.nodes for v in net.vessels])
        n = int(self._off[-1])
        self._buf = np.empty((3, max(1, min(4096, int(BLOCK_BYTES // (24 * n)))), n))  # p, q, A rows
        self._bt = np.empty(self._buf.shape[1])
        self._m = 0
        self._last_write = time.perf_counter()
        try:
            self._f = h5py.File(self.path, "w")
            f = self._f
            f.attrs.update({"format": FORMAT, "format_version": FORMAT_VERSION, "venosus_version": __version__,
                            "network": str(net.source), "status": "running", "error": "",
                            "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
                            "field_interval_s": float(field_interval), "output_interval_s": float(output_interval),
                            "period_s": float(period or 0.0)})
            self._t = self._dataset(f, "t", (0,), (None,), (1024,))
            group = f.create_group("vessels", track_order=True)
            self._ds = []
            for i, v in enumerate(net.vessels):
                g = group.create_group(v.name)
                g.attrs.update({"index": i, "length_m": float(v.length), "nodes": int(v.nodes)})
                z = g.create_dataset("z", data=v.z())
                z.attrs.update({"units": UNITS["z"], "long_name": LONG_NAMES["z"]})
                rows = _chunk_rows(v.nodes, expected_times)
                self._ds.append([self._dataset(g, k, (0, v.nodes), (None, v.nodes), (rows, v.nodes))
                                 for k in FIELDS])
            f.flush()
        except OSError as exc:
            raise OutputError(f"could not write {self.path}: {exc}") from None

    @staticmethod
    def _dataset(group, name, shape, maxshape, chunks):
        ds = group.create_dataset(name, shape=shape, maxshape=maxshape, chunks=chunks, dtype="f8")
        ds.attrs.update({"units": UNITS[name], "long_name": LONG_NAMES[name]})
        return ds

    def append(self, t: float, state: np.ndarray) -> None:
        """One field time: ``state`` is ``(nodes, 3)``, columns p, q, A (copied)."""
        self._buf[:, self._m] = state.T
        self._bt[self._m] = t
        self._m += 1
        if self._m == self._buf.shape[1]:
            self._write()

    def _write(self) -> None:
        m, n0 = self._m, self.rows
        if not m:
            return
        try:
            for v, datasets in enumerate(self._ds):
                lo, hi = self._off[v], self._off[v + 1]
                for c, ds in enumerate(datasets):
                    ds.resize(n0 + m, axis=0)
                    ds[n0:] = self._buf[c, :m, lo:hi]
            self._t.resize(n0 + m, axis=0)  # last: len(t) counts complete rows only
            self._t[n0:] = self._bt[:m]
        except OSError as exc:
            raise OutputError(f"could not write {self.path}: {exc}") from None
        self.rows, self.last_t, self._m = n0 + m, float(self._bt[m - 1]), 0
        self._last_write = time.perf_counter()

    def flush(self, force: bool = False) -> None:
        """At a chunk end of the run: write the buffered rows and flush the file to disk, if ``force`` or
        :data:`WRITE_EVERY_S` have passed since the last write."""
        if not (force or time.perf_counter() - self._last_write >= WRITE_EVERY_S):
            return
        self._write()
        try:
            self._f.flush()
        except OSError as exc:
            raise OutputError(f"could not write {self.path}: {exc}") from None

    def close(self, status: str = "ok", error: str = "") -> None:
        """Write what is buffered, record the run's ``status`` (and ``error``), close the file."""
        if not self._f:
            return
        try:
            self._write()
            self._f.attrs["status"] = status
            self._f.attrs["error"] = error
        finally:
            self._f.close()

    def __enter__(self) -> ResultsWriter:
        return self

    def __exit__(self, kind, exc, tb) -> None:
        self.close("ok" if exc is None else "failed", "" if exc is None else str(exc))

    def describe(self) -> str:
        """What the file holds, for a message."""
        if not self.rows:
            return f"{self.path} holds no field times"
        return (f"{self.path} holds every vessel's p, q, A at {self.rows} field times t = 0 ... "
                f"{self.last_t:.6g} s")


@dataclass(frozen=True, eq=False)
class VesselResult:
    """One vessel's solution (SI): ``p``, ``q``, ``A`` of shape ``(len(t), len(z))``."""

    name: str
    t: np.ndarray
    z: np.ndarray
    p: np.ndarray
    q: np.ndarray
    A: np.ndarray

    def at(self, fraction: float) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
        """``(z, p(t), q(t), A(t))`` at ``fraction`` of the length (0: inlet node, 1: outlet node),
        interpolated linearly between the two nearest nodes as a probe is."""
        n = len(self.z)
        x = fraction * (n - 1)
        j = min(int(math.floor(x)), n - 2)
        w = x - j
        z = (1 - w) * self.z[j] + w * self.z[j + 1]
        return (float(z), *((1 - w) * a[:, j] + w * a[:, j + 1] for a in (self.p, self.q, self.A)))


@dataclass(frozen=True, eq=False)
class Results:
    """A results file: its attributes and times; :meth:`vessel` reads one vessel."""

    path: Path
    t: np.ndarray
    vessels: tuple[str, ...]
    network: str
    venosus_version: str
    status: str
    error: str
    field_interval: float
    attrs: dict

    def vessel(self, name: str) -> VesselResult:
        """The vessel ``name``'s z, p, q, A (read from the file now)."""
        if name not in self.vessels:
            raise InputError(f"{self.path}: no vessel '{name}'{suggest(name, self.vessels)} "
                             f"(the file has {len(self.vessels)}: {_listing(self.vessels)})")
        n = len(self.t)
        with _open(self.path) as f:
            g = f["vessels"][name]
            return VesselResult(name, self.t, g["z"][()], *(g[k][:n] for k in FIELDS))


def read(path) -> Results:
    """Open a ``results.h5`` (see the module docstring for its layout)."""
    path = Path(path)
    with _open(path) as f:
        a = dict(f.attrs)
        if a.get("format") != FORMAT:
            raise InputError(f"{path}: not a venosus 1D results file (its 'format' attribute is "
                             f"{a.get('format')!r}, expected {FORMAT!r})")
        if int(a.get("format_version", 0)) > FORMAT_VERSION:
            raise InputError(f"{path}: format_version {a['format_version']} is newer than this venosus "
                             f"reads ({FORMAT_VERSION}): update venosus")
        try:
            names = sorted(f["vessels"], key=lambda k: int(f["vessels"][k].attrs["index"]))
            return Results(path, f["t"][()], tuple(names), str(a["network"]), str(a["venosus_version"]),
                           str(a["status"]), str(a.get("error", "")), float(a["field_interval_s"]), a)
        except KeyError as exc:
            raise InputError(f"{path}: an incomplete results file: {exc.args[0] if exc.args else exc}") from None


def _chunk_rows(nodes: int, expected_times: int) -> int:
    """Rows per HDF5 chunk: at most 64 kB and 256 rows, sized so that ``expected_times`` rows fill
    whole chunks as nearly as possible (a chunk is stored whole, even when partly used)."""
    most = max(1, min(256, 8192 // nodes))
    chunks = -(-max(1, expected_times) // most)
    return -(-max(1, expected_times) // chunks)


def _open(path: Path):
    if not path.is_file():
        raise InputError(f"{path}: no such file" if not path.exists() else f"{path}: is not a file")
    try:
        return h5py.File(path, "r")
    except OSError as exc:
        raise InputError(f"{path}: not a readable HDF5 file ({str(exc).splitlines()[0]})") from None


def _listing(names, most: int = 6) -> str:
    shown = ", ".join(names[:most])
    return shown + (f", ... ({len(names) - most} more)" if len(names) > most else "")
