"""Figures of a 1D run: pressure and flow waveforms at the probes."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from venosus.units import MMHG  # noqa: E402


def probe_waveforms(result, path: Path, title: str = "") -> Path:
    """Two stacked panels, pressure and flow against time, one line per probe."""
    fig, (ax_p, ax_q) = plt.subplots(2, 1, figsize=(7.0, 5.6), sharex=True, constrained_layout=True)
    pmax = max((np.nanmax(np.abs(d["p"])) for d in result.probes.values()), default=0.0)
    p_unit, p_scale = ("mmHg", 1 / MMHG) if pmax > 1000.0 else ("Pa", 1.0)
    qmax = max((np.nanmax(np.abs(d["q"])) for d in result.probes.values()), default=0.0)
    q_unit, q_scale = ("ml/s", 1e6) if qmax > 1e-7 else ("mm$^3$/s", 1e9)
    for name, d in result.probes.items():
        ax_p.plot(result.t, d["p"] * p_scale, lw=1.2, label=name)
        ax_q.plot(result.t, d["q"] * q_scale, lw=1.2, label=name)
    ax_p.set_ylabel(f"pressure ({p_unit})")
    ax_q.set_ylabel(f"flow ({q_unit})")
    ax_q.set_xlabel("time (s)")
    for ax in (ax_p, ax_q):
        ax.grid(alpha=0.3)
    if len(result.probes) <= 12:
        ax_p.legend(frameon=False, ncol=min(4, len(result.probes)), fontsize=8)
    if title:
        ax_p.set_title(title)
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return Path(path)
