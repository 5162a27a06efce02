"""Figures of a 1D run: pressure and flow waveforms at the probes, and from the results file a
vessel's waveforms at points along it or its space-time picture (``venosus oned plot``)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from venosus.units import ML, ML_PER_MIN, MMHG  # noqa: E402

#: most probe lines in one figure (a choice: more cannot be told apart by colour or legend)
MAX_PROBE_LINES = 8
#: most time columns drawn in a space-time panel (a choice: more than a figure's pixels)
MAX_COLUMNS = 2000


def shown_probes(result, most: int = MAX_PROBE_LINES) -> list[str]:
    """The probes a figure shows: all of them when at most ``most``, else the ``most`` with the largest
    time-mean |flow| (in the network file's order)."""
    names = list(result.probes)
    if len(names) <= most:
        return names
    size = {n: float(np.nanmean(np.abs(result.probes[n]["q"]))) for n in names}
    keep = set(sorted(names, key=lambda n: -size[n] if np.isfinite(size[n]) else np.inf)[:most])
    return [n for n in names if n in keep]


def probe_waveforms(result, path: Path, title: str = "") -> Path:
    """Two stacked panels, pressure and flow against time, one line per probe shown (at most
    :data:`MAX_PROBE_LINES`, :func:`shown_probes`), with a legend naming them."""
    fig = probe_figure(result, title)
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return Path(path)


def probe_figure(result, title: str = ""):
    """The figure of :func:`probe_waveforms` (the caller closes it)."""
    names = shown_probes(result)
    fig, (ax_p, ax_q) = plt.subplots(2, 1, figsize=(8.6, 5.6), sharex=True, layout="constrained")
    data = [result.probes[n] for n in names]
    pmax = max((np.nanmax(np.abs(d["p"])) for d in data), default=0.0)
    p_unit, p_scale = ("mmHg", 1 / MMHG) if pmax > 1000.0 else ("Pa", 1.0)
    qmax = max((np.nanmax(np.abs(d["q"])) for d in data), default=0.0)
    q_unit, q_scale = ("ml/s", 1e6) if qmax > 1e-7 else ("mm$^3$/s", 1e9)
    for name, d in zip(names, data):
        ax_p.plot(result.t, d["p"] * p_scale, lw=1.2, label=name)
        ax_q.plot(result.t, d["q"] * q_scale, lw=1.2, label=name)
    ax_p.set_ylabel(f"pressure ({p_unit})")
    ax_q.set_ylabel(f"flow ({q_unit})")
    ax_q.set_xlabel("time (s)")
    for ax in (ax_p, ax_q):
        ax.grid(alpha=0.3)
    if names:
        fig.legend(*ax_p.get_legend_handles_labels(), loc="outside right upper", frameon=False, fontsize=8,
                   title="probe")
    heading = title
    if len(names) < len(result.probes):
        heading = (f"{title}: " if title else "") + (f"{len(names)} of {len(result.probes)} probes shown "
                                                    f"(largest mean |flow|)")
    if heading:
        ax_p.set_title(heading)
    return fig


def flow_unit(q: np.ndarray) -> tuple[str, float]:
    """``(unit, factor)`` for flows: ml/s from 1 ml/s up, else ml/min (fetal veins)."""
    qmax = float(np.nanmax(np.abs(q))) if np.size(q) else 0.0
    return ("ml/s", 1 / ML) if qmax >= ML else ("ml/min", 1 / ML_PER_MIN)


def vessel_waveforms(vessel, fractions, path: Path, title: str = "") -> Path:
    """Pressure (mmHg) and flow against time at each of ``fractions`` of a vessel's length (0: inlet
    node, 1: outlet node); ``vessel`` is a :class:`venosus.oned.results_file.VesselResult`."""
    points = [(f, *vessel.at(f)) for f in fractions]
    q_unit, q_scale = flow_unit(np.concatenate([pt[3] for pt in points]))
    fig, (ax_p, ax_q) = plt.subplots(2, 1, figsize=(8.6, 5.6), sharex=True, layout="constrained")
    marker = "." if len(vessel.t) < 40 else None
    for f, z, p, q, _ in points:
        label = f"z = {z * 100:.3g} cm ({f:g} of {vessel.z[-1] * 100:.3g} cm)"
        ax_p.plot(vessel.t, p / MMHG, lw=1.3, marker=marker, label=label)
        ax_q.plot(vessel.t, q * q_scale, lw=1.3, marker=marker, label=label)
    ax_p.set_ylabel("pressure (mmHg)")
    ax_q.set_ylabel(f"flow ({q_unit})")
    ax_q.set_xlabel("time (s)")
    for ax in (ax_p, ax_q):
        ax.grid(alpha=0.3)
    fig.legend(*ax_p.get_legend_handles_labels(), loc="outside lower center", frameon=False, fontsize=8,
               ncol=min(3, len(points)), title=f"vessel '{vessel.name}', position from its inlet")
    ax_p.set_title(title or f"vessel '{vessel.name}'")
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return Path(path)


def vessel_space_time(vessel, path: Path, title: str = "") -> Path:
    """Space-time picture of a vessel: position along it (cm) against time (s), colour = pressure
    (mmHg) in one panel and flow in the other; ``vessel`` as for :func:`vessel_waveforms`."""
    step = max(1, -(-len(vessel.t) // MAX_COLUMNS))
    t, p, q = vessel.t[::step], vessel.p[::step], vessel.q[::step]
    q_unit, q_scale = flow_unit(q)
    fig, (ax_p, ax_q) = plt.subplots(2, 1, figsize=(8.6, 6.4), sharex=True, layout="constrained")
    z = vessel.z * 100
    mp = ax_p.pcolormesh(t, z, p.T / MMHG, shading="nearest", cmap="viridis", rasterized=True)
    qs = q.T * q_scale
    lim = float(np.nanmax(np.abs(qs))) if qs.size else 1.0
    signed = np.nanmin(qs) < 0 < np.nanmax(qs)
    mq = ax_q.pcolormesh(t, z, qs, shading="nearest", cmap="RdBu_r" if signed else "viridis",
                         vmin=-lim if signed else None, vmax=lim if signed else None, rasterized=True)
    fig.colorbar(mp, ax=ax_p, label="pressure (mmHg)")
    fig.colorbar(mq, ax=ax_q, label=f"flow ({q_unit}), + inlet to outlet")
    for ax in (ax_p, ax_q):
        ax.set_ylabel("position from inlet (cm)")
    ax_q.set_xlabel("time (s)")
    ax_p.set_title(title or f"vessel '{vessel.name}': pressure and flow along its length")
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return Path(path)
