"""Pressure-dependent wave-speed tables c(P) of a vessel end, the input of ``Zc = rho c(P) / A``
(Eq. 8.16).

A table holds, for one interface (IUV, DV, LPV), the lumen area ``A(P)`` at increasing pressures and
the Bramwell-Hill wave speed ``c = sqrt(A / (rho dA/dP))`` (Eq. 7.2) computed from it
(:func:`bramwell_hill`). ``venosus dv wall-static`` writes one file per interface,
``wave_speed_<FACE>.csv``, with the columns of :data:`COLUMNS` (clinical units, named in the header);
:func:`read_tables` reads a folder of them back for ``dv cfd --wave-speed-table DIR``. Between the
table's pressures ``c`` is interpolated linearly, outside it held at the end values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from venosus.errors import InputError
from venosus.io.text import read_text
from venosus.units import ML, MM, MMHG

#: the file columns, in clinical units
COLUMNS = ("P_mmHg", "A_mm2", "c_m_s", "Zc_mmHg_s_per_ml")
#: the interfaces a folder of tables may hold
FACES = ("IUV", "DV", "LPV")


def file_name(face: str) -> str:
    return f"wave_speed_{face}.csv"


def bramwell_hill(P, A, rho: float) -> np.ndarray:
    """``c = sqrt(A / (rho dA/dP))`` (m/s) from areas ``A`` (m^2) at increasing pressures ``P`` (Pa);
    dA/dP by second-order differences on the (possibly uneven) pressures (first-order one-sided at an end
    where the second-order formula is not positive)."""
    P, A = np.asarray(P, float), np.asarray(A, float)
    if P.ndim != 1 or P.size < 3 or P.shape != A.shape:
        raise InputError(f"Bramwell-Hill: expected at least 3 (P, A) pairs of equal length, got {P.size}, {A.size}")
    if np.any(np.diff(P) <= 0):
        raise InputError("Bramwell-Hill: the pressures must increase")
    dAdP = np.gradient(A, P, edge_order=2)
    first = np.gradient(A, P, edge_order=1)
    for i in (0, -1):  # a saturating A(P) can turn the second-order end formula negative: use the one-sided
        if dAdP[i] <= 0 < first[i]:
            dAdP[i] = first[i]
    if np.any(dAdP <= 0) or np.any(A <= 0):
        i = int(np.argmax((dAdP <= 0) | (A <= 0)))
        raise InputError(f"Bramwell-Hill: the area does not grow with pressure at P = {P[i] / MMHG:.2f} mmHg "
                         f"(A = {A[i] / MM**2:.4g} mm^2, dA/dP = {dAdP[i]:.3g} m^2/Pa)")
    return np.sqrt(A / (rho * dAdP))


@dataclass(frozen=True)
class WaveSpeedTable:
    """``c(P)`` of one interface: pressures ``P`` (Pa), areas ``A`` (m^2), wave speeds ``c`` (m/s)."""

    face: str
    P: np.ndarray
    A: np.ndarray
    c: np.ndarray
    source: str = ""

    @classmethod
    def from_areas(cls, face: str, P, A, rho: float, source: str = "") -> WaveSpeedTable:
        P, A = np.asarray(P, float), np.asarray(A, float)
        return cls(face, P, A, bramwell_hill(P, A, rho), source)

    def wave_speed(self, P: float) -> float:
        """c (m/s) at pressure ``P`` (Pa)."""
        return float(np.interp(P, self.P, self.c))

    def write(self, folder, rho: float) -> Path:
        path = Path(folder) / file_name(self.face)
        zc = rho * self.c / self.A / (MMHG / ML)
        with path.open("w") as fh:
            fh.write(f"# venosus wave-speed table of Gamma_{self.face}: lumen area and Bramwell-Hill c(P) "
                     f"(Eq. 7.2), Zc = rho c / A (Eq. 8.16) with rho = {rho:g} kg/m^3\n")
            fh.write(",".join(COLUMNS) + "\n")
            for row in zip(self.P / MMHG, self.A / MM**2, self.c, zc):
                fh.write(",".join(f"{v:.8g}" for v in row) + "\n")
        return path


def read_table(path, face: str) -> WaveSpeedTable:
    """One ``wave_speed_<FACE>.csv`` (header :data:`COLUMNS`; at least 3 rows, pressures increasing)."""
    src = str(path)
    text = read_text(path, f"wave-speed table of Gamma_{face}")
    lines = [(k, ln.strip()) for k, ln in enumerate(text.splitlines(), 1) if ln.strip() and not ln.startswith("#")]
    want = ",".join(COLUMNS)
    if not lines or lines[0][1].replace(" ", "") != want:
        k, got = lines[0] if lines else (1, "")
        raise InputError(f"{src}: line {k}: expected the header '{want}', got '{got}'")
    rows = []
    for k, ln in lines[1:]:
        parts = ln.split(",")
        try:
            vals = [float(x) for x in parts]
        except ValueError:
            vals = []
        if len(vals) != len(COLUMNS) or not all(math.isfinite(v) for v in vals):
            raise InputError(f"{src}: line {k}: expected {len(COLUMNS)} finite numbers '{want}', got '{ln}'")
        if vals[1] <= 0 or vals[2] <= 0:
            raise InputError(f"{src}: line {k}: A_mm2 = {parts[1].strip()}, c_m_s = {parts[2].strip()}: expected > 0")
        if rows and vals[0] <= rows[-1][0]:
            raise InputError(f"{src}: line {k}: P_mmHg = {parts[0].strip()} is not above {rows[-1][0]:g} "
                             f"(expected increasing pressures)")
        rows.append(vals)
    if len(rows) < 3:
        raise InputError(f"{src}: {len(rows)} rows; expected at least 3")
    a = np.asarray(rows)
    return WaveSpeedTable(face, a[:, 0] * MMHG, a[:, 1] * MM**2, a[:, 2], src)


def read_tables(folder, flag: str = "--wave-speed-table") -> dict[str, WaveSpeedTable]:
    """The tables of every interface in ``folder`` (one file per face of :data:`FACES`)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError(f"{flag} {folder}: not a folder (expected the --out folder of 'venosus dv wall-static')")
    missing = [file_name(f) for f in FACES if not (folder / file_name(f)).is_file()]
    if missing:
        raise InputError(f"{flag} {folder}: missing {', '.join(missing)} (written by 'venosus dv wall-static')")
    return {f: read_table(folder / file_name(f), f) for f in FACES}
