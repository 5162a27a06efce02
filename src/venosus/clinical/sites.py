"""The clinical indices of one measurement site, from its sampled histories over one cardiac cycle.

One function for every model and for measured traces: the 1D outputs (:mod:`venosus.fetal.outputs`),
the 3D post-processing (:mod:`venosus.threed.report`) and ``venosus doppler`` call
:func:`site_indices` / :func:`velocity_indices`, so a PIV or an h means the same thing everywhere.

Per site, from ``t``, the flow ``Q(t)``, the area ``A(t)`` and the maximum velocity ``Vmax(t)`` (SI):

* time means (Eq. 8.6) of Q, A, D = 2 sqrt(A/pi), Vmean = Q/A and Vmax;
* ``h = Q_bar / (Vmax_bar A_bar)`` (Eq. 8.5);
* Vmax peak and nadir by spline interpolation (Sec. 8.3.4), ``PIV`` (Eq. 8.8), ``DPI`` (Eq. 8.9).

``period=None`` (what the models use): the samples are one record, the closed last cycle
``[t_end - T, t_end]`` of a run (:func:`last_cycle`), through a not-a-knot spline: time means are its
integral over exactly one period, extrema those of the record. For a periodic signal this equals the
periodic spline to spline accuracy; for a nearly periodic one (a 3D run after three cycles) it has no
seam where the end of the cycle is forced onto its start. ``period=T`` treats the samples as one
cycle of a periodic signal (periodic spline), e.g. a measured trace. A sample volume (the DV inlet:
three sections over 2 mm, Table 8.4 note) is the mean of its sections' indices,
:func:`sample_volume`, as the thesis reports it.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from venosus.clinical import indices


def last_cycle(t, period: float) -> np.ndarray:
    """Mask of the closed last cycle ``[t_end - T, t_end]`` of sampled times ``t`` (both ends included;
    the start must be a sample, as it is when the output interval divides the period)."""
    t = np.asarray(t, float)
    return t >= t[-1] - period * (1 + 1e-9)


@dataclass(frozen=True)
class VelocityIndices:
    """Cycle statistics of a maximum-velocity trace (m/s, s)."""

    Vmax: float            # time mean, Eq. 8.6
    Vmax_peak: float
    t_peak: float
    Vmax_nadir: float
    t_nadir: float
    PIV: float             # Eq. 8.8; NaN when the mean is not > 0


def velocity_indices(t, vmax, period: float | None = None) -> VelocityIndices:
    """Mean, spline extrema and PIV of ``Vmax(t)``."""
    mean = indices.time_average(t, vmax, period)
    e = indices.spline_extrema(t, vmax, period)
    return VelocityIndices(Vmax=mean, Vmax_peak=e.y_max, t_peak=e.t_max, Vmax_nadir=e.y_min, t_nadir=e.t_min,
                           PIV=indices.piv_value(e.y_max, e.y_min, mean))


@dataclass(frozen=True)
class SiteIndices:
    """The clinical indices of one site over one cycle (SI: m^3/s, m^2, m, m/s)."""

    Q: float
    A: float
    D: float
    Vmean: float
    Vmax: float
    Vmax_peak: float
    Vmax_nadir: float
    PIV: float
    DPI: float
    h: float

    def as_dict(self) -> dict[str, float]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


def site_indices(t, Q, A, vmax, period: float | None = None) -> SiteIndices:
    """All indices of one site from its ``Q(t)``, ``A(t)`` and ``Vmax(t)`` histories."""
    Q, A = np.asarray(Q, float), np.asarray(A, float)
    D = indices.diameter_from_area(A)
    v = velocity_indices(t, vmax, period)
    q_mean = indices.time_average(t, Q, period)
    a_mean = indices.time_average(t, A, period)
    d = indices.spline_extrema(t, D, period)
    return SiteIndices(Q=q_mean, A=a_mean, D=indices.time_average(t, D, period),
                       Vmean=indices.time_average(t, Q / A, period), Vmax=v.Vmax, Vmax_peak=v.Vmax_peak,
                       Vmax_nadir=v.Vmax_nadir, PIV=v.PIV, DPI=indices.dpi_value(d.y_max, d.y_min),
                       h=indices.averaged_velocity_coefficient(q_mean, v.Vmax, a_mean))


def sample_volume(sections: list[SiteIndices]) -> SiteIndices:
    """The indices of a sample volume: the mean of each index over its sections (Table 8.4 note)."""
    return SiteIndices(**{f.name: float(np.mean([getattr(s, f.name) for s in sections])) for f in fields(SiteIndices)})
